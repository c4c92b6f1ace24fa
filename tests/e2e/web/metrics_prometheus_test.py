#!/usr/bin/env python3
"""e2e: a real Prometheus scrapes the gateway's /metrics and its query API sees the numbers move.

Runs, on loopback with a DDS domain of its own and a temp folder: ldst-positioning, ldst-gateway
(HTTPS web view on 127.0.0.1 from a test certificate made by deploy/security/make-grpc-certs.sh,
a tokens file: /metrics needs a viewer), ldst-ingest playing a simulated tracker at 1000 Hz, and
Debian's prometheus (2.x) with a scrape config in the temp folder: job ldst-gateway scrapes
https://127.0.0.1:<web port>/metrics every 1 s with a viewer's token (authorization
credentials_file) and the test CA; job ldst-gateway-no-token scrapes the same without one; the
rule file deploy/prometheus/ldst-alerts.yml is loaded. Prometheus listens on 127.0.0.1:<free
port>, its storage in the temp folder. Checks:
  * ldst-positioning runs with the process id `positioning "e2e" \\ 1`, so label values must be
    escaped for Prometheus to parse the page and find that id;
  * the test's own requests: /metrics without a token -> 401, with the viewer's -> 200,
    Content-Type text/plain; version=0.0.4;
  * /api/v1/targets: ldst-gateway health "up" (the test fails when it is down, with its
    lastError), ldst-gateway-no-token "down" with a 401 (the access rule holds for Prometheus);
  * /api/v1/query: ldst_gateway_positions_stored_total rises between two queries 3 s apart while
    the ingest plays, and so does the ingest's ProcessStatus counter
    ldst_process_observations_out_total; ldst_process_state{kind="positioning",
    process_id=<that id>,state="running"} is 1 and
    {kind="sensor-ingest",state="running"} is 1; the store latency histogram has observations;
  * /api/v1/rules: every alert of ldst-alerts.yml is loaded and evaluated without error (health
    "ok": a rule whose query fails on the real series, e.g. with colliding label sets, fails).
Prints "1 passed, 0 failed" or "FAIL: ..." (exit 1). Every wait is bounded; every process started
is stopped.
"""

import argparse
import json
import os
import socket
import ssl
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.parse
import urllib.request

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from api_e2e_test import Network, fail, log, loopback_only, reserve_domain, watchdog  # noqa: E402
from web_security_test import gateway_argv, https_port, write_private  # noqa: E402

VIEWER = "viewer-token-00001"  # >= 16 characters
POSITIONING_ID = 'positioning "e2e" \\ 1'
NO_PROXY = urllib.request.build_opener(urllib.request.ProxyHandler({}))


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def get(url, token=None, context=None):
    """(status, body text, Content-Type) of a GET to a 127.0.0.1 URL."""
    if urllib.parse.urlparse(url).hostname != "127.0.0.1":
        fail(f"refusing to send a request off loopback: {url}")
    request = urllib.request.Request(url)
    if token:
        request.add_header("Authorization", "Bearer " + token)
    handlers = [urllib.request.ProxyHandler({})]
    if context is not None:
        handlers.append(urllib.request.HTTPSHandler(context=context))
    try:
        with urllib.request.build_opener(*handlers).open(request, timeout=10) as response:
            return response.status, response.read().decode(), response.getheader("Content-Type")
    except urllib.error.HTTPError as error:
        return error.code, error.read().decode(), error.headers.get("Content-Type")
    except (urllib.error.URLError, ConnectionError) as error:  # not listening (yet)
        return 0, str(error), None


def wait_for(what, predicate, seconds, network, step=0.5):
    deadline = time.monotonic() + seconds
    last = None
    while time.monotonic() < deadline:
        network.check_running()
        ok, last = predicate()
        if ok:
            return last
        time.sleep(step)
    fail(f"timed out after {seconds} s waiting for {what}; last seen: {last}")


