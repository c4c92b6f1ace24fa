#!/usr/bin/env python3
"""e2e: the web view under the gRPC port's rules: TLS, no plaintext off loopback, no token in a URL.

Runs the real ldst-gateway (its own DDS domain, loopback DDS, a temp folder; certificates made at
test time by deploy/security/make-grpc-certs.sh) and checks, with Python's own TLS client:
  * config check, before anything binds (no traffic is sent anywhere): --http-listen on a
    non-loopback address (192.0.2.10, TEST-NET-1; 0.0.0.0) without tls.cert_file -> exit 2,
    stderr naming gateway.http.listen and --insecure; with --insecure the check passes and the
    gateway gets as far as binding (bind() to an address this host does not have fails: exit 1,
    "cannot listen"), so the flag is what lifts the rule;
  * HTTPS from the same tls files as gRPC (server.crt, client CA ca.crt): the page and the API
    answer over TLS verified against ca.crt; a client trusting another CA (rogue-ca.crt) fails
    the handshake; a plaintext HTTP request to the port gets no HTTP answer; a client
    certificate from a CA the gateway does not trust fails the handshake; with
    require_client_certificate a client without a certificate fails it too, and one with
    client-operator.crt is served;
  * ?access_token= in a URL -> 401 on every path (the feed, the API, the page);
  * the live feed through a ticket: POST /api/v1/events/tickets with the token in the header ->
    a ticket; GET /api/v1/events?ticket= -> 200 text/event-stream; the same ticket again -> 401
    "already used"; a ticket older than http.feed_ticket_ttl_ms -> 401 "expired"; an unknown one
    -> 401; a POST without a token -> 401; more than http.max_feed_tickets outstanding -> 503.
Prints "1 passed, 0 failed" or "FAIL: ..." (exit 1). Every process started is stopped.
"""

import argparse
import http.client
import json
import os
import socket
import ssl
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from api_e2e_test import Network, fail, log, loopback_only, reserve_domain, watchdog  # noqa: E402

OPERATOR, VIEWER = "operator-token-0001", "viewer-token-00001"  # >= 16 characters
TICKET_TTL_MS, MAX_TICKETS = 1000, 3


def write_private(path, text):
    with open(os.open(path, os.O_WRONLY | os.O_CREAT, 0o600), "w") as f:
        f.write(text)


def gateway_argv(args, network, work, name, http_listen, extra=()):
    return [args.gateway, "--config", f"{work}/{name}.json", "--domain", str(network.domain),
            "--db", f"{work}/{name}.db", "--listen", "127.0.0.1:0", "--http-listen", http_listen,
            "--http-root", args.web_root, *extra]


def check_config_refusal(args, network, work):
    """The rule at config check: exit 2 before binding; --insecure lifts it."""
    with open(f"{work}/plain.json", "w") as f:
        json.dump({}, f)
    for address in ("192.0.2.10:8443", "0.0.0.0:0"):
        out = subprocess.run(gateway_argv(args, network, work, "plain", address), text=True,
                             capture_output=True, timeout=30)
        want = f"gateway.http.listen: {address} is not a loopback address"
        if out.returncode != 2 or want not in out.stderr or "--insecure" not in out.stderr:
            fail(f"plaintext HTTP on {address}: exit {out.returncode}, stderr {out.stderr!r}; "
                 f"expected exit 2 with {want!r}")
        log(f"plaintext HTTP on {address}: exit 2: {out.stderr.strip()}")
    # With --insecure the check passes; binding 192.0.2.10 (not this host's) fails, no packet sent.
    out = subprocess.run(gateway_argv(args, network, work, "plain", "192.0.2.10:8443",
                                      ["--insecure"]), text=True, capture_output=True, timeout=60)
    if out.returncode != 1 or "http.listen: cannot listen on 192.0.2.10:8443" not in out.stderr:
        fail(f"--insecure: exit {out.returncode}, stderr {out.stderr[-600:]!r}; expected the config "
             "check to pass and the bind to fail (exit 1)")
    log("--insecure: the config check passes; the bind on 192.0.2.10 fails (exit 1)")


def start_tls_gateway(args, network, work, certs, name, require_client_certificate):
    tokens = os.path.join(work, "tokens")
    write_private(tokens, f"{OPERATOR} alice operator\n{VIEWER} bob viewer\n")
    config = {"access": {"tokens_file": tokens},
              "tls": {"cert_file": f"{certs}/server.crt", "key_file": f"{certs}/server.key",
                      "client_ca_file": f"{certs}/ca.crt",
                      "require_client_certificate": require_client_certificate},
              "http": {"feed_ticket_ttl_ms": TICKET_TTL_MS, "max_feed_tickets": MAX_TICKETS}}
    with open(f"{work}/{name}.json", "w") as f:
        json.dump(config, f)
    gateway = network.start(name, gateway_argv(args, network, work, name, "127.0.0.1:0"),
                            capture_stdout=True)
    return https_port(network, name, gateway)


