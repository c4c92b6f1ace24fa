#!/usr/bin/env python3
"""End-to-end test of the ldst.v1 gRPC API from Python, against the real processes.

The Python client is generated at test time from proto/ldst/v1/ldst.proto with grpc_tools.protoc
(Debian's python3-grpc-tools) and talks to a real gateway. The test starts, on loopback, with a
DDS domain id of its own and a temporary folder for the databases and logs:
  ldst-positioning, ldst-calibration (SQLite), ldst-gateway (SQLite, 127.0.0.1 only), then
  ldst-ingest simulating the paper's condition 12 (WITHOUT --publish-references: the catalog
  comes from the gateway).
Flow: reference points created through the API from `ldst simulate`'s references.csv (same
seed); a calibration run in collect mode (paper model) watched to SUCCEEDED; its parameters
compared with the scenario's truth (psi_e, alpha, and gamma_rad - psi_u_rad, the beam heading
error, which is what the data determines); positions queried page by page (every page, nothing
lost, oldest first, no duplicates) and streamed live (>= 10); positions after the calibration carry
its name. Exit 0 = pass; any failure prints "FAIL: ..." and exits 1 (a missing Python module is a
failure, not a skip). Every wait is bounded; every process started is stopped, on any exit.
"""

import argparse
import faulthandler
import csv
import fcntl
import math
import os
import random
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time

T0 = time.monotonic()


def log(message):
    print(f"[{time.monotonic() - T0:6.1f}s] {message}", flush=True)


def fail(message):
    print(f"FAIL: {message}", file=sys.stderr, flush=True)
    sys.exit(1)


def watchdog(seconds):
    """A run still going after `seconds` prints every thread's stack to stderr and exits 1, so
    a hang says where it hangs before ctest's TIMEOUT kills the test without a word (set it a
    little below that TIMEOUT). The services die with it (PR_SET_PDEATHSIG, Network.start)."""
    faulthandler.dump_traceback_later(seconds, exit=True)


try:
    import grpc
    from grpc_tools import protoc
    from google.protobuf import duration_pb2, timestamp_pb2
except ImportError as error:
    fail(f"python module '{error.name}' is missing for {sys.executable}: install Debian's "
         "python3-grpcio and python3-grpc-tools and run with /usr/bin/python3 (LDST_PYTHON); "
         "a pyenv/venv python3 does not see them")

DEG = math.pi / 180.0
TRACKER = "trackers/tracker-1"