class Prometheus:
    def __init__(self, port):
        self.base = f"http://127.0.0.1:{port}"

    def api(self, path, **params):
        url = f"{self.base}/api/v1/{path}"
        if params:
            url += "?" + urllib.parse.urlencode(params)
        status, body, _ = get(url)
        if status != 200:
            return None
        reply = json.loads(body)
        return reply["data"] if reply.get("status") == "success" else None

    def targets(self):
        data = self.api("targets") or {}
        return {t["labels"]["job"]: t for t in data.get("activeTargets", [])}

    def value(self, query):
        """The single value of an instant query; None when it has no result."""
        data = self.api("query", query=query)
        if not data or not data["result"]:
            return None
        return float(data["result"][0]["value"][1])


def start_gateway(args, network, work, certs):
    tokens = os.path.join(work, "tokens")
    write_private(tokens, f"{VIEWER} prometheus viewer\n")
    config = {"access": {"tokens_file": tokens},
              "tls": {"cert_file": f"{certs}/server.crt", "key_file": f"{certs}/server.key"}}
    with open(f"{work}/gateway.json", "w") as f:
        json.dump(config, f)
    gateway = network.start("gateway", gateway_argv(args, network, work, "gateway", "127.0.0.1:0",
                                                    ["--log-level", "info"]),
                            capture_stdout=True)
    return https_port(network, "gateway", gateway)


def check_direct(web_port, context):
    url = f"https://127.0.0.1:{web_port}/metrics"
    status, body, _ = get(url, None, context)
    if status != 401:
        fail(f"GET /metrics without a token: {status} {body[:200]!r}; expected 401")
    status, body, kind = get(url, VIEWER, context)
    if status != 200 or not (kind or "").startswith("text/plain; version=0.0.4"):
        fail(f"GET /metrics with the viewer's token: {status}, Content-Type {kind!r}")
    if "# TYPE ldst_gateway_store_batch_duration_seconds histogram" not in body:
        fail(f"/metrics lacks the store latency histogram:\n{body[:1500]}")
    log(f"/metrics: 401 without a token, 200 {kind!r} with the viewer's ({len(body)} bytes)")


