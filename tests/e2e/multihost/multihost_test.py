#!/usr/bin/env python3
"""The three-host test: lds-tracker across hosts made of network namespaces (netns.py).

Hosts trk-a and trk-b (ldst-ingest simulating their tracker at its own place with its own errors,
deploy/compose/scenarios/, and ldst-positioning) and central (ldst-calibration, ldst-gateway)
share one DDS domain over a bridge with unicast discovery only, each with its role's Cyclone
config (deploy/cyclonedds/tracker.xml, central.xml); every process of the first site runs with
LDST_SITE=site-1. Checks, in order, each printed with its figures:

  1. discovery across hosts: a probe on central sees trk-a's ingest (time from its start), and
     the gateway stores positions from both trackers;
  2. bytes on trk-a's link per observation (veth counters over a steady window);
  3. a calibration run for tracker-b requested over gRPC on central changes tracker-b's
     positions and calibration version only: tracker-a's version and positions are unchanged;
  4. trk-b's processes restarted after that calibration was published get it (transient-local
     across hosts) and apply it from their first observation;
  5. trk-a's link cut for 10 s and restored: its observations resume; sent / received / lost
     for the cut (positions by observation_sequence against `ldst simulate`'s truth) and the
     time to resume are printed; lost must stay within the history depth;
  6. a second site (LDST_SITE=site-2) on the same domain and hosts never reaches site-1's
     gateway, though its processes are on the bus (a site-2 probe on central sees them);
  7. a tracker host (trk-c, LDST_CENTRAL=central.ldst, a name) started before that name
     resolves there: its processes wait, logging each attempt ("dds_peer_unresolved"), and once
     the name is put in trk-c's /etc/hosts they start DDS and central stores its positions
     (Cyclone resolves peer names once: before the wait, such a tracker stayed isolated).

Exit 0 pass, 1 fail, 77 skipped (namespaces cannot be made here: the reason is printed).
"""

import argparse
import csv
import io
import json
import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import netns  # noqa: E402

SKIP = 77
SITE = "site-1"
CUT_S = 10.0
TARGET_POSITIONS_DEPTH = 100  # kTargetPositions history per (tracker, target): common/bus/qos.hpp


class Failure(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)
    print(f"  ok: {message}")