class Network:
    """The processes this test started; stops all of them (SIGTERM, then SIGKILL) on close."""

    def __init__(self, work_dir, domain):
        self.work_dir = work_dir
        self.domain = domain
        self.procs = {}
        self.logs = {}

    def start(self, name, argv, capture_stdout=False):
        log_path = os.path.join(self.work_dir, f"{name}.log")
        log_file = open(log_path, "w")
        self.logs[name] = log_path
        # No orphan if this test is killed: util-linux's setpriv sets PR_SET_PDEATHSIG, then
        # execs the service (same pid). Not a preexec_fn: Python code run between fork and exec
        # in a process with threads (gRPC's, the stdout pumps) can deadlock the child, and
        # Popen waits for its exec forever (CI: a run silent for 90 s after its gateway started).
        proc = subprocess.Popen(["setpriv", "--pdeathsig", "TERM", "--", *argv],
                                stdout=subprocess.PIPE if capture_stdout else log_file,
                                stderr=log_file, stdin=subprocess.DEVNULL, text=True)
        self.procs[name] = proc
        log(f"started {name} (pid {proc.pid}): {' '.join(argv)}")
        return proc

    def check_running(self):
        for name, proc in self.procs.items():
            code = proc.poll()
            if code is not None and name != "ingest":
                fail(f"{name} exited early with {code}; log {self.logs[name]}:\n{self.tail(name)}")

    def tail(self, name, lines=30):
        try:
            with open(self.logs[name]) as f:
                return "".join(f.readlines()[-lines:])
        except OSError:
            return "(no log)"

    def stop_all(self):
        codes = {}
        for name, proc in self.procs.items():
            if proc.poll() is None:
                proc.send_signal(signal.SIGTERM)
        deadline = time.monotonic() + 8.0
        for name, proc in self.procs.items():
            try:
                codes[name] = proc.wait(timeout=max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                proc.kill()
                codes[name] = proc.wait()
                codes[name] = f"killed after SIGTERM timeout ({codes[name]})"
        return codes


def loopback_only(loopback_xml):
    """CYCLONEDDS_URI = the loopback configuration for every process started here (never
    without it), and no proxy for the gRPC clients."""
    os.environ.setdefault("CYCLONEDDS_URI", "file://" + os.path.abspath(loopback_xml))
    if "loopback" not in os.environ["CYCLONEDDS_URI"]:
        fail(f"CYCLONEDDS_URI={os.environ['CYCLONEDDS_URI']} is not the loopback configuration")
    for name in ("http_proxy", "https_proxy", "HTTP_PROXY", "HTTPS_PROXY", "grpc_proxy"):
        os.environ.pop(name, None)


def reserve_domain():
    """A random DDS domain id in [1, 200] whose lock file no other run holds (the lock is kept,
    by this process and its children, until they end; deploy/run-network.sh uses the same)."""
    rng = random.SystemRandom()
    for _ in range(400):
        domain = rng.randint(1, 200)
        lock = open(os.path.join(tempfile.gettempdir(), f"ldst-dds-domain-{domain}.lock"), "w")
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return domain, lock
        except BlockingIOError:
            lock.close()
    fail("no free DDS domain id in [1, 200]")


def generate_client(proto_dir, out_dir):
    proto_dir = os.path.abspath(proto_dir)
    proto = os.path.join(proto_dir, "ldst", "v1", "ldst.proto")
    os.makedirs(out_dir, exist_ok=True)
    include = os.path.join(os.path.dirname(protoc.__file__), "_proto")
    args = ["grpc_tools.protoc", f"-I{proto_dir}", f"--python_out={out_dir}",
            f"--grpc_python_out={out_dir}", proto]
    if os.path.isdir(include):
        args.insert(1, f"-I{include}")
    if protoc.main(args) != 0:
        fail(f"grpc_tools.protoc could not compile {proto}")
    sys.path.insert(0, out_dir)
    from ldst.v1 import ldst_pb2, ldst_pb2_grpc  # noqa: E402
    return ldst_pb2, ldst_pb2_grpc


def wait_serving(channel, seconds):
    """grpc.health.v1.Health/Check by hand: request b'' (service ""), response field 1 = status."""
    check = channel.unary_unary("/grpc.health.v1.Health/Check",
                                request_serializer=lambda b: b, response_deserializer=lambda b: b)
    deadline = time.monotonic() + seconds
    last = None
    while time.monotonic() < deadline:
        try:
            response = check(b"", timeout=1.0)
            if response[:2] == b"\x08\x01":
                return
            last = f"status bytes {response!r}"
        except grpc.RpcError as error:
            last = f"{error.code().name}: {error.details()}"
        time.sleep(0.2)
    fail(f"gateway not SERVING after {seconds} s (last: {last})")


def wait_listening(net, gateway, seconds=20.0):
    """The port of "listening on 127.0.0.1:PORT" on the gateway's stdout (read on, in the
    background, so the pipe never fills)."""
    listening = threading.Event()
    gateway_out = []
    port = []

    def pump():
        for line in gateway.stdout:
            gateway_out.append(line)
            match = re.match(r"listening on 127\.0\.0\.1:(\d+)\s*$", line)
            if match and not port:
                port.append(int(match.group(1)))
                listening.set()

    threading.Thread(target=pump, daemon=True).start()
    if not listening.wait(seconds):
        net.check_running()
        fail(f"gateway did not print 'listening on 127.0.0.1:PORT' within {seconds:.0f} s; "
             f"stdout {gateway_out!r}; log:\n{net.tail('gateway')}")
    return port[0]


def expect_error(code, call, what):
    try:
        call()
    except grpc.RpcError as error:
        if error.code() != code:
            fail(f"{what}: expected {code.name}, got {error.code().name}: {error.details()}")
        return error.details()
    fail(f"{what}: expected {code.name}, the call succeeded")


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for binary in ("ldst", "ingest", "positioning", "calibration", "gateway"):
        parser.add_argument(f"--{binary}", required=True, help=f"path of the {binary} binary")
    parser.add_argument("--proto-dir", required=True, help="folder holding ldst/v1/ldst.proto")
    parser.add_argument("--loopback-xml", required=True, help="deploy/cyclonedds/loopback.xml")
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--speed", default="5", help="ingest --speed (paper:12 lasts 100 s)")
    parser.add_argument("--collect", type=int, default=30, help="reference sightings to collect")
    parser.add_argument("--keep", action="store_true", help="keep the temporary folder")
    args = parser.parse_args()
    watchdog(80)  # ctest TIMEOUT 90

    loopback_only(args.loopback_xml)
    domain, domain_lock = reserve_domain()
    work_dir = tempfile.mkdtemp(prefix="ldst-api-e2e-")
    log(f"work dir {work_dir}, DDS domain {domain}, CYCLONEDDS_URI {os.environ['CYCLONEDDS_URI']}")

    ldst_pb2, ldst_pb2_grpc = generate_client(args.proto_dir, os.path.join(work_dir, "gen"))
    log("python client generated from ldst.proto")

    sim_dir = os.path.join(work_dir, "sim")
    subprocess.run([args.ldst, "simulate", "--scenario", "paper:12", "--seed", str(args.seed),
                    "--out", sim_dir], check=True, stdout=subprocess.DEVNULL, timeout=60)
    references = read_csv(os.path.join(sim_dir, "references.csv"))
    truth = read_csv(os.path.join(sim_dir, "truth.csv"))
    target_sightings = sum(1 for row in truth if row["target_id"])
    t0 = truth[0]
    true_psi_e = float(t0["true_psi_e_rad"])
    true_alpha = float(t0["true_alpha_rad"])
    true_beam_heading = float(t0["true_gamma_rad"]) - float(t0["true_psi_u_rad"])
    log(f"simulated paper:12 seed {args.seed}: {len(references)} reference points, "
        f"{target_sightings} target sightings; truth psi_e {true_psi_e / DEG:.3f} deg, "
        f"alpha {true_alpha / DEG:.3f} deg, gamma - psi_u {true_beam_heading / DEG:.3f} deg")

    net = Network(work_dir, domain)
    passed = False
    try:
        d = ["--domain", str(domain), "--log-level", "info"]
        net.start("positioning", [args.positioning] + d)
        net.start("calibration", [args.calibration, "--db", os.path.join(work_dir, "calibration.db")] + d)
        gateway = net.start("gateway", [args.gateway, "--listen", "127.0.0.1:0",
                                        "--db", os.path.join(work_dir, "gateway.db")] + d,
                            capture_stdout=True)
        target = f"127.0.0.1:{wait_listening(net, gateway)}"
        channel = grpc.insecure_channel(target, options=[("grpc.enable_http_proxy", 0)])
        wait_serving(channel, 20.0)
        api = ldst_pb2_grpc.TrackerApiStub(channel)
        log(f"gateway SERVING on {target}")

        # ---- reference points through the API -------------------------------------------------
        bad = ldst_pb2.CreateReferencePointRequest(
            reference_point_id="BAD", reference_point=ldst_pb2.ReferencePoint(lat_deg=91.0, lon_deg=0, height_m=0))
        details = expect_error(grpc.StatusCode.INVALID_ARGUMENT, lambda: api.CreateReferencePoint(bad, timeout=10),
                               "reference point with lat_deg 91")
        if "lat_deg" not in details:
            fail(f"INVALID_ARGUMENT for lat_deg 91 does not name the field: {details!r}")
        for row in references:
            point = api.CreateReferencePoint(ldst_pb2.CreateReferencePointRequest(
                reference_point_id=row["reference_id"],
                reference_point=ldst_pb2.ReferencePoint(
                    lat_deg=float(row["lat_deg"]), lon_deg=float(row["lon_deg"]),
                    height_m=float(row["height_m"]), sigma_m=float(row.get("sigma_m") or 0.0))), timeout=10)
            if point.name != "referencePoints/" + row["reference_id"]:
                fail(f"created reference point is named {point.name!r}")
            if abs(point.lat_deg - float(row["lat_deg"])) > 1e-9 or abs(point.height_m - float(row["height_m"])) > 1e-6:
                fail(f"reference point {point.name} stored as {point}, sent {row}")
        expect_error(grpc.StatusCode.ALREADY_EXISTS, lambda: api.CreateReferencePoint(ldst_pb2.CreateReferencePointRequest(
            reference_point_id=references[0]["reference_id"],
            reference_point=ldst_pb2.ReferencePoint(lat_deg=1, lon_deg=1, height_m=1)), timeout=10),
            "creating an existing reference point")
        names, token = [], ""
        for _ in range(10):
            page = api.ListReferencePoints(ldst_pb2.ListReferencePointsRequest(page_size=1, page_token=token), timeout=10)
            names += [p.name for p in page.reference_points]
            token = page.next_page_token
            if not token:
                break
        if sorted(names) != sorted("referencePoints/" + r["reference_id"] for r in references):
            fail(f"ListReferencePoints page by page gave {names}")
        expect_error(grpc.StatusCode.INVALID_ARGUMENT, lambda: api.ListReferencePoints(
            ldst_pb2.ListReferencePointsRequest(page_token="not-a-token"), timeout=10), "an invalid page token")
        expect_error(grpc.StatusCode.NOT_FOUND, lambda: api.GetReferencePoint(
            ldst_pb2.GetReferencePointRequest(name="referencePoints/NOPE"), timeout=10), "an unknown reference point")
        log(f"{len(references)} reference points created and listed page by page")

        # ---- the live tracker -----------------------------------------------------------------
        streamed = []
        stream_error = []
        stream = api.StreamTargetPositions(ldst_pb2.StreamTargetPositionsRequest(tracker=TRACKER))

        def consume():
            try:
                for position in stream:
                    streamed.append(position)
            except grpc.RpcError as error:
                if error.code() != grpc.StatusCode.CANCELLED:
                    stream_error.append(f"{error.code().name}: {error.details()}")

        consumer = threading.Thread(target=consume, daemon=True)
        consumer.start()
        ingest = net.start("ingest", [args.ingest, "--source", "sim", "--scenario", "paper:12",
                                      "--seed", str(args.seed), "--speed", args.speed,
                                      "--exit-when-done"] + d)

        # Wait until the tracker is seen (the first observations are on the bus).
        deadline = time.monotonic() + 20.0
        while True:
            try:
                api.GetTracker(ldst_pb2.GetTrackerRequest(name=TRACKER), timeout=5)
                break
            except grpc.RpcError as error:
                if error.code() != grpc.StatusCode.NOT_FOUND or time.monotonic() > deadline:
                    net.check_running()
                    fail(f"tracker {TRACKER} not seen within 20 s: {error.code().name}: {error.details()}")
            time.sleep(0.2)
        log(f"{TRACKER} seen by the gateway")

        # ---- a calibration run: collect mode ---------------------------------------------------
        run = api.CreateCalibrationRun(ldst_pb2.CreateCalibrationRunRequest(
            parent=TRACKER, calibration_run=ldst_pb2.CalibrationRun(
                model=ldst_pb2.ATTITUDE_MODEL_PAPER,
                collect=ldst_pb2.CollectSightings(count=args.collect, timeout=duration_pb2.Duration(seconds=40)))),
            timeout=10)
        if not run.name.startswith(TRACKER + "/calibrationRuns/"):
            fail(f"run is named {run.name!r}")
        log(f"run {run.name} created: {ldst_pb2.CalibrationRun.State.Name(run.state)}")
        # A second run while one collects for the same tracker: ABORTED (at once, or as the run's end).
        try:
            second = api.CreateCalibrationRun(ldst_pb2.CreateCalibrationRunRequest(
                parent=TRACKER, calibration_run=ldst_pb2.CalibrationRun(
                    model=ldst_pb2.ATTITUDE_MODEL_PAPER, collect=ldst_pb2.CollectSightings(count=5))), timeout=10)
            for update in api.WatchCalibrationRun(ldst_pb2.WatchCalibrationRunRequest(name=second.name), timeout=45):
                second = update
            if second.state != ldst_pb2.CalibrationRun.FAILED or second.error_code != grpc.StatusCode.ABORTED.value[0]:
                fail(f"a second concurrent run was not ABORTED: {second}")
            log(f"second concurrent run {second.name}: FAILED with ABORTED ({second.error_message})")
        except grpc.RpcError as error:
            if error.code() != grpc.StatusCode.ABORTED:
                fail(f"a second concurrent run: expected ABORTED, got {error.code().name}: {error.details()}")
            log(f"second concurrent run refused: ABORTED ({error.details()})")

        states, final = [], None
        for update in api.WatchCalibrationRun(ldst_pb2.WatchCalibrationRunRequest(name=run.name), timeout=45):
            state = ldst_pb2.CalibrationRun.State.Name(update.state)
            if not states or states[-1][0] != state or states[-1][1] != update.sightings_collected:
                states.append((state, update.sightings_collected))
            final = update
        log("run states: " + ", ".join(f"{s}({n})" for s, n in states))
        if final is None or final.state != ldst_pb2.CalibrationRun.SUCCEEDED:
            fail(f"calibration run did not succeed: {final}\ncalibration log:\n{net.tail('calibration')}")
        if final.sightings_needed != args.collect or final.observability.sightings_used != args.collect:
            fail(f"run needed {final.sightings_needed} and used {final.observability.sightings_used} "
                 f"sightings, asked {args.collect}")
        if final.sightings_collected != final.sightings_needed:
            fail(f"a SUCCEEDED run says {final.sightings_collected}/{final.sightings_needed} sightings "
                 "collected (its last progress, not its end)")
        if not any(s == "COLLECTING" for s, _ in states):
            fail(f"the watch never showed COLLECTING: {states}")
        calibration_name = final.calibration
        if not calibration_name.startswith(TRACKER + "/calibrations/"):
            fail(f"run's calibration is {calibration_name!r}")
        got = api.GetCalibrationRun(ldst_pb2.GetCalibrationRunRequest(name=run.name), timeout=10)
        if got.state != final.state or got.calibration != calibration_name:
            fail(f"GetCalibrationRun disagrees with the watch: {got}")

        # ---- the parameters -------------------------------------------------------------------
        calibration = api.GetCalibration(ldst_pb2.GetCalibrationRequest(name=calibration_name), timeout=10)
        current = api.GetCalibration(ldst_pb2.GetCalibrationRequest(name=TRACKER + "/calibrations/current"), timeout=10)
        if current.name != calibration_name or not current.active:
            fail(f"calibrations/current is {current.name} (active {current.active}), expected {calibration_name}")
        p = calibration.parameters
        for key in ("psi_e_rad", "psi_u_rad", "gamma_rad", "alpha_rad"):
            if key not in p:
                fail(f"calibration has no {key}: {dict(p)}")
        if len(p) != 14:
            fail(f"calibration has {len(p)} parameters, the API promises 14: {sorted(p)}")
        beam_heading = p["gamma_rad"] - p["psi_u_rad"]
        checks = [("psi_e_rad (paper dphi)", p["psi_e_rad"], true_psi_e),
                  ("alpha_rad", p["alpha_rad"], true_alpha),
                  ("gamma_rad - psi_u_rad (paper dH_gamma)", beam_heading, true_beam_heading)]
        tolerance = 0.05 * DEG
        for label, value, truth_value in checks:
            log(f"  {label}: {value / DEG:+.4f} deg (truth {truth_value / DEG:+.4f} deg)")
            if abs(value - truth_value) > tolerance:
                fail(f"{label} = {value / DEG:.4f} deg, truth {truth_value / DEG:.4f} deg "
                     f"(tolerance {tolerance / DEG} deg)")
        if len(calibration.covariance) != 14 * 14 or len(calibration.covariance_order) != 14:
            fail("calibration covariance is not 14 x 14")
        listed = api.ListCalibrations(ldst_pb2.ListCalibrationsRequest(parent=TRACKER), timeout=10)
        if calibration_name not in [c.name for c in listed.calibrations]:
            fail(f"ListCalibrations does not list {calibration_name}")
        log(f"calibration {calibration_name} version {calibration.version} matches the truth")

        # ---- live positions -------------------------------------------------------------------
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline:
            if sum(1 for x in streamed if x.calibration == calibration_name) >= 10:
                break
            if stream_error:
                fail(f"position stream failed: {stream_error[0]}")
            time.sleep(0.2)
        stream.cancel()
        consumer.join(5.0)
        live = list(streamed)
        calibrated_live = [x for x in live if x.calibration == calibration_name]
        log(f"streamed {len(live)} live positions, {len(calibrated_live)} with the new calibration")
        if len(live) < 10:
            fail(f"only {len(live)} positions streamed live (need >= 10)")
        if len(calibrated_live) < 10:
            fail(f"only {len(calibrated_live)} streamed positions carry {calibration_name}")
        if any(x.tracker != TRACKER for x in live):
            fail("a streamed position of another tracker")

        # ---- stored positions, page by page ----------------------------------------------------
        code = ingest.wait(timeout=max(1.0, 150.0 - (time.monotonic() - T0)))
        if code != 0:
            fail(f"ingest exited with {code}; log:\n{net.tail('ingest')}")
        time.sleep(1.5)  # positioning -> gateway drain
        # Simulated stamps run ahead of the wall clock at --speed > 1 (session start + stamp_s),
        # so the query ends a day from now rather than at the default "now".
        end_time = timestamp_pb2.Timestamp(seconds=int(time.time()) + 86400)
        stored, token, pages = [], "", 0
        while True:
            page = api.QueryTargetPositions(ldst_pb2.QueryTargetPositionsRequest(
                tracker=TRACKER, end_time=end_time, page_size=100, page_token=token), timeout=10)
            stored += list(page.target_positions)
            pages += 1
            token = page.next_page_token
            if not token:
                break
            if pages > 1000:
                fail("QueryTargetPositions never ends (over 1000 pages)")
        log(f"queried {len(stored)} stored positions in {pages} pages")
        if pages < 2:
            fail(f"{len(stored)} positions came in {pages} page(s) of 100")
        if any(len(page_chunk) > 100 for page_chunk in [stored[i:i + 100] for i in range(0, len(stored), 100)]):
            fail("a page larger than page_size")
        if len(stored) != target_sightings:
            fail(f"{len(stored)} positions stored, the session had {target_sightings} target sightings")
        sequences = [x.observation_sequence for x in stored]
        if len(set(sequences)) != len(sequences):
            fail("duplicate positions (same observation_sequence) across pages")
        stamps = [(x.time.seconds, x.time.nanos) for x in stored]
        if stamps != sorted(stamps):
            fail("positions are not oldest first")
        # Once the calibration applies it stays: before it nothing (or no calibration), after it
        # every position carries its name.
        by_sequence = sorted(stored, key=lambda x: x.observation_sequence)
        first = next((i for i, x in enumerate(by_sequence) if x.calibration == calibration_name), None)
        if first is None:
            fail(f"no stored position carries {calibration_name}")
        before = by_sequence[:first]
        after = by_sequence[first:]
        if any(x.calibration != calibration_name for x in after):
            bad_one = next(x for x in after if x.calibration != calibration_name)
            fail(f"position {bad_one.observation_sequence} after the calibration carries {bad_one.calibration!r}")
        if any(x.calibration for x in before):
            fail("a position before the calibration carries a calibration")
        if not before:
            fail("every position is calibrated: the run did not happen during the session")
        if any(x.calibration_version != calibration.version for x in after):
            fail("positions after the calibration carry another version")
        log(f"{len(before)} positions before the calibration (none applied), {len(after)} after "
            f"(all {calibration_name} v{calibration.version})")
        tracker = api.GetTracker(ldst_pb2.GetTrackerRequest(name=TRACKER), timeout=10)
        if tracker.current_calibration != calibration_name:
            fail(f"tracker's current calibration is {tracker.current_calibration!r}")
        passed = True
    finally:
        codes = net.stop_all()
        log(f"stopped: {codes}")
        if passed:
            unclean = {n: c for n, c in codes.items() if c != 0}
            if unclean:
                for name in unclean:
                    print(f"--- {name} log tail ---\n{net.tail(name)}", file=sys.stderr)
                fail(f"processes did not stop cleanly on SIGTERM (exit 0 expected): {unclean}")
        else:
            for name in net.procs:
                print(f"--- {name} log tail ({net.logs[name]}) ---\n{net.tail(name, 15)}", file=sys.stderr)
        if passed and not args.keep:
            import shutil
            shutil.rmtree(work_dir, ignore_errors=True)
    log("PASS")
    print("1 passed, 0 failed")


if __name__ == "__main__":
    main()
