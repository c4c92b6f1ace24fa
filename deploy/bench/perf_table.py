#!/usr/bin/env python3
"""The performance table (docs/performance.md) from one run of the project's benchmarks, each
figure as a ratio to its peer measured in the same run, and the CI check on those ratios.

Runs, in this order, from --build-dir:
  core_bench        the positioning kernel with covariance (the peer of the service's CPU per
                    observation), the batch calibration of 1,000 sightings, the network solve of
                    3 trackers x 40 targets x 20 sightings (CPU time, Google Benchmark JSON)
  bus_bench         the pipeline (ingest writer -> ldst-positioning -> reader) at 10 trackers and
                    at 200 trackers, latency at 1 kHz and 10 kHz, ddsperf's raw one-hop
                    throughput and round trips (the pipeline's peer)
  bus_bench_secure  the same pipeline plain and with the default DDS Security governance in one
                    run (ENCRYPT data, SIGN submessages)
  grpc_bench        SQLite store inserts and paginated queries beside the DDS -> store rate
Each bench prints its own output (kept in the log); this script reads their summary lines.

usage: deploy/bench/perf_table.py [--build-dir build] [--short] [--write docs/performance.md]
                                  [--check deploy/bench/baseline-short.json]
                                  [--save-baseline FILE]
  --short          a bounded CI version (about a minute): smaller rates and durations; its
                   ratios are compared with a baseline made by a --short run too
  --check FILE     exit 1 when a ratio is more than 2x worse than FILE's (ratios only, never
                   absolute times: a slower machine moves a figure and its peer together)
  --save-baseline  write this run's ratios to FILE (JSON)
Exit 0 when every bench ran and the check (if any) passed; 1 otherwise; 2 on bad usage.
"""

import argparse
import datetime
import json
import os
import platform
import re
import subprocess
import sys

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
LOOPBACK = f"file://{REPO}/deploy/cyclonedds/loopback.xml"
TOLERANCE = 2.0  # a ratio may move this far (either way it worsens) before --check fails

# The runs: name -> (argv after the program, full-length args, short args).
CORE_FILTER = ("^BM_LocateTargetWithCovariance$|^BM_BatchCalibration/1000$|"
               "^BM_NetworkCalibration/40$")
BUS_10 = {
    "full": ["--duration-s", "30", "--throughput-rates", "100000,50000", "--trackers", "10",
             "--rates", "1000,10000", "--latency-s", "5", "--ddsperf-s", "10"],
    "short": ["--duration-s", "3", "--throughput-rates", "20000", "--trackers", "10",
              "--rates", "1000,10000", "--latency-s", "2", "--ddsperf-s", "2"],
}
BUS_200 = {
    "full": ["--duration-s", "30", "--throughput-rates", "100000", "--trackers", "200",
             "--rates", "1000", "--latency-s", "1", "--ddsperf-s", "0"],
    "short": ["--duration-s", "3", "--throughput-rates", "20000", "--trackers", "200",
              "--rates", "1000", "--latency-s", "1", "--ddsperf-s", "0"],
}
SECURE = {
    "full": ["--duration-s", "10", "--throughput-rates", "10000", "--trackers", "10",
             "--rates", "2000", "--latency-s", "5", "--ddsperf-s", "0"],
    "short": ["--duration-s", "3", "--throughput-rates", "5000", "--trackers", "10",
              "--rates", "2000", "--latency-s", "2", "--ddsperf-s", "0"],
}
GRPC = {
    "full": ["--positions", "1000000", "--stream-positions", "100000", "--stream-seconds", "2",
             "--sightings", "1000", "--runs", "5"],
    "short": ["--positions", "100000", "--stream-positions", "20000", "--stream-seconds", "1",
              "--sightings", "200", "--runs", "2"],
}

# bus_bench's summary and phase lines (tests/bench/bus_bench.cpp, Print and "==== summary").
THROUGHPUT = re.compile(
    r"throughput at (?P<rate>\d+) obs/s \((?P<trackers>\d+) trackers, (?P<s>[\d.]+) s\): "
    r"received (?P<received>\d+) obs/s, (?P<missing>\d+) of (?P<published>\d+) missing")
PHASE_CPU = re.compile(
    r"^throughput\S*\s+(?P<rate>\d+)/s x\s*(?P<trackers>\d+) trk .*?missing (?P<missing>\d+) "
    r".*?service CPU (?P<cpu>[\d.]+) us/obs", re.M)
RAW = re.compile(r"ddsperf pub/sub raw throughput \(one hop, 200 B\): (?P<rate>\d+) samples/s")
LATENCY = re.compile(r"latency at\s+(?P<rate>\d+) Hz .*?p50\s+(?P<p50>[\d.]+) us\s+"
                     r"p99\s+(?P<p99>[\d.]+) us\s+max\s+(?P<max>[\d.]+) us\s+missing (?P<missing>\d+)")
