#!/usr/bin/env python3
"""The scale benchmark of deploy/README.md ("Scale"): N trackers at R Hz each into one central
gateway + calibration (a benchmark, not a test: it prints a table row per N and fails only when
the network does not come up or not every tracker is stored).

Two modes:
  --mode netns (default; root): the namespaces of tests/e2e/multihost/netns.py, one tracker host
      per tracker running ldst-ingest (its own simulated tracker) and ldst-positioning, and a
      central host with ldst-gateway and ldst-calibration. Two processes per tracker: up to ~16
      trackers on a 2-core machine.
  --mode single-host: every process on this host's loopback (deploy/cyclonedds/loopback.xml,
      a random domain): one ldst-ingest simulating all N trackers, one ldst-positioning, the
      gateway and calibration, with LDST_REPLAY_MAX_TRACKERS=N. For 64..200 trackers, where
      400 tracker-host processes would not fit 2 cores.
Each simulated tracker makes R target sightings/s plus 2 reference sightings/s.
Measured:
  discovery_s     ingest started -> the gateway has positions of all N trackers
                  (includes ingest computing its 240 s simulated scenarios at start-up)
  stored_per_s    positions the gateway stored per second (trackers list counters) over --window
  cpu_%           CPU of each process kind over the window (mean per process for trackers)
  gateway_rss_mib the gateway's resident memory at the end of the window (VmRSS; peak VmHWM)
  tx_B_per_s      bytes per second a tracker host sends on its link (netns mode only)
  query_ms        median wall time of `ldstctl positions query --page-size 100` on central
                  while it ingests (includes starting ldstctl, ~10-20 ms of it)

usage: sudo deploy/bench/scale.py --build-dir build --trackers 4 8 16 [--rate-hz 100]
       deploy/bench/scale.py --mode single-host --build-dir build --trackers 64 128 200 \
           --rate-hz 10
"""

import argparse
import csv
import io
import json
import os
import random
import signal
import socket
import subprocess
import statistics
import sys
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "tests", "e2e", "multihost"))
import netns  # noqa: E402  (netns mode)

TICKS_PER_S = os.sysconf("SC_CLK_TCK")


def cpu_seconds(pid):
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICKS_PER_S  # utime + stime


def rss_mib(pid):
    """(VmRSS, VmHWM) of `pid` in MiB."""
    values = {}
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            key, _, rest = line.partition(":")
            if key in ("VmRSS", "VmHWM"):
                values[key] = int(rest.split()[0]) / 1024
    return values.get("VmRSS", 0.0), values.get("VmHWM", 0.0)


def scenario_for(work, index, rate_hz):
    base = json.load(open(f"{REPO}/deploy/compose/scenarios/tracker-a.json"))
    tracker = f"trk-{index:03d}"
    base.update(tracker_id=tracker, name=tracker, target_rate_hz=rate_hz, duration_s=240)
    base["observer"] = {"lat_deg": 45.0 + 0.01 * index, "lon_deg": 120.0, "height_m": 50.0}
    base["target"] = dict(base["target"], target_id=f"T{index:02d}")
    base["references"] = [dict(r, reference_id=f"{tracker}-{r['reference_id']}")
                          for r in base["references"]]
    path = f"{work}/{tracker}.json"
    json.dump(base, open(path, "w"))
    return tracker, path


def stored(net, ctl):
    out = net.run("central", [ctl, "trackers", "list", "--all", "--format", "csv"]).stdout
    return {r["tracker_id"]: int(r["target_positions_stored"])
            for r in csv.DictReader(io.StringIO(out))}


