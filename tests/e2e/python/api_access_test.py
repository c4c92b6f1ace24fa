#!/usr/bin/env python3
"""The ldst.v1 gRPC API from Python with TLS, mutual TLS and bearer tokens (issue 11, Access).

Makes a test PKI with deploy/security/make-grpc-certs.sh (openssl), writes a tokens file (mode
600), starts the real ldst-gateway on 127.0.0.1 with TLS, a client CA and the tokens, and checks
from a Python client generated from proto/ldst/v1/ldst.proto (helpers shared with
api_e2e_test.py):
  * TLS + the viewer's token lists trackers; the viewer may not create a reference point
    (PERMISSION_DENIED); no credentials is UNAUTHENTICATED;
  * TLS + the operator's token creates one; the admin's client certificate (mTLS, no token)
    deletes it; a client certificate from a CA the gateway does not trust is refused;
  * the admin reads both calls, with their identities, through ListAuditRecords.
Exit 0 = pass; "FAIL: ..." and exit 1 otherwise. Every process started is stopped.
"""

import argparse
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from api_e2e_test import (Network, expect_error, fail, generate_client, grpc, log,  # noqa: E402
                          loopback_only, reserve_domain, wait_listening, wait_serving, watchdog)

TOKENS = {"viewer": "py-viewer-token-4c1f9a0e", "operator": "py-operator-token-9d2e7b13",
          "admin": "py-admin-token-51aa06c7"}


def read(path):
    with open(path, "rb") as f:
        return f.read()


def start_gateway(net, args, work_dir, domain, config):
    gateway = net.start("gateway", [args.gateway, "--listen", "127.0.0.1:0", "--config", config,
                                    "--db", os.path.join(work_dir, "gateway.db"),
                                    "--domain", str(domain)], capture_stdout=True)
    return f"127.0.0.1:{wait_listening(net, gateway)}"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gateway", required=True, help="path of the ldst-gateway binary")
    parser.add_argument("--proto-dir", required=True, help="folder holding ldst/v1/ldst.proto")
    parser.add_argument("--certs-script", required=True, help="deploy/security/make-grpc-certs.sh")
    parser.add_argument("--loopback-xml", required=True, help="deploy/cyclonedds/loopback.xml")
    args = parser.parse_args()
    watchdog(80)  # ctest TIMEOUT 90
    loopback_only(args.loopback_xml)
    domain, domain_lock = reserve_domain()
    work_dir = tempfile.mkdtemp(prefix="ldst-api-access-")
    pki = os.path.join(work_dir, "pki")
    subprocess.run(["bash", args.certs_script, pki, "admin", "operator", "viewer"], check=True,
                   stdout=subprocess.DEVNULL, timeout=120)
    tokens = os.path.join(work_dir, "tokens")
    with open(os.open(tokens, os.O_WRONLY | os.O_CREAT, 0o600), "w") as f:
        for role, token in TOKENS.items():
            f.write(f"{token} py-{role} {role}\n")
    config = os.path.join(work_dir, "gateway.json")
    with open(config, "w") as f:
        f.write('{"tls": {"cert_file": "%s", "key_file": "%s", "client_ca_file": "%s"}, '
                '"access": {"tokens_file": "%s", "certificates": {"ldst-admin": "admin"}}}'
                % (f"{pki}/server.crt", f"{pki}/server.key", f"{pki}/ca.crt", tokens))
    ldst_pb2, ldst_pb2_grpc = generate_client(args.proto_dir, os.path.join(work_dir, "gen"))

    net = Network(work_dir, domain)
    passed = False
    try:
        target = start_gateway(net, args, work_dir, domain, config)
        ca = read(f"{pki}/ca.crt")

        def stub(client=None):
            key = read(f"{pki}/{client}.key") if client else None
            cert = read(f"{pki}/{client}.crt") if client else None
            channel = grpc.secure_channel(target, grpc.ssl_channel_credentials(ca, key, cert),
                                          options=[("grpc.enable_http_proxy", 0)])
            return channel, ldst_pb2_grpc.TrackerApiStub(channel)

        def token(role):
            return [("authorization", f"Bearer {TOKENS[role]}")]

        channel, api = stub()
        wait_serving(channel, 20.0)  # health needs no role
        log(f"gateway SERVING with TLS on {target}")
        api.ListTrackers(ldst_pb2.ListTrackersRequest(), timeout=10, metadata=token("viewer"))
        expect_error(grpc.StatusCode.UNAUTHENTICATED,
                     lambda: api.ListTrackers(ldst_pb2.ListTrackersRequest(), timeout=10),
                     "ListTrackers without credentials")
        create = ldst_pb2.CreateReferencePointRequest(
            reference_point_id="PY1", reference_point=ldst_pb2.ReferencePoint(lat_deg=10, lon_deg=20))
        details = expect_error(grpc.StatusCode.PERMISSION_DENIED,
                               lambda: api.CreateReferencePoint(create, timeout=10,
                                                                metadata=token("viewer")),
                               "CreateReferencePoint as viewer")
        if "py-viewer" not in details:
            fail(f"the denial does not name the identity: {details!r}")
        api.CreateReferencePoint(create, timeout=10, metadata=token("operator"))
        log("TLS + tokens: viewer reads, viewer denied a write, operator creates")

        _, admin = stub("client-admin")
        admin.DeleteReferencePoint(ldst_pb2.DeleteReferencePointRequest(name="referencePoints/PY1"),
                                   timeout=10)
        _, rogue = stub("rogue-client")
        expect_error(grpc.StatusCode.UNAVAILABLE,
                     lambda: rogue.ListTrackers(ldst_pb2.ListTrackersRequest(), timeout=5),
                     "a client certificate from a foreign CA")
        log("mTLS: the admin's certificate deletes; a foreign CA's certificate is refused")

        records = admin.ListAuditRecords(ldst_pb2.ListAuditRecordsRequest(), timeout=10).audit_records
        seen = [(r.identity, r.identity_source, r.method, r.status_code) for r in records]
        want = [("ldst-admin", "certificate", "DeleteReferencePoint", 0),
                ("py-operator", "token", "CreateReferencePoint", 0),
                ("py-viewer", "token", "CreateReferencePoint", grpc.StatusCode.PERMISSION_DENIED.value[0])]
        if seen != want:
            fail(f"audit records {seen} != {want}")
        log(f"audit: {len(records)} records, newest first, with identities and results")
        passed = True
    finally:
        codes = net.stop_all()
        domain_lock.close()
        if passed and codes.get("gateway") != 0:
            fail(f"gateway exit code {codes.get('gateway')} after SIGTERM")
    print("PASS: Python client with TLS, mTLS and bearer tokens")


if __name__ == "__main__":
    main()