class Network:
    """The running test network: binaries, the topology, gRPC through ldstctl on central."""

    def __init__(self, net, build_dir, repo_root, work):
        self.net = net
        self.work = work
        self.repo = repo_root
        b = build_dir
        self.bin = {
            "ingest": f"{b}/services/ingest/ldst-ingest",
            "positioning": f"{b}/services/positioning/ldst-positioning",
            "calibration": f"{b}/services/calibration/ldst-calibration",
            "gateway": f"{b}/services/gateway/ldst-gateway",
            "ldstctl": f"{b}/services/ldstctl/ldstctl",
            "probe": f"{b}/services/probe/ldst-probe",
            "ldst": f"{b}/services/ldst/ldst",
        }
        for name, path in self.bin.items():
            if not os.access(path, os.X_OK):
                raise Failure(f"{path} is not built (ldst target of {name})")

    def scenario(self, tracker):
        return f"{self.repo}/deploy/compose/scenarios/{tracker}.json"

    def ctl(self, *args, timeout=60):
        result = self.net.run("central", [self.bin["ldstctl"], *args], timeout=timeout)
        if result.returncode != 0:
            raise Failure(f"ldstctl {' '.join(args)} exited {result.returncode}: "
                          f"{result.stderr.strip()[-400:]}")
        return result.stdout

    def probe_args(self, timeout_ms, filters):
        # --host-env "": the test's settings only, never an installed /etc/ldst/host.env.
        args = [self.bin["probe"], "--domain", "0", "--host-env", "", "--timeout-ms",
                str(timeout_ms)]
        for key, value in filters.items():
            args += [f"--{key.replace('_', '-')}", value]
        return args

    def probe(self, site=SITE, host="central", timeout_ms=20000, **filters):
        return self.net.run(host, self.probe_args(timeout_ms, filters), env={"LDST_SITE": site},
                            timeout=timeout_ms / 1000 + 15)

    def start_central(self):
        db = f"{self.work}/db"
        os.makedirs(db, exist_ok=True)
        site = {"LDST_SITE": SITE}
        self.net.start("central", "gateway", [self.bin["gateway"], "--domain", "0", "--listen",
                       "127.0.0.1:50051", "--db", f"{db}/gateway.db"], env=site)
        self.net.start("central", "calibration", [self.bin["calibration"], "--domain", "0",
                       "--db", f"{db}/calibration.db"], env=site)
        self.ctl("health", "check", "--wait", "30s")

    def start_tracker(self, host, tracker, seed, site=SITE, tag="", tracker_id=None):
        """positioning, then ingest (simulating `tracker`'s scenario) on `host`."""
        self.start_positioning(host, site, tag)
        self.start_ingest(host, tracker, seed, site, tag, tracker_id)

    def start_positioning(self, host, site=SITE, tag=""):
        name = f"positioning-{host}{tag}"
        self.net.start(host, name, [self.bin["positioning"], "--domain", "0", "--process-id",
                                    name], env={"LDST_SITE": site})
        return name

    def start_ingest(self, host, tracker, seed, site=SITE, tag="", tracker_id=None):
        name = f"ingest-{host}{tag}"
        self.net.start(host, name, [
            self.bin["ingest"], "--domain", "0", "--process-id", name, "--tracker",
            tracker_id or tracker, "--source", "sim", "--scenario", self.scenario(tracker),
            "--seed", str(seed), "--speed", "realtime", "--publish-references"],
            env={"LDST_SITE": site})
        return name

    def start_probe(self, name, site=SITE, timeout_ms=30000, **filters):
        """A probe on central running in the background (started before what it waits for, so
        that it is on the bus when that announces itself)."""
        self.net.start("central", name, self.probe_args(timeout_ms, filters),
                       env={"LDST_SITE": site})

    def wait_probe(self, name, timeout_s=40):
        proc = self.net.procs[name][1]
        proc.wait(timeout_s)
        return proc.returncode, open(f"{self.net.logs_dir}/{name}.out").read().strip()

    def trackers(self):
        rows = csv.DictReader(io.StringIO(self.ctl("trackers", "list", "--format", "csv")))
        return {r["tracker_id"]: r for r in rows}

    def positions(self, tracker, start="now-10m"):
        out = self.ctl("positions", "query", "--tracker", tracker, "--all", "--page-size", "1000",
                       "--start", start, "--end", "now+1h", "--format", "csv", "--deadline", "30s")
        return list(csv.DictReader(io.StringIO(out)))

    def wait_for(self, what, predicate, timeout_s, poll_s=0.3):
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            for name, (_host, proc) in self.net.procs.items():
                if proc.poll() is not None and proc.returncode != 0 and not name.startswith(("old-", "probe-")):
                    raise Failure(f"{name} exited {proc.returncode}:\n{self.net.tail(name)}")
            value = predicate()
            if value:
                return value
            time.sleep(poll_s)
        raise Failure(f"{what}: not within {timeout_s:.0f} s")


def rfc3339(t_s):
    return time.strftime("%Y-%m-%dT%H:%M:%S", time.gmtime(t_s)) + f".{int(t_s % 1 * 1e6):06d}Z"


def discovery(n, figures):
    print("== 1. discovery across hosts")
    n.start_probe("probe-discovery", kind="sensor-ingest", tracker="tracker-a")
    time.sleep(1.0)  # the probe is on the bus
    t0 = time.monotonic()
    n.start_tracker("trk-a", "tracker-a", 1)
    n.start_tracker("trk-b", "tracker-b", 2)
    code, seen = n.wait_probe("probe-discovery")
    figures["discovery_s"] = time.monotonic() - t0
    check(code == 0, f"central's probe sees trk-a's ingest {figures['discovery_s']:.2f} s after "
          f"trk-a's processes started ({seen or n.net.tail('probe-discovery', 3)})")

    def both_stored():
        t = n.trackers()
        return all(int(t.get(k, {}).get("target_positions_stored", 0)) > 0
                   for k in ("tracker-a", "tracker-b")) and t
    stored = n.wait_for("positions of both trackers stored by central", both_stored, 40)
    figures["first_positions_s"] = time.monotonic() - t0
    check(True, f"central stores positions of tracker-a ({stored['tracker-a']['target_positions_stored']})"
          f" and tracker-b ({stored['tracker-b']['target_positions_stored']}), "
          f"{figures['first_positions_s']:.2f} s after the trackers started")


