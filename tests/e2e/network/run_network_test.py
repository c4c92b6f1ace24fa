#!/usr/bin/env python3
"""e2e: deploy/run-network.sh end to end, bounded.

Runs the script (real processes on loopback, the gRPC API through ldstctl) with a short scenario
(deploy/config/scenario-paper12-short.json: the paper's condition 12 in 40 s), in a process group
of its own so that a hang is cut off (SIGTERM to the group, then SIGKILL) within --timeout.
Passes when the script exits 0, prints an after-calibration error at ~1 km for every target, each
below 2 m, and each below its before-calibration error, and when it stored reference sightings
both without and with the run's calibration (the web page's residuals before and after). Prints "1 passed, 0 failed" or
"FAIL: ..." (exit 1).
"""

import argparse
import csv
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time


def fail(message):
    print(f"FAIL: {message}", file=sys.stderr, flush=True)
    sys.exit(1)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--script", required=True, help="deploy/run-network.sh")
    parser.add_argument("--build-dir", required=True)
    parser.add_argument("--scenario", required=True)
    parser.add_argument("--speed", default="4")
    parser.add_argument("--collect", default="30")
    parser.add_argument("--reproduce-runs", default="100")
    parser.add_argument("--timeout", type=float, default=85.0, help="seconds before the run is cut off")
    parser.add_argument("--limit-m", type=float, default=2.0, help="after-calibration error bound at 1 km")
    args = parser.parse_args()

    out_dir = tempfile.mkdtemp(prefix="ldst-network-test-")
    command = ["bash", args.script, "--build-dir", args.build_dir, "--out", out_dir,
               "--scenario", args.scenario, "--speed", args.speed, "--collect", args.collect,
               "--reproduce-runs", args.reproduce_runs, "--max-seconds", str(int(args.timeout) - 5)]
    print("running: " + " ".join(command), flush=True)
    start = time.monotonic()
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            stdin=subprocess.DEVNULL, start_new_session=True)
    try:
        output, _ = proc.communicate(timeout=args.timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGTERM)  # the script's trap stops what it started
        try:
            output, _ = proc.communicate(timeout=15)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            output, _ = proc.communicate()
        print(output)
        fail(f"run-network.sh did not finish within {args.timeout} s")
    elapsed = time.monotonic() - start
    print(output, flush=True)
    print(f"run-network.sh exited {proc.returncode} after {elapsed:.1f} s", flush=True)
    if proc.returncode != 0:
        fail(f"run-network.sh exited with {proc.returncode}")

    pattern = r"^(before|after) calibration: (\S+) error at 1 km ([0-9.]+) m"
    found = {}
    for kind, target, value in re.findall(pattern, output, flags=re.MULTILINE):
        found.setdefault(target, {})[kind] = float(value)
    if not found:
        fail("no 'after calibration: <target> error at 1 km <x> m' line in the output")
    for target, errors in sorted(found.items()):
        if "after" not in errors or "before" not in errors:
            fail(f"target {target}: before or after error missing ({errors})")
        if not errors["after"] < args.limit_m:
            fail(f"target {target}: error at 1 km after calibration {errors['after']} m >= {args.limit_m} m")
        if not errors["after"] < errors["before"]:
            fail(f"target {target}: calibration did not reduce the error at 1 km ({errors})")
        print(f"{target}: error at 1 km {errors['before']:.3f} m before, {errors['after']:.3f} m after")
    # The web page's reference residuals (services/gateway/web/page/app.js, drawResiduals): its
    # "before" are the stored reference sightings (target_id empty) without a calibration, its
    # "after" those with the run's calibration. Both must be there.
    with open(os.path.join(out_dir, "run.json")) as f:
        calibration = json.load(f)["calibration"]
    with open(os.path.join(out_dir, "positions-all.csv")) as f:
        references = [r for r in csv.DictReader(f) if not r["target_id"]]
    before = sum(1 for r in references if not r["calibration"])
    after = sum(1 for r in references if r["calibration"] == calibration)
    print(f"reference sightings stored: {before} before the calibration, {after} with {calibration}")
    if before == 0 or after == 0:
        fail(f"the web page's reference residuals would show before {before} · after {after}")
    # The script stops what it started: nothing of this run may be left.
    leftover = subprocess.run(["pgrep", "-f", out_dir], capture_output=True, text=True).stdout.split()
    if leftover:
        fail(f"processes of this run still alive: {leftover}")
    subprocess.run(["rm", "-rf", out_dir], check=False)
    print("1 passed, 0 failed")


if __name__ == "__main__":
    main()
