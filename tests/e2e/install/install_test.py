#!/usr/bin/env python3
"""Installed data paths (common/service/installed_data.hpp) and ldst-probe's host.env
(common/service/host_env.hpp), with the real binaries of the build tree.

1. Run from the build tree, ldst-gateway --help names the source tree's web page and loopback
   config as its defaults.
2. Copied into a prefix laid out as cmake/LdstInstall.cmake does (PREFIX/bin, PREFIX/share/ldst),
   the same binary names PREFIX's, and really uses them: started without CYCLONEDDS_URI and
   without --http-root it serves PREFIX/share/ldst/web/index.html (a copy marked for this test),
   and the relocated ldst-probe, also without CYCLONEDDS_URI, sees it on the bus.
3. ldst-probe --host-env FILE: with neither CYCLONEDDS_URI nor LDST_DOMAIN in its environment it
   finds the gateway on the file's LDST_DOMAIN; LDST_DOMAIN in the environment wins over the
   file (the gateway is then not seen); the file's LDST_SITE applies (another site: not seen);
   a malformed file is refused with exit 2 naming the line.
Every process this starts is stopped at the end, also on failure."""

import argparse
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import urllib.request


def fail(message):
    print(f"FAIL: {message}", file=sys.stderr)
    sys.exit(1)


def clean_env(**extra):
    env = {k: v for k, v in os.environ.items()
           if k not in ("CYCLONEDDS_URI", "LDST_DOMAIN", "LDST_SITE")}
    env.update(extra)
    return env


def help_defaults(binary):
    out = subprocess.run([binary, "--help"], env=clean_env(), capture_output=True, text=True,
                         timeout=30, check=True).stdout
    root = re.search(r"^  http\.root:\s+(\S+)$", out, re.M)
    uri = re.search(r"^  CYCLONEDDS_URI: (\S+)", out, re.M)
    if not root or not uri:
        fail(f"{binary} --help names no defaults:\n{out}")
    return root.group(1), uri.group(1)


# The gateway's ProcessStatus id: the probes match it alone (other tests on this machine may run
# a gateway on the same domain).
PROCESS_ID = f"install-test-gateway-{os.getpid()}"