def bandwidth(n, figures, window_s=10.0):
    print("== 2. bytes on trk-a's link per observation")
    scenario = json.load(open(n.scenario("tracker-a")))
    obs_per_s = scenario["target_rate_hz"] + scenario["reference_rate_hz"]
    before, t0 = n.net.counters("trk-a"), time.monotonic()
    time.sleep(window_s)
    after, dt = n.net.counters("trk-a"), time.monotonic() - t0
    tx = after["tx_bytes"] - before["tx_bytes"]
    rx = after["rx_bytes"] - before["rx_bytes"]
    figures.update(tx_bytes_per_s=tx / dt, rx_bytes_per_s=rx / dt,
                   bytes_per_observation=tx / (dt * obs_per_s),
                   tx_packets_per_s=(after["tx_packets"] - before["tx_packets"]) / dt)
    check(tx > 0, f"trk-a sent {tx / dt:.0f} B/s ({figures['tx_packets_per_s']:.0f} packets/s) and "
          f"received {rx / dt:.0f} B/s over {dt:.1f} s at {obs_per_s} observations/s: "
          f"{figures['bytes_per_observation']:.0f} B per observation")


def calibrate_b(n, figures):
    print("== 3. a calibration run for tracker-b over gRPC on central")
    before = n.trackers()
    version_a = before["tracker-a"]["current_calibration_version"]
    run = json.loads(n.ctl("runs", "create", "--tracker", "tracker-b", "--model", "paper",
                           "--collect", "10", "--collect-timeout", "40s", "--wait", "--deadline",
                           "60s", "--format", "json", timeout=90))
    calibration = run.get("calibration", "")
    check(run.get("state") == "SUCCEEDED" and calibration,
          f"run {run.get('name')} {run.get('state')}: calibration {calibration}")
    t_done = time.time()
    after = n.wait_for("tracker-b's version to change", lambda: (
        t := n.trackers())["tracker-b"]["current_calibration"] == calibration and t, 15)
    check(after["tracker-b"]["current_calibration_version"]
          != before["tracker-b"]["current_calibration_version"],
          f"tracker-b's calibration version {before['tracker-b']['current_calibration_version']}"
          f" -> {after['tracker-b']['current_calibration_version']}")
    check(after["tracker-a"]["current_calibration_version"] == version_a
          and after["tracker-a"]["current_calibration"] == before["tracker-a"]["current_calibration"],
          f"tracker-a's calibration unchanged (version {version_a})")
    time.sleep(2.0)
    since = rfc3339(t_done + 1.0)
    b_rows = n.positions("tracker-b", start=since)
    a_rows = n.positions("tracker-a", start=since)
    check(b_rows and all(r["calibration"] == calibration for r in b_rows),
          f"{len(b_rows)} tracker-b positions since then carry {calibration}")
    check(a_rows and all(r["calibration"] != calibration for r in a_rows),
          f"{len(a_rows)} tracker-a positions since then do not")
    figures["calibration"] = calibration
    return calibration


def late_host(n, figures, calibration):
    print("== 4. trk-b restarted after the calibration was published")
    for name in ("ingest-trk-b", "positioning-trk-b"):
        n.net.procs[f"old-{name}"] = n.net.procs.pop(name)
        code = n.net.stop(f"old-{name}")
        check(code == 0, f"{name} stopped cleanly (exit {code})")
    t_restart = time.time()
    n.start_probe("probe-restart", process_id="positioning-trk-b-2")
    time.sleep(1.0)
    n.start_positioning("trk-b", tag="-2")
    code, seen = n.wait_probe("probe-restart")
    check(code == 0, f"the new positioning of trk-b is on the bus ({seen})")
    log = f"{n.net.logs_dir}/positioning-trk-b-2.log"
    n.wait_for("the new positioning to log calibration_applied (transient-local delivery)",
               lambda: "calibration_applied" in open(log).read(), 20)
    check(True, "it received the calibration published before it started")
    n.start_ingest("trk-b", "tracker-b", 3, tag="-2")
    since = rfc3339(t_restart)
    rows = n.wait_for("positions of the restarted trk-b", lambda: n.positions(
        "tracker-b", start=since), 30)
    time.sleep(2.0)
    rows = n.positions("tracker-b", start=since)
    uncalibrated = [r for r in rows if r["calibration"] != calibration]
    check(rows and not uncalibrated,
          f"all {len(rows)} positions of the restarted trk-b carry {calibration} from the first "
          f"({len(uncalibrated)} without)")
    figures["late_host_positions"] = len(rows)