def https_port(network, name, gateway):
    """The web view's port from the gateway's first lines of stdout (it must print https)."""
    grpc_line = gateway.stdout.readline().strip()
    web_line = gateway.stdout.readline().strip()
    if not web_line.startswith("web page: https://127.0.0.1:"):
        fail(f"{name} printed {grpc_line!r} / {web_line!r}; expected an https page; log:\n"
             f"{network.tail(name)}")
    return int(web_line.rstrip("/").rsplit(":", 1)[1])


def tls_context(certs, ca="ca.crt", client=None):
    context = ssl.create_default_context(cafile=f"{certs}/{ca}")
    if client:
        context.load_cert_chain(f"{certs}/{client}.crt", f"{certs}/{client}.key")
    return context


def request(port, context, path, token=None, method="GET", body=None):
    """(status, parsed JSON body or raw text, headers) over HTTPS to 127.0.0.1:port."""
    conn = http.client.HTTPSConnection("127.0.0.1", port, context=context, timeout=10)
    headers = {"Authorization": "Bearer " + token} if token else {}
    if method == "POST":
        headers["Content-Type"] = "application/json"
    conn.request(method, path, body=body if body is not None else (b"" if method == "POST"
                                                                  else None), headers=headers)
    response = conn.getresponse()
    if response.getheader("Content-Type", "").startswith("text/event-stream"):
        conn.close()  # a live feed was opened: its body never ends
        return response.status, {"message": "(a live feed)"}, dict(response.getheaders())
    raw = response.read()
    conn.close()
    try:
        payload = json.loads(raw or b"{}")
    except ValueError:
        payload = raw.decode(errors="replace")
    return response.status, payload, dict(response.getheaders())


def expect_handshake_failure(port, context, what):
    try:
        with socket.create_connection(("127.0.0.1", port), timeout=10) as sock:
            with context.wrap_socket(sock, server_hostname="127.0.0.1") as tls:
                # TLS 1.3: a refused client certificate shows at the first read.
                tls.sendall(b"GET /api/v1/config HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")
                data = tls.recv(100)
                if data:
                    fail(f"{what}: the handshake succeeded and the server answered {data!r}")
    except (ssl.SSLError, ConnectionResetError, BrokenPipeError) as error:
        log(f"{what}: handshake refused ({type(error).__name__}: {error})")
        return
    fail(f"{what}: the connection closed without a TLS error")


def check_tls(port, certs):
    good = tls_context(certs)
    status, config, _ = request(port, good, "/api/v1/config")
    if status != 200 or "tokens_required" not in config:
        fail(f"GET /api/v1/config over TLS: {status} {config}")
    status, page, headers = request(port, good, "/")
    if status != 200 or "<html" not in str(page).lower():
        fail(f"GET / over TLS: {status} {str(page)[:200]!r}")
    status, me, _ = request(port, good, "/api/v1/whoami", OPERATOR)
    if status != 200 or me.get("role") != "operator":
        fail(f"whoami over TLS with the operator's token: {status} {me}")
    log(f"HTTPS verified against ca.crt: page, config, whoami = {me}")
    expect_handshake_failure(port, tls_context(certs, ca="rogue-ca.crt"),
                             "a client trusting another CA (rogue-ca.crt)")
    expect_handshake_failure(port, tls_context(certs, client="rogue-client"),
                             "a client certificate from an untrusted CA")
    with socket.create_connection(("127.0.0.1", port), timeout=10) as sock:
        sock.sendall(b"GET /api/v1/config HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")
        try:
            answer = sock.recv(100)
        except ConnectionResetError:
            answer = b""
    if answer.startswith(b"HTTP/"):
        fail(f"plaintext HTTP to the HTTPS port was answered: {answer!r}")
    log(f"plaintext HTTP to the HTTPS port: no HTTP answer ({answer[:16]!r})")


def check_no_token_in_url(port, certs):
    good = tls_context(certs)
    for path in (f"/api/v1/events?access_token={OPERATOR}",
                 f"/api/v1/trackers?access_token={OPERATOR}", f"/?access_token={OPERATOR}"):
        status, reply, _ = request(port, good, path)
        if status != 401 or "access_token" not in str(reply.get("message", "")):
            fail(f"GET {path}: {status} {reply}; expected 401 naming access_token")
    log(f"?access_token= refused on the feed, the API and the page: 401 {reply['message']!r}")