def probe(binary, args, env, timeout_ms=15000):
    result = subprocess.run([binary, "--process-id", PROCESS_ID, "--timeout-ms", str(timeout_ms)]
                            + args,
                            env=env, capture_output=True, text=True, timeout=60)
    return result.returncode, result.stdout, result.stderr


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--gateway", required=True)
    parser.add_argument("--probe", required=True)
    parser.add_argument("--source-dir", required=True)
    args = parser.parse_args()
    source = os.path.realpath(args.source_dir)
    loopback = os.path.join(source, "deploy/cyclonedds/loopback.xml")

    # 1. From the build tree: the source tree's files.
    root, uri = help_defaults(args.gateway)
    if os.path.realpath(root) != os.path.join(source, "services/gateway/web/page"):
        fail(f"build-tree gateway: http.root default {root}, not the source tree's page")
    if uri != "file://" + loopback:
        fail(f"build-tree gateway: CYCLONEDDS_URI default {uri}, not {loopback}")
    print(f"build tree: http.root {root}, CYCLONEDDS_URI {uri}")

    work = tempfile.mkdtemp(prefix="ldst-install-test.")
    gateway = None
    try:
        # 2. A prefix as LdstInstall lays it out.
        prefix = os.path.join(work, "prefix")
        os.makedirs(os.path.join(prefix, "bin"))
        shutil.copytree(os.path.join(source, "deploy/cyclonedds"),
                        os.path.join(prefix, "share/ldst/cyclonedds"))
        shutil.copytree(os.path.join(source, "services/gateway/web/page"),
                        os.path.join(prefix, "share/ldst/web"))
        marker = f"<!-- relocated page {os.getpid()} -->"
        with open(os.path.join(prefix, "share/ldst/web/index.html"), "a") as f:
            f.write(marker + "\n")
        gateway_bin = shutil.copy2(args.gateway, os.path.join(prefix, "bin/ldst-gateway"))
        probe_bin = shutil.copy2(args.probe, os.path.join(prefix, "bin/ldst-probe"))
        root, uri = help_defaults(gateway_bin)
        if root != os.path.join(prefix, "share/ldst/web"):
            fail(f"relocated gateway: http.root default {root}, not {prefix}/share/ldst/web")
        prefix_uri = "file://" + os.path.join(prefix, "share/ldst/cyclonedds/loopback.xml")
        if uri != prefix_uri:
            fail(f"relocated gateway: CYCLONEDDS_URI default {uri}, not {prefix_uri}")
        print(f"relocated: http.root {root}, CYCLONEDDS_URI {uri}")

        domain = random.randint(100, 199)
        log = open(os.path.join(work, "gateway.log"), "w")
        gateway = subprocess.Popen(
            [gateway_bin, "--db", os.path.join(work, "gateway.db"), "--listen", "127.0.0.1:0",
             "--http-listen", "127.0.0.1:0", "--domain", str(domain), "--process-id", PROCESS_ID],
            env=clean_env(), stdout=subprocess.PIPE, stderr=log, text=True)
        page_url = None
        deadline = time.monotonic() + 60
        while page_url is None and time.monotonic() < deadline:
            line = gateway.stdout.readline()
            if not line:
                break
            m = re.match(r"web page: (http://\S+)", line)
            if m:
                page_url = m.group(1)
        if page_url is None:
            log.flush()
            fail(f"relocated gateway printed no web page line (exit {gateway.poll()}):\n"
                 + open(os.path.join(work, "gateway.log")).read()[-2000:])
        page = urllib.request.urlopen(page_url, timeout=10).read().decode()
        if marker not in page:
            fail(f"{page_url} is not {prefix}/share/ldst/web/index.html")
        print(f"relocated gateway serves {prefix}/share/ldst/web at {page_url}")

        rc, out, err = probe(probe_bin, ["--domain", str(domain), "--host-env", ""], clean_env())
        if rc != 0:
            fail(f"relocated probe (no CYCLONEDDS_URI) did not see the gateway: exit {rc}\n{err}")
        print(f"relocated probe, default DDS config: {out.strip()}")

        # 3. host.env.
        host_env = os.path.join(work, "host.env")
        with open(host_env, "w") as f:
            f.write(f"# test host.env\nLDST_DOMAIN={domain}\nLDST_SITE=\n"
                    f"CYCLONEDDS_URI=file://{loopback}\n")
        rc, out, err = probe(args.probe, ["--host-env", host_env], clean_env())
        if rc != 0:
            fail(f"probe with --host-env (domain {domain} from the file): exit {rc}\n{err}")
        if "set LDST_DOMAIN LDST_SITE CYCLONEDDS_URI" not in err:
            fail(f"probe did not say what the file set:\n{err}")
        print(f"host.env: seen on the file's domain: {out.strip()}")

        rc, _, err = probe(args.probe, ["--host-env", host_env],
                           clean_env(LDST_DOMAIN=str(domain + 1)), timeout_ms=2000)
        if rc != 1 or "kept from the environment: LDST_DOMAIN" not in err:
            fail(f"LDST_DOMAIN={domain + 1} in the environment did not win (exit {rc}):\n{err}")
        print("host.env: the environment's LDST_DOMAIN wins (not seen)")

        with open(host_env, "a") as f:
            f.write("LDST_SITE=another-site\n")
        rc, _, err = probe(args.probe, ["--host-env", host_env], clean_env(), timeout_ms=2000)
        if rc != 1:
            fail(f"the file's LDST_SITE=another-site was not applied (exit {rc}):\n{err}")
        print("host.env: the file's LDST_SITE applies (another site: not seen)")

        with open(host_env, "a") as f:
            f.write("not an assignment\n")
        rc, _, err = probe(args.probe, ["--host-env", host_env], clean_env(), timeout_ms=2000)
        if rc != 2 or f"{host_env}:6" not in err:
            fail(f"a malformed host.env: exit {rc}, not 2 naming line 6:\n{err}")
        print("host.env: a malformed line is refused (exit 2, names the line)")
    finally:
        if gateway is not None and gateway.poll() is None:
            gateway.send_signal(signal.SIGTERM)
            try:
                gateway.wait(timeout=20)
            except subprocess.TimeoutExpired:
                gateway.kill()
                gateway.wait()
        shutil.rmtree(work, ignore_errors=True)
    if gateway.returncode != 0:
        fail(f"relocated gateway exited {gateway.returncode} on SIGTERM")
    print("PASS")


if __name__ == "__main__":
    main()