def truth_stamps(n, tracker, seed):
    out = f"{n.work}/truth-{tracker}"
    result = n.net.run("central", [n.bin["ldst"], "simulate", "--scenario", n.scenario(tracker),
                                   "--seed", str(seed), "--out", out])
    if result.returncode != 0:
        raise Failure(f"ldst simulate: {result.stderr}")
    rows = list(csv.DictReader(open(f"{out}/truth.csv")))
    return {i + 1: float(r["stamp_s"]) for i, r in enumerate(rows) if r["target_id"]}


def link_cut(n, figures):
    print(f"== 5. trk-a's link cut for {CUT_S:.0f} s")
    stamps = truth_stamps(n, "tracker-a", 1)  # target sighting sequence -> stamp_s
    t_cut = time.time()
    n.net.link("trk-a", up=False)
    time.sleep(CUT_S)
    n.net.link("trk-a", up=True)
    t_up = time.time()
    since_up = rfc3339(t_up)
    n.wait_for("trk-a's positions after the link returned",
               lambda: n.positions("tracker-a", start=since_up), 30, poll_s=0.1)
    figures["resume_s"] = time.time() - t_up
    time.sleep(3.0)  # the backlog of the cut drains
    rows = n.positions("tracker-a", start=rfc3339(t_cut - 30))
    origin = {int(r["stamp_ns"]) / 1e9 - stamps[int(r["observation_sequence"])] for r in rows
              if int(r["observation_sequence"]) in stamps}
    check(origin and max(origin) - min(origin) < 1e-3, "stored positions match the truth's stamps")
    t0 = min(origin)
    cut_seq = {s for s, st in stamps.items() if t_cut <= t0 + st < t_up}
    got = {int(r["observation_sequence"]) for r in rows} & cut_seq
    lost = len(cut_seq) - len(got)
    figures.update(cut_sent=len(cut_seq), cut_received=len(got), cut_lost=lost)
    print(f"  link cut {t_up - t_cut:.1f} s: sent {len(cut_seq)}, received {len(got)}, "
          f"lost {lost}; positions resumed {figures['resume_s']:.2f} s after the link came back")
    check(cut_seq and figures["resume_s"] < 20, "trk-a's observations resume")
    # Unacknowledged at the writer: what was published from just before the cut (acks in
    # flight) until the link carried data again. KEEP_LAST keeps the newest `depth` of them.
    backlog = sorted(s for s, st in stamps.items()
                     if t_cut - 0.5 <= t0 + st < t_up + figures["resume_s"])
    allowed = max(0, len(backlog) - TARGET_POSITIONS_DEPTH)
    missing = sorted(cut_seq - got)
    check(lost <= allowed and set(missing) <= set(backlog[:allowed]),
          f"the cut's positions arrived within the history depth: {len(backlog)} unacknowledged, "
          f"depth {TARGET_POSITIONS_DEPTH}, so at most the oldest {allowed} may be lost; lost "
          f"{lost} ({missing[:5]})")


def clocks(n, figures):
    print("== clock offsets seen by the gateway (one machine clock: near 0)")
    trackers = n.trackers()
    for tracker in ("tracker-a", "tracker-b"):
        offset_ms = float(trackers[tracker]["clock_offset_ms"])
        figures[f"clock_offset_ms_{tracker}"] = offset_ms
        check(abs(offset_ms) < 50 and trackers[tracker].get("clock_offset_warning", "false")
              == "false", f"{tracker}: clock offset {offset_ms:.3f} ms, no warning")


def second_site(n, figures):
    print("== 6. a second site on the same domain")
    n.start_probe("probe-site2", site="site-2", kind="sensor-ingest", tracker="tracker-x")
    time.sleep(1.0)
    n.start_tracker("trk-a", "tracker-a", 4, site="site-2", tag="-site2", tracker_id="tracker-x")
    code, seen = n.wait_probe("probe-site2")
    check(code == 0, f"a site-2 probe on central sees site-2's ingest of tracker-x on trk-a ({seen})")
    time.sleep(6.0)
    check("tracker-x" not in n.trackers(), "site-1's gateway lists no tracker-x")
    query = n.net.run("central", [n.bin["ldstctl"], "positions", "query", "--tracker",
                                  "tracker-x", "--start", "now-10m", "--end", "now+1h"])
    check(query.returncode == 5 and "has not been seen" in query.stderr,
          f"its positions: NOT_FOUND ({query.stderr.strip()})")
    check(n.net.alive("positioning-trk-a-site2") and n.net.alive("ingest-trk-a-site2"),
          "while site-2's ingest and positioning run")
    alone = n.probe(site=SITE, kind="sensor-ingest", tracker="tracker-x", timeout_ms=3000)
    check(alone.returncode != 0, "a site-1 probe does not see tracker-x")