def ticket(port, context, token):
    status, reply, _ = request(port, context, "/api/v1/events/tickets", token, "POST")
    if status != 200 or len(reply.get("ticket", "")) != 64:
        fail(f"POST /api/v1/events/tickets: {status} {reply}")
    return reply["ticket"]


def open_feed(port, context, ticket_value):
    """(status, first line or JSON error): the feed with ?ticket=."""
    conn = http.client.HTTPSConnection("127.0.0.1", port, context=context, timeout=10)
    conn.request("GET", f"/api/v1/events?ticket={ticket_value}")
    response = conn.getresponse()
    if response.status == 200:
        kind = response.getheader("Content-Type", "")
        line = response.readline()  # the first frame's first line (an event or a keep-alive)
        conn.close()
        return 200, (kind, line)
    body = json.loads(response.read() or b"{}")
    conn.close()
    return response.status, body


def check_tickets(port, certs):
    good = tls_context(certs)
    status, reply, _ = request(port, good, "/api/v1/events/tickets", None, "POST")
    if status != 401:
        fail(f"POST /api/v1/events/tickets without a token: {status} {reply}, expected 401")
    t = ticket(port, good, VIEWER)
    status, (kind, line) = open_feed(port, good, t)
    if status != 200 or not kind.startswith("text/event-stream") or not line:
        fail(f"the feed with a fresh ticket: {status} {kind!r} {line!r}")
    log(f"the feed through a ticket over TLS: 200 {kind}, first line {line!r}")
    status, reply = open_feed(port, good, t)
    if status != 401 or "already used" not in reply.get("message", ""):
        fail(f"a replayed ticket: {status} {reply}, expected 401 'already used'")
    log(f"a replayed ticket: 401 {reply['message']!r}")
    status, reply = open_feed(port, good, "0" * 64)
    if status != 401:
        fail(f"an unknown ticket: {status} {reply}, expected 401")
    stale = ticket(port, good, VIEWER)
    time.sleep(TICKET_TTL_MS / 1000 + 0.3)
    status, reply = open_feed(port, good, stale)
    if status != 401 or "expired" not in reply.get("message", ""):
        fail(f"a ticket older than {TICKET_TTL_MS} ms: {status} {reply}, expected 401 'expired'")
    log(f"an expired ticket: 401 {reply['message']!r}")
    for _ in range(MAX_TICKETS):
        ticket(port, good, VIEWER)
    status, reply, _ = request(port, good, "/api/v1/events/tickets", VIEWER, "POST")
    if status != 503 or "outstanding" not in reply.get("message", ""):
        fail(f"ticket {MAX_TICKETS + 1} outstanding: {status} {reply}, expected 503")
    log(f"ticket {MAX_TICKETS + 1} while {MAX_TICKETS} are outstanding: 503 {reply['message']!r}")


def check_required_client_certificate(args, network, work, certs):
    port = start_tls_gateway(args, network, work, certs, "gateway-mtls", True)
    expect_handshake_failure(port, tls_context(certs),
                             "require_client_certificate: a client without a certificate")
    status, me, _ = request(port, tls_context(certs, client="client-operator"), "/api/v1/whoami",
                            OPERATOR)
    if status != 200 or me.get("role") != "operator":
        fail(f"require_client_certificate: whoami with client-operator.crt: {status} {me}")
    log("require_client_certificate: served with client-operator.crt")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for name in ("gateway", "web-root", "certs-script"):
        parser.add_argument("--" + name, required=True)
    args = parser.parse_args()
    watchdog(110)  # ctest TIMEOUT 120
    here = os.path.dirname(os.path.abspath(__file__))
    loopback_only(os.path.join(here, "..", "..", "..", "deploy", "cyclonedds", "loopback.xml"))
    work = tempfile.mkdtemp(prefix="ldst-web-security-")
    certs = os.path.join(work, "certs")
    subprocess.run(["bash", args.certs_script, certs, "operator"], check=True,
                   capture_output=True, timeout=60)
    domain, _lock = reserve_domain()
    network = Network(work, domain)
    try:
        check_config_refusal(args, network, work)
        port = start_tls_gateway(args, network, work, certs, "gateway", False)
        check_tls(port, certs)
        check_no_token_in_url(port, certs)
        check_tickets(port, certs)
        check_required_client_certificate(args, network, work, certs)
        network.check_running()
    finally:
        codes = network.stop_all()
        log(f"exit codes: {codes}")
    if any(code != 0 for code in codes.values()):
        fail(f"processes did not exit cleanly: {codes}")
    print("1 passed, 0 failed")


if __name__ == "__main__":
    main()