def run_one(args, n, bins):
    work = tempfile.mkdtemp(prefix=f"ldst-scale-{n}.")
    os.makedirs(f"{work}/logs")
    hosts = [f"trk-{i:03d}" for i in range(n)]
    with netns.Topology(f"lsc{os.getpid()}", ["central", *hosts], REPO, f"{work}/logs",
                        subnet=78) as net:
        net.start("central", "gateway", [bins["gateway"], "--listen", "127.0.0.1:50051", "--db",
                                         f"{work}/gateway.db"])
        net.start("central", "calibration", [bins["calibration"], "--db", f"{work}/cal.db"])
        net.run("central", [bins["ldstctl"], "health", "check", "--wait", "30s"])
        t0 = time.monotonic()
        for i, host in enumerate(hosts):
            tracker, path = scenario_for(work, i, args.rate_hz)
            net.start(host, f"positioning-{host}", [bins["positioning"]])
            net.start(host, f"ingest-{host}", [bins["ingest"], "--tracker", tracker, "--source",
                                               "sim", "--scenario", path, "--speed", "realtime"])
        while len(stored(net, bins["ldstctl"])) < n:
            if time.monotonic() - t0 > 120:
                raise SystemExit(f"N={n}: not all trackers stored within 120 s")
            time.sleep(0.5)
        discovery_s = time.monotonic() - t0
        time.sleep(3)  # steady state
        procs = {name: p for name, (_h, p) in net.procs.items()}
        cpu0 = {name: cpu_seconds(p.pid) for name, p in procs.items()}
        tx0 = {h: net.counters(h)["tx_bytes"] for h in hosts}
        s0, w0 = sum(stored(net, bins["ldstctl"]).values()), time.monotonic()
        latencies = []
        while time.monotonic() - w0 < args.window:
            q = time.monotonic()
            net.run("central", [bins["ldstctl"], "positions", "query", "--tracker", "trk-000",
                                "--page-size", "100", "--start", "now-5s", "--format", "csv"])
            latencies.append((time.monotonic() - q) * 1000)
            time.sleep(0.5)
        dt = time.monotonic() - w0
        s1 = sum(stored(net, bins["ldstctl"]).values())
        cpu = {name: (cpu_seconds(p.pid) - cpu0[name]) / dt * 100 for name, p in procs.items()}
        tx = [(net.counters(h)["tx_bytes"] - tx0[h]) / dt for h in hosts]
        rss, hwm = rss_mib(procs["gateway"].pid)
    kinds = lambda prefix: [v for k, v in cpu.items() if k.startswith(prefix)]
    return {"trackers": n, "mode": "netns", "rate_hz": args.rate_hz, "discovery_s": discovery_s,
            "gateway_rss_mib": rss, "gateway_hwm_mib": hwm,
            "stored_per_s": (s1 - s0) / dt, "expected_per_s": n * args.rate_hz,
            "cpu_gateway_%": cpu["gateway"], "cpu_calibration_%": cpu["calibration"],
            "cpu_ingest_%": statistics.fmean(kinds("ingest-")),
            "cpu_positioning_%": statistics.fmean(kinds("positioning-")),
            "tx_B_per_s_per_tracker": statistics.fmean(tx),
            "query_ms_median": statistics.median(latencies), "queries": len(latencies)}


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def run_single_host(args, n, bins):
    """Every process on loopback; one ingest simulates all n trackers."""
    work = tempfile.mkdtemp(prefix=f"ldst-scale-1h-{n}.")
    domain = str(random.randint(1, 200))
    port = free_port()
    server = f"127.0.0.1:{port}"
    env = dict(os.environ, CYCLONEDDS_URI=f"file://{REPO}/deploy/cyclonedds/loopback.xml",
               LDST_REPLAY_MAX_TRACKERS=str(n))
    procs = {}

    def start(name, argv):
        log = open(f"{work}/{name}.log", "w")
        procs[name] = subprocess.Popen([*argv, "--domain", domain], env=env, stdout=log,
                                       stderr=log)

    def ctl(*argv):
        return subprocess.run([bins["ldstctl"], *argv, "--server", server], env=env,
                              capture_output=True, text=True, timeout=60)

    def stored_now():
        out = ctl("trackers", "list", "--all", "--format", "csv").stdout
        return {r["tracker_id"]: int(r["target_positions_stored"])
                for r in csv.DictReader(io.StringIO(out))}

    try:
        start("gateway", [bins["gateway"], "--listen", server, "--db", f"{work}/gateway.db"])
        start("calibration", [bins["calibration"], "--db", f"{work}/cal.db"])
        start("positioning", [bins["positioning"]])
        if ctl("health", "check", "--wait", "30s").returncode != 0:
            raise SystemExit(f"N={n}: the gateway did not come up (logs in {work})")
        trackers = []
        for i in range(n):
            tracker, path = scenario_for(work, i, args.rate_hz)
            trackers.append({"tracker_id": tracker,
                             "sim": {"scenario": path, "seed": i + 1, "speed": "realtime"}})
        config = f"{work}/ingest.json"
        json.dump({"wait_for_readers": 3, "wait_for_readers_s": 60, "trackers": trackers},
                  open(config, "w"))
        t0 = time.monotonic()
        start("ingest", [bins["ingest"], "--config", config])
        while len(stored_now()) < n:
            if procs["ingest"].poll() is not None:
                raise SystemExit(f"N={n}: ingest exited {procs['ingest'].returncode} "
                                 f"(log {work}/ingest.log)")
            if time.monotonic() - t0 > 180:
                raise SystemExit(f"N={n}: not all trackers stored within 180 s (logs in {work})")
            time.sleep(0.5)
        discovery_s = time.monotonic() - t0
        time.sleep(3)  # steady state
        cpu0 = {name: cpu_seconds(p.pid) for name, p in procs.items()}
        s0, w0 = sum(stored_now().values()), time.monotonic()
        latencies = []
        while time.monotonic() - w0 < args.window:
            q = time.monotonic()
            ctl("positions", "query", "--tracker", "trk-000", "--page-size", "100", "--start",
                "now-5s", "--format", "csv")
            latencies.append((time.monotonic() - q) * 1000)
            time.sleep(0.5)
        dt = time.monotonic() - w0
        final = stored_now()
        s1 = sum(final.values())
        cpu = {name: (cpu_seconds(p.pid) - cpu0[name]) / dt * 100 for name, p in procs.items()}
        rss, hwm = rss_mib(procs["gateway"].pid)
        missing = [t["tracker_id"] for t in trackers if final.get(t["tracker_id"], 0) == 0]
        if missing:
            raise SystemExit(f"N={n}: no positions stored for {missing[:5]}...")
    finally:
        for p in procs.values():
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for p in procs.values():
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
    return {"trackers": n, "mode": "single-host", "rate_hz": args.rate_hz,
            "discovery_s": discovery_s, "stored_per_s": (s1 - s0) / dt,
            "expected_per_s": n * args.rate_hz, "cpu_gateway_%": cpu["gateway"],
            "gateway_rss_mib": rss, "gateway_hwm_mib": hwm,
            "cpu_calibration_%": cpu["calibration"], "cpu_ingest_%": cpu["ingest"],
            "cpu_positioning_%": cpu["positioning"], "tx_B_per_s_per_tracker": float("nan"),
            "query_ms_median": statistics.median(latencies), "queries": len(latencies)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build-dir", default=f"{REPO}/build")
    ap.add_argument("--trackers", type=int, nargs="+", default=[4, 8, 16])
    ap.add_argument("--rate-hz", type=int, default=100)
    ap.add_argument("--window", type=float, default=20.0, help="measurement window, s")
    ap.add_argument("--mode", choices=["netns", "single-host"], default="netns")
    args = ap.parse_args()
    b = os.path.abspath(args.build_dir)
    bins = {"gateway": f"{b}/services/gateway/ldst-gateway",
            "calibration": f"{b}/services/calibration/ldst-calibration",
            "positioning": f"{b}/services/positioning/ldst-positioning",
            "ingest": f"{b}/services/ingest/ldst-ingest",
            "ldstctl": f"{b}/services/ldstctl/ldstctl"}
    header = ("| trackers | mode | discovery s | stored/s (expected) | CPU gateway % "
              "| gateway RSS MiB (peak) | CPU calibration % | CPU ingest % (each) "
              "| CPU positioning % (each) | tx B/s per tracker | query ms (median) |")
    print(header)
    print("|---" * 11 + "|")
    for n in args.trackers:
        r = (run_single_host if args.mode == "single-host" else run_one)(args, n, bins)
        print(f"| {n} | {r['mode']} | {r['discovery_s']:.1f} "
              f"| {r['stored_per_s']:.0f} ({r['expected_per_s']}) "
              f"| {r['cpu_gateway_%']:.1f} | {r['gateway_rss_mib']:.0f} ({r['gateway_hwm_mib']:.0f}) "
              f"| {r['cpu_calibration_%']:.1f} "
              f"| {r['cpu_ingest_%']:.1f} | {r['cpu_positioning_%']:.1f} "
              f"| {r['tx_B_per_s_per_tracker']:.0f} | {r['query_ms_median']:.1f} |", flush=True)
        print(json.dumps(r), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