def write_prometheus_config(args, work, certs, web_port):
    token_file = os.path.join(work, "viewer.token")
    write_private(token_file, VIEWER + "\n")
    target = f"127.0.0.1:{web_port}"
    # JSON is YAML: the config is written with json.dump.
    config = {
        "global": {"scrape_interval": "1s", "scrape_timeout": "900ms",
                   "evaluation_interval": "1s"},
        "rule_files": [os.path.abspath(args.rules)],
        "scrape_configs": [
            {"job_name": "ldst-gateway", "metrics_path": "/metrics", "scheme": "https",
             "tls_config": {"ca_file": f"{certs}/ca.crt"},
             "authorization": {"type": "Bearer", "credentials_file": token_file},
             "static_configs": [{"targets": [target]}]},
            {"job_name": "ldst-gateway-no-token", "metrics_path": "/metrics", "scheme": "https",
             "tls_config": {"ca_file": f"{certs}/ca.crt"},
             "static_configs": [{"targets": [target]}]},
        ],
    }
    path = os.path.join(work, "prometheus.yml")
    with open(path, "w") as f:
        json.dump(config, f, indent=1)
    return path


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for name in ("ingest", "positioning", "gateway", "web-root", "scenario", "certs-script",
                 "rules", "prometheus"):
        parser.add_argument("--" + name, required=True)
    args = parser.parse_args()
    watchdog(110)  # ctest TIMEOUT 120
    here = os.path.dirname(os.path.abspath(__file__))
    loopback_only(os.path.join(here, "..", "..", "..", "deploy", "cyclonedds", "loopback.xml"))
    work = tempfile.mkdtemp(prefix="ldst-metrics-test-")
    domain, _lock = reserve_domain()
    network = Network(work, domain)
    certs = os.path.join(work, "certs")
    subprocess.run(["bash", args.certs_script, certs], check=True, capture_output=True, timeout=60)
    context = ssl.create_default_context(cafile=f"{certs}/ca.crt")
    log(f"work {work}, DDS domain {domain}")
    try:
        d = ["--domain", str(domain), "--log-level", "info"]
        # A process id with a quote and a backslash: /metrics must escape them in label values,
        # or Prometheus cannot parse the page (target down) or reads another id.
        network.start("positioning", [args.positioning, *d, "--process-id", POSITIONING_ID])
        web_port = start_gateway(args, network, work, certs)
        check_direct(web_port, context)
        network.start("ingest", [args.ingest, *d, "--tracker", "tracker-fast", "--source", "sim",
                                 "--scenario", args.scenario, "--seed", "2", "--speed", "1"])
        port = free_port()
        config = write_prometheus_config(args, work, certs, web_port)
        network.start("prometheus", [
            args.prometheus, f"--config.file={config}", f"--storage.tsdb.path={work}/tsdb",
            f"--web.listen-address=127.0.0.1:{port}", "--log.level=warn"])
        prom = Prometheus(port)

        def targets_scraped():
            t = prom.targets()
            scraped = all(t.get(j, {}).get("health") in ("up", "down")
                          for j in ("ldst-gateway", "ldst-gateway-no-token"))
            return scraped, {j: (v["health"], v.get("lastError")) for j, v in t.items()}
        health = wait_for("Prometheus to scrape both targets", targets_scraped, 40, network)
        if health["ldst-gateway"][0] != "up":
            fail(f"Prometheus' target ldst-gateway is down: {health['ldst-gateway']}")
        no_token = health["ldst-gateway-no-token"]
        if no_token[0] != "down" or "401" not in (no_token[1] or ""):
            fail(f"the scrape without a token: {no_token}; expected down with a 401")
        log(f"targets: {health}")

        def stored():
            v = prom.value("sum(ldst_gateway_positions_stored_total)")
            return v is not None and v > 0, v
        first = wait_for("positions stored, in Prometheus", stored, 30, network)
        observed = 'sum(ldst_process_observations_out_total{kind="sensor-ingest",scope="process"})'
        first_observed = prom.value(observed)
        time.sleep(3.0)  # three scrapes later
        second = prom.value("sum(ldst_gateway_positions_stored_total)")
        if second is None or second <= first:
            fail(f"ldst_gateway_positions_stored_total did not rise in 3 s: {first} -> {second}")
        second_observed = prom.value(observed)
        if first_observed is None or second_observed is None or second_observed <= first_observed:
            fail(f"{observed} did not rise in 3 s: {first_observed} -> {second_observed}")
        log(f"ldst_gateway_positions_stored_total {first:.0f} -> {second:.0f}, {observed} "
            f"{first_observed:.0f} -> {second_observed:.0f} in 3 s")
        if prom.targets()["ldst-gateway"]["health"] != "up":
            fail(f"the target went down: {prom.targets()['ldst-gateway']}")
        promql_id = POSITIONING_ID.replace("\\", "\\\\").replace('"', '\\"')
        for q in (f'ldst_process_state{{kind="positioning",process_id="{promql_id}",'
                  'state="running"}',
                  'ldst_process_state{kind="sensor-ingest",state="running"}'):
            state = wait_for(q, lambda q=q: ((v := prom.value(q)) == 1.0, v), 10, network)
            log(f"{q} = {state}")
        batches = prom.value("sum(ldst_gateway_store_batch_duration_seconds_count)")
        if not batches or batches <= 0:
            fail(f"the store latency histogram has no observations: {batches}")
        p99 = prom.value("histogram_quantile(0.99, "
                         "rate(ldst_gateway_store_batch_duration_seconds_bucket[10s]))")
        log(f"store batches observed: {batches:.0f}; p99 batch transaction {p99} s")

        with open(args.rules) as f:
            wanted = {line.split(":", 1)[1].strip() for line in f
                      if line.strip().startswith("- alert:")}
        def rules_evaluated():
            groups = (prom.api("rules") or {}).get("groups", [])
            health = {r["name"]: (r.get("health"), r.get("lastError")) for g in groups
                      for r in g["rules"]}
            bad = {n: health.get(n, ("missing", "")) for n in wanted
                   if health.get(n, ("missing",))[0] != "ok"}
            return bool(wanted) and not bad, bad or health
        loaded = wait_for("every alert rule evaluated without error", rules_evaluated, 10, network)
        log(f"{len(wanted)} alert rules loaded by Prometheus: {sorted(loaded)}")
    finally:
        codes = network.stop_all()
        log(f"exit codes: {codes}")
    bad = {n: c for n, c in codes.items() if c != 0 and n != "ingest"}
    if bad:
        fail(f"processes did not exit cleanly: {bad}")
    print("1 passed, 0 failed")


if __name__ == "__main__":
    main()