ROUND_TRIP = re.compile(r"ddsperf ping/pong\s+(?P<rate>\d+) Hz, 200 B, round trip: "
                        r"p50\s+(?P<p50>[\d.]+) us\s+p99\s+(?P<p99>[\d.]+) us")
# grpc_bench's lines.
STORE_INSERT = re.compile(r"store insert\s+(?P<n>\d+) positions\s+[\d.]+ s\s+(?P<rate>\d+) "
                          r"positions/s")
STORE_QUERY = re.compile(r"query \(paginated\)\s+(?P<n>\d+) positions\s+[\d.]+ s\s+"
                         r"(?P<rate>\d+) positions/s")
DDS_STORE = re.compile(r"DDS -> store @(?P<offered>\d+/s|max)\s+(?P<n>\d+) positions\s+[\d.]+ s\s+"
                       r"(?P<rate>\d+) positions/s committed .*?lost on DDS (?P<lost>\d+), "
                       r"store-dropped (?P<dropped>\d+)")


def run(label, argv, env=None):
    """Runs one bench; its whole output goes to our stdout (the log); returns (rc, output)."""
    print(f"==== {label}: {' '.join(argv)}", flush=True)
    done = subprocess.run(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          text=True, check=False)
    print(done.stdout, flush=True)
    if done.returncode != 0:
        print(f"perf_table: {label} exited {done.returncode}", file=sys.stderr)
    return done.returncode, done.stdout


def number(x):
    """Whole numbers with thousands separators from 1000 up, else 4 significant digits."""
    return f"{x:,.0f}" if abs(x) >= 1000 else f"{x:.4g}"


class Table:
    """Rows of (figure, value, unit, peer, peer value, ratio, better, aim)."""

    def __init__(self):
        self.rows = []
        self.ratios = {}  # key -> (ratio, "higher" | "lower")

    def add(self, key, figure, value, unit, peer="", peer_value=None, better="lower", aim="",
            met=None, checked=True):
        """checked=False: in the table, not in the CI check (a p99 against ddsperf's p99, or a
        rate bounded by the offered rate, moves more than 2x with the machine's load)."""
        ratio = None
        if peer_value not in (None, 0) and value is not None:
            ratio = value / peer_value
            if checked:
                self.ratios[key] = (ratio, better)
        self.rows.append((figure, value, unit, peer, peer_value, ratio, aim, met))

    def markdown(self):
        out = ["| figure | value | peer (same run) | peer value | ratio | aim | met |",
               "| --- | ---: | --- | ---: | ---: | --- | --- |"]
        for figure, value, unit, peer, peer_value, ratio, aim, met in self.rows:
            v = "n/a" if value is None else f"{number(value)} {unit}".strip()
            pv = "" if peer_value is None else number(peer_value)
            r = "" if ratio is None else f"{ratio:.3g}"
            m = "" if met is None else ("yes" if met else "**no**")
            out.append(f"| {figure} | {v} | {peer} | {pv} | {r} | {aim} | {m} |")
        return "\n".join(out)


def core_figures(build, short):
    argv = [f"{build}/tests/bench/core_bench", f"--benchmark_filter={CORE_FILTER}",
            "--benchmark_format=json", f"--benchmark_min_time={0.1 if short else 0.5}"]
    print(f"==== core_bench: {' '.join(argv)}", flush=True)
    done = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                          check=False)
    if done.returncode != 0:
        print(done.stdout, done.stderr, file=sys.stderr)
        return None
    scale = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}
    cpu_us = {b["name"]: b["cpu_time"] * scale[b["time_unit"]]
              for b in json.loads(done.stdout)["benchmarks"]}
    for name, us in cpu_us.items():
        print(f"{name}: {us:.3f} us CPU")
    return cpu_us


