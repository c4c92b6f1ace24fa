#!/usr/bin/env python3
"""bus_bench secured vs not, in one run: the cost of DDS Security on the observation pipeline.

Makes a DDS Security PKI in a temp folder (deploy/security/make-pki.sh), then runs bus_bench
twice with the same arguments on loopback:
  plain    CYCLONEDDS_URI = deploy/cyclonedds/loopback.xml
  secured  loopback.xml + deploy/cyclonedds/secure.xml: authentication, access control,
           encrypted discovery and data, signed submessages (the governance make-pki.sh writes);
           bus_bench (and its ddsperf runs) as identity "bench", ldst-positioning as
           "positioning"
prints both outputs, then one table of the summary figures side by side with secured/plain.

usage: tests/bench/bus_bench_secure.py [--build-dir build] [--pki-args "..."] [-- bus_bench args...]
  --pki-args   more make-pki.sh arguments, e.g. "--data-protection SIGN --metadata-protection NONE"
               to measure a lighter governance
  e.g. tests/bench/bus_bench_secure.py -- --duration-s 10 --throughput-rates 5000,2000
Exit 0 when both runs printed figures, 1 otherwise, 2 on bad usage.
"""

import argparse
import glob
import os
import re
import subprocess
import sys
import tempfile

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
LOOPBACK = f"file://{REPO}/deploy/cyclonedds/loopback.xml"
SECURE = f"{LOOPBACK},file://{REPO}/deploy/cyclonedds/secure.xml"

# (label, regex on bus_bench's summary, group names) - the lines its "==== summary ====" prints.
FIGURES = [
    (r"throughput at (?P<rate>\d+) obs/s .*?: received (?P<received>\d+) obs/s, (?P<missing>\d+) of",
     "throughput {rate}/s", [("received obs/s", "received"), ("missing", "missing")]),
    (r"latency at\s+(?P<rate>\d+) Hz .*?p50\s+(?P<p50>[\d.]+) us\s+p99\s+(?P<p99>[\d.]+) us\s+"
     r"max\s+(?P<max>[\d.]+) us",
     "latency {rate} Hz", [("p50 us", "p50"), ("p99 us", "p99"), ("max us", "max")]),
    (r"ddsperf pub/sub raw throughput \(one hop, 200 B\): (?P<rate>\d+) samples/s",
     "ddsperf pub/sub", [("samples/s", "rate")]),
    (r"ddsperf ping/pong\s+(?P<rate>\d+) Hz, 200 B, round trip: p50\s+(?P<p50>[\d.]+) us\s+"
     r"p99\s+(?P<p99>[\d.]+) us",
     "ddsperf ping/pong {rate} Hz", [("round trip p50 us", "p50"), ("round trip p99 us", "p99")]),
]


FIGURE_LINE = re.compile(r"^figure (?P<name>\S+) (?P<value>\S+) (?P<unit>[^;\n]+)", re.M)


def figure_lines(output):
    """{name: (value, unit)} of the "figure NAME VALUE UNIT..." lines of one bus_bench output."""
    return {m["name"]: (float(m["value"]), m["unit"].strip()) for m in FIGURE_LINE.finditer(output)}


def figures(output):
    """{(row, column): value} of one bus_bench output."""
    out = {}
    for pattern, row, columns in FIGURES:
        for m in re.finditer(pattern, output):
            name = row.format(**m.groupdict())
            for column, group in columns:
                out[(name, column)] = float(m.group(group))
    return out


def run(label, bus_bench, args, env):
    print(f"==== {label}: {bus_bench} {' '.join(args)}", flush=True)
    done = subprocess.run([bus_bench] + args, env=env, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True, check=False)
    print(done.stdout, flush=True)
    if done.returncode != 0:
        print(f"bus_bench_secure: the {label} run exited {done.returncode}", file=sys.stderr)
    return done.returncode, done.stdout


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build-dir", default=os.path.join(REPO, "build"))
    parser.add_argument("--pki-args", default="")
    parser.add_argument("bus_bench_args", nargs="*")
    args = parser.parse_args()
    bus_bench = os.path.join(args.build_dir, "tests", "bench", "bus_bench")
    positioning = os.path.join(args.build_dir, "services", "positioning", "ldst-positioning")
    for path in (bus_bench, positioning):
        if not os.access(path, os.X_OK):
            print(f"bus_bench_secure: {path} is not built", file=sys.stderr)
            return 2
    with tempfile.TemporaryDirectory(prefix="ldst-bench-pki-") as pki:
        made = subprocess.run(["bash", f"{REPO}/deploy/security/make-pki.sh", pki, "--days", "2"]
                              + args.pki_args.split(),
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                              check=False)
        print(made.stdout.strip(), "governance:", args.pki_args or "make-pki.sh defaults", flush=True)
        if made.returncode != 0:
            print(f"bus_bench_secure: make-pki.sh failed:\n{made.stdout}", file=sys.stderr)
            return 1
        # ldst-positioning as its own identity: a wrapper bus_bench starts instead (exec keeps
        # the pid, so bus_bench still reads its CPU time).
        wrapper = os.path.join(pki, "positioning.sh")
        with open(wrapper, "w", encoding="utf-8") as f:
            f.write(f'#!/bin/sh\nLDST_DDS_IDENTITY=positioning exec "{positioning}" "$@"\n')
        os.chmod(wrapper, 0o755)
        plain_env = dict(os.environ, LDST_BENCH_CYCLONEDDS_URI=LOOPBACK)
        # ddsperf is not an ldst process, which finds the plugin folder itself (secure.xml):
        # Debian's, /usr/lib/<multiarch>/libddsc0debian, unless the environment names one.
        plugins = os.environ.get("LDST_DDS_PLUGINS") or next(
            iter(glob.glob("/usr/lib/*/libddsc0debian")), "")
        secure_env = dict(os.environ, LDST_BENCH_CYCLONEDDS_URI=SECURE, LDST_DDS_PKI=pki,
                          LDST_DDS_IDENTITY="bench", LDST_DDS_PLUGINS=plugins)
        plain_rc, plain = run("plain", bus_bench, args.bus_bench_args, plain_env)
        secure_rc, secure = run("secured", bus_bench,
                                args.bus_bench_args + ["--positioning", wrapper], secure_env)
    a, b = figures(plain), figures(secure)
    print("==== DDS Security cost (same machine, same run) ====")
    print(f"{'figure':<28} {'column':<20} {'plain':>12} {'secured':>12} {'secured/plain':>14}")
    for key in a:
        if key not in b:
            continue
        ratio = f"{b[key] / a[key]:.2f}" if a[key] else "-"
        print(f"{key[0]:<28} {key[1]:<20} {a[key]:>12.1f} {b[key]:>12.1f} {ratio:>14}")
    # Every figure of both runs as one line each: the secured value with the plain one of the
    # same run as its peer (bus_bench's own figure format, for tables and the CI ratio stage).
    fa, fb = figure_lines(plain), figure_lines(secure)
    print("==== figures (figure NAME VALUE UNIT; peer NAME VALUE UNIT; ratio secured/plain) ====")
    for name, (value, unit) in fb.items():
        if name not in fa:
            continue
        peer = fa[name][0]
        ratio = f"{value / peer:.3f}" if peer else "nan"
        print(f"figure secured_{name} {value:.6g} {unit}; peer plain_{name} {peer:.6g} {unit}; "
              f"ratio {ratio}")
    ok = plain_rc == 0 and secure_rc == 0 and a and b
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