def late_central_name(n, figures):
    print("== 7. a tracker started before the central host's name resolves")
    name = "central.ldst"
    n.net.set_hosts("trk-c", {})  # the name does not resolve on trk-c yet
    late = {"LDST_CENTRAL": name}
    t0 = time.monotonic()
    n.net.start("trk-c", "positioning-trk-c", [n.bin["positioning"], "--domain", "0",
                "--process-id", "positioning-trk-c"], env={"LDST_SITE": SITE, **late})
    n.net.start("trk-c", "ingest-trk-c", [
        n.bin["ingest"], "--domain", "0", "--process-id", "ingest-trk-c", "--tracker",
        "tracker-c", "--source", "sim", "--scenario", n.scenario("tracker-a"), "--seed", "7",
        "--speed", "realtime"], env={"LDST_SITE": SITE, **late})
    log = f"{n.net.logs_dir}/ingest-trk-c.log"
    time.sleep(6.0)
    check(all(n.net.alive(p) for p in ("ingest-trk-c", "positioning-trk-c")) and
          "tracker-c" not in n.trackers(),
          f"{name} unresolved on trk-c for {time.monotonic() - t0:.1f} s: its processes run, "
          "central has no tracker-c")
    t_resolve = time.monotonic()
    n.net.set_hosts("trk-c", {name: n.net.address["central"]})

    def stored():
        return int(n.trackers().get("tracker-c", {}).get("target_positions_stored", 0))
    count = n.wait_for(f"positions of tracker-c stored by central after {name} resolved",
                       stored, 40)
    figures["late_name_positions_s"] = time.monotonic() - t_resolve
    check(True, f"once {name} resolves, central stores tracker-c's positions ({count}) "
          f"{figures['late_name_positions_s']:.2f} s later")
    text = open(log).read()
    attempts = text.count('"dds_peer_unresolved"')
    check(attempts >= 2 and "dds_peer_resolved" in text,
          f"trk-c's ingest logged {attempts} unresolved attempts, then dds_peer_resolved")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build-dir", required=True)
    ap.add_argument("--repo", required=True)
    ap.add_argument("--keep", action="store_true", help="keep the work folder")
    args = ap.parse_args()
    if os.geteuid() != 0:
        print("SKIP: the three-host test needs root for network namespaces (ip netns add)")
        return SKIP
    work = tempfile.mkdtemp(prefix="ldst-multihost.")
    os.makedirs(f"{work}/logs")
    figures = {}
    started = time.monotonic()
    try:
        with netns.Topology(f"ldst{os.getpid()}", ["central", "trk-a", "trk-b", "trk-c"], args.repo,
                            f"{work}/logs") as net:
            n = Network(net, args.build_dir, args.repo, work)
            try:
                n.start_central()
                discovery(n, figures)
                bandwidth(n, figures)
                calibration = calibrate_b(n, figures)
                late_host(n, figures, calibration)
                link_cut(n, figures)
                clocks(n, figures)
                second_site(n, figures)
                late_central_name(n, figures)
            except Failure:
                for name, (_host, proc) in net.procs.items():
                    if proc.poll() not in (None, 0) and not name.startswith("probe-"):
                        print(f"----- {name} exited {proc.returncode}; its log ends:\n"
                              f"{net.tail(name)}")
                raise
    except netns.NamespacesUnavailable as e:
        print(f"SKIP: network namespaces cannot be made here: {e}")
        return SKIP
    except Failure as e:
        print(f"FAIL: {e}\n(logs in {work}/logs)")
        return 1
    print("== figures")
    for key, value in figures.items():
        print(f"  {key} = {value:.3f}" if isinstance(value, float) else f"  {key} = {value}")
    print(f"PASS in {time.monotonic() - started:.0f} s")
    if not args.keep:
        import shutil
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