def phase_cpu(output, trackers, rate):
    """service CPU us/obs of the throughput phase at that rate and tracker count."""
    for m in PHASE_CPU.finditer(output):
        if int(m["trackers"]) == trackers and int(m["rate"]) == rate:
            return float(m["cpu"]), int(m["missing"])
    return None, None


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build-dir", default=os.path.join(REPO, "build"))
    parser.add_argument("--short", action="store_true")
    parser.add_argument("--write", help="markdown file to write the table into")
    parser.add_argument("--check", help="baseline JSON of ratios to compare with")
    parser.add_argument("--save-baseline", help="write this run's ratios here (JSON)")
    args = parser.parse_args()
    build = os.path.abspath(args.build_dir)
    length = "short" if args.short else "full"
    env = dict(os.environ, CYCLONEDDS_URI=LOOPBACK)
    failed = []
    table = Table()

    cpu = core_figures(build, args.short)
    if cpu is None:
        failed.append("core_bench")
        cpu = {}
    kernel_us = cpu.get("BM_LocateTargetWithCovariance")

    bus = f"{build}/tests/bench/bus_bench"
    rc10, out10 = run("bus_bench, 10 trackers", [bus] + BUS_10[length], env)
    rc200, out200 = run("bus_bench, 200 trackers", [bus] + BUS_200[length], env)
    rcs, outs = run("bus_bench_secure", [sys.executable, f"{REPO}/tests/bench/bus_bench_secure.py",
                                         "--build-dir", build, "--"] + SECURE[length], env)
    rcg, outg = run("grpc_bench", [f"{build}/tests/bench/grpc_bench"] + GRPC[length], env)
    for label, rc in (("bus_bench 10", rc10), ("bus_bench 200", rc200),
                      ("bus_bench_secure", rcs), ("grpc_bench", rcg)):
        if rc != 0:
            failed.append(label)

    raw = RAW.search(out10)
    raw_rate = float(raw["rate"]) if raw else None
    short = args.short
    for trackers, out in ((10, out10), (200, out200)):
        for m in THROUGHPUT.finditer(out):
            if int(m["trackers"]) != trackers:
                continue
            rate, received, missing = int(m["rate"]), float(m["received"]), int(m["missing"])
            lossless = missing == 0
            table.add(f"pipeline_over_raw_{trackers}_{rate}",
                      f"pipeline at {rate:,} obs/s offered, {trackers} trackers, {m['s']} s "
                      f"({missing} of {int(m['published']):,} missing)",
                      received, "obs/s", "ddsperf pub/sub raw, one hop, 200 B", raw_rate,
                      better="higher", aim=">= 0.5 and lossless", met=lossless and raw_rate
                      is not None and received / raw_rate >= 0.5 if rate >= 100000 else lossless,
                      checked=not short)  # a short run's rate is the offered one
            service_cpu, _ = phase_cpu(out, trackers, rate)
            if service_cpu is not None:
                table.add(f"service_cpu_over_kernel_{trackers}_{rate}",
                          f"positioning CPU per observation at {rate:,} obs/s, {trackers} "
                          "trackers", service_cpu, "us",
                          "core_bench BM_LocateTargetWithCovariance (CPU)", kernel_us,
                          better="lower", aim="<= 2", met=kernel_us is not None and
                          service_cpu / kernel_us <= 2)
    trips = {int(m["rate"]): m for m in ROUND_TRIP.finditer(out10)}
    for m in LATENCY.finditer(out10):
        rate = int(m["rate"])
        trip = trips.get(rate)
        aim_p99 = 1000 if rate >= 10000 else 2000
        p50, p99 = float(m["p50"]), float(m["p99"])
        table.add(f"latency_p99_{rate}", f"latency p99 at {rate:,} Hz (publish -> position, "
                  "two hops)", p99, "us", "ddsperf ping/pong round trip p99",
                  float(trip["p99"]) if trip else None, better="lower",
                  aim=f"<= {aim_p99} us", met=p99 <= aim_p99, checked=False)
        table.add(f"latency_p50_{rate}", f"latency p50 at {rate:,} Hz", p50, "us",
                  "ddsperf ping/pong round trip p50", float(trip["p50"]) if trip else None,
                  better="lower", aim="<= 100 us", met=p50 <= 100)

    # bus_bench_secure prints the plain run then the secured one (each bus_bench's summary).
    halves = outs.split("==== secured:")
    if len(halves) == 2:
        plain, secured = halves
        for m_plain, m_sec in zip(THROUGHPUT.finditer(plain), THROUGHPUT.finditer(secured)):
            rate = int(m_sec["rate"])
            missing = int(m_sec["missing"])
            table.add(f"secured_over_plain_{rate}",
                      f"secured pipeline at {rate:,} obs/s offered ({missing} of "
                      f"{int(m_sec['published']):,} missing)", float(m_sec["received"]), "obs/s",
                      "plain pipeline, same run", float(m_plain["received"]), better="higher",
                      aim="lossless (at 10,000 obs/s in the full run)", met=missing == 0)
        for m_plain, m_sec in zip(LATENCY.finditer(plain), LATENCY.finditer(secured)):
            rate = int(m_sec["rate"])
            p99 = float(m_sec["p99"])
            table.add(f"secured_p99_over_plain_{rate}",
                      f"secured latency p99 at {rate:,} Hz", p99, "us",
                      "plain p99, same run", float(m_plain["p99"]), better="lower",
                      aim="<= 5000 us", met=p99 <= 5000, checked=False)
    else:
        failed.append("bus_bench_secure output")

    insert = STORE_INSERT.search(outg)
    query = STORE_QUERY.search(outg)
    streams = list(DDS_STORE.finditer(outg))
    insert_rate = float(insert["rate"]) if insert else None
    if insert:
        table.add("store_insert", f"SQLite store insert, {int(insert['n']):,} positions "
                  "(batches of 1000)", insert_rate, "positions/s")
    if query:
        table.add("store_query_over_insert", "paginated query (pages of 1000)",
                  float(query["rate"]), "positions/s", "SQLite store insert", insert_rate,
                  better="higher")
    seen_max = False
    for m in streams:
        lost = int(m["lost"]) + int(m["dropped"])
        offered = m["offered"]
        if offered == "max":
            if seen_max:
                continue  # grpc_bench runs @max twice; the first is the table's
            seen_max = True
            table.add("dds_store_over_insert_max", f"DDS -> store, published as fast as it goes "
                      f"({lost} lost)", float(m["rate"]), "positions/s", "SQLite store insert",
                      insert_rate, better="higher", aim="lossless", met=lost == 0)
            continue
        rate = int(offered.split("/")[0])
        table.add(f"dds_store_over_insert_{rate}", f"DDS -> store at {rate:,}/s offered ({lost} "
                  "lost)", float(m["rate"]), "positions/s", "SQLite store insert", insert_rate,
                  better="higher", aim="lossless", met=lost == 0, checked=False)
    for key, name, label in (("batch_over_kernel", "BM_BatchCalibration/1000",
                              "batch calibration of 1,000 sightings (CPU)"),
                             ("network_over_kernel", "BM_NetworkCalibration/40",
                              "network solve, 3 trackers x 40 targets x 20 sightings (CPU)")):
        if name in cpu:
            table.add(key, label, cpu[name] / 1e3, "ms", "the kernel with covariance (CPU, ms)",
                      kernel_us / 1e3 if kernel_us else None, better="lower")

    text = table.markdown()
    print("\n==== performance table ====")
    print(text)
    if args.write:
        write_doc(args.write, text, length, build)
    if args.save_baseline:
        with open(args.save_baseline, "w", encoding="utf-8") as f:
            json.dump({k: {"ratio": r, "better": b} for k, (r, b) in sorted(table.ratios.items())},
                      f, indent=2)
            f.write("\n")
    if args.check:
        failed += check(args.check, table.ratios)
    if failed:
        print(f"perf_table: FAILED: {', '.join(failed)}", file=sys.stderr)
        return 1
    return 0


def check(path, ratios):
    """Names of the ratios more than TOLERANCE worse than the baseline's (missing ones too)."""
    with open(path, encoding="utf-8") as f:
        baseline = json.load(f)
    bad = []
    print(f"\n==== check against {path} (a ratio may worsen up to {TOLERANCE}x) ====")
    for key, want in sorted(baseline.items()):
        if key not in ratios:
            print(f"{key:<36} baseline {want['ratio']:.4g}  now: not measured  FAIL")
            bad.append(f"{key} not measured")
            continue
        now, better = ratios[key]
        worse = want["ratio"] / now if better == "higher" else now / want["ratio"]
        verdict = "FAIL" if worse > TOLERANCE else "ok"
        print(f"{key:<36} baseline {want['ratio']:.4g}  now {now:.4g}  ({better} is better; "
              f"{worse:.2f}x as bad as the baseline)  {verdict}")
        if worse > TOLERANCE:
            bad.append(key)
    return bad


def write_doc(path, table, length, build):
    """Replaces the generated part of the doc (between the markers) with this run's table."""
    begin, end = "<!-- perf_table begin -->", "<!-- perf_table end -->"
    load = open("/proc/loadavg", encoding="utf-8").read().split()[:3]
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    body = (f"{begin}\nGenerated {stamp} by `deploy/bench/all.sh` ({length} run) on "
            f"{os.cpu_count()} cores, {platform.machine()}, load average before the run "
            f"{' '.join(load)}; build {os.path.relpath(build, REPO)}.\n\n{table}\n{end}")
    text = open(path, encoding="utf-8").read() if os.path.exists(path) else f"{begin}\n{end}\n"
    if begin not in text or end not in text:
        print(f"perf_table: {path} has no {begin} ... {end} markers", file=sys.stderr)
        sys.exit(2)
    head, rest = text.split(begin, 1)
    tail = rest.split(end, 1)[1]
    with open(path, "w", encoding="utf-8") as f:
        f.write(head + body + tail)


if __name__ == "__main__":
    sys.exit(main())
