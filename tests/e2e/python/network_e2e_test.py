#!/usr/bin/env python3
"""End-to-end test of a network calibration run (issue 13) through the services and the API.

Three simulated trackers (three real ldst-ingest processes, each a scenario JSON written here:
the tracker at its own place, with its own error parameters, sighting the same 8 unsurveyed
common targets about 1 km away, LDS tag tgt=ID) feed ldst-positioning, ldst-calibration and
ldst-gateway on loopback DDS (a domain of its own); the gRPC client, generated at test time from
proto/ldst/v1/ldst.proto, talks to the gateway on 127.0.0.1.
Flow and checks:
  * CreateNetworkCalibrationRun (collect 200 common-target sightings per tracker) SUCCEEDS;
    each tracker's new calibration is its current one (version as reported); the estimated
    targets are within 1.5 m of the truth (their height is the weakest: the tilts are weakly
    determined by targets near the horizon, and the run's report says so);
  * each tracker's target positions against the truth, before (no calibration) and after (the
    new calibration): the mean error after is below half the one before (printed per tracker);
  * all or none: a window run over trackers A, B and one that never sighted anything FAILS
    (FAILED_PRECONDITION naming it) and no tracker's current calibration changes;
  * Get/List (paged) and the audit records of the two runs; `ldstctl network-runs get/list`.
Exit 0 = pass; "FAIL: ..." and exit 1 otherwise. Every wait is bounded; every process started is
stopped on any exit. The LDS linearity error is switched off in these scenarios (it is a range
bias that neither model nor this check is about); sensor noise is the simulator's default.
"""

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from api_e2e_test import (Network, expect_error, fail, generate_client, grpc, log,  # noqa: E402
                          loopback_only, reserve_domain, wait_listening, wait_serving, watchdog)
from google.protobuf import duration_pb2, timestamp_pb2  # noqa: E402

DEG = math.pi / 180.0
A_WGS84 = 6378137.0
F_WGS84 = 1.0 / 298.257223563
E2 = F_WGS84 * (2.0 - F_WGS84)
ORIGIN = (45.0, 120.0, 50.0)
# tracker id -> (east m, north m from ORIGIN, true errors in degrees)
TRACKERS = {
    "net-a": (0.0, 0.0, {"psi_e_rad": 0.08, "psi_n_rad": -0.05, "psi_u_rad": 0.12,
                         "alpha_rad": 0.10, "gamma_rad": -0.15}),
    "net-b": (400.0, 0.0, {"psi_e_rad": -0.06, "psi_n_rad": 0.07, "psi_u_rad": -0.10,
                           "alpha_rad": -0.12, "gamma_rad": 0.18}),
    "net-c": (150.0, 350.0, {"psi_e_rad": 0.05, "psi_n_rad": 0.06, "psi_u_rad": 0.15,
                             "alpha_rad": 0.15, "gamma_rad": 0.10}),
}
RATE_HZ = 4.0  # sightings of each target per second, per tracker (32/s per tracker)
COLLECT = 200  # common-target sightings per tracker for the run (about 6 s)
GHOST = "net-ghost"  # a tracker that never sights anything
# common target -> (azimuth deg, distance m from the trackers' centroid, height m above ORIGIN)
TARGETS = {f"T{i + 1}": (i * 45.0 + 10.0, 900.0 + 60.0 * (i % 4), 5.0 * (i % 5)) for i in range(8)}


def ecef(lat_deg, lon_deg, h_m):
    lat, lon = lat_deg * DEG, lon_deg * DEG
    n = A_WGS84 / math.sqrt(1.0 - E2 * math.sin(lat) ** 2)
    return ((n + h_m) * math.cos(lat) * math.cos(lon), (n + h_m) * math.cos(lat) * math.sin(lon),
            (n * (1.0 - E2) + h_m) * math.sin(lat))


def enu_basis(lat_deg, lon_deg):
    lat, lon = lat_deg * DEG, lon_deg * DEG
    e = (-math.sin(lon), math.cos(lon), 0.0)
    n = (-math.sin(lat) * math.cos(lon), -math.sin(lat) * math.sin(lon), math.cos(lat))
    u = (math.cos(lat) * math.cos(lon), math.cos(lat) * math.sin(lon), math.sin(lat))
    return e, n, u


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def geodetic(x, y, z):
    """ECEF -> (lat, lon, h) by iteration (mm-exact near the surface)."""
    lon = math.atan2(y, x)
    p = math.hypot(x, y)
    lat = math.atan2(z, p * (1.0 - E2))
    for _ in range(10):
        n = A_WGS84 / math.sqrt(1.0 - E2 * math.sin(lat) ** 2)
        h = p / math.cos(lat) - n
        lat = math.atan2(z, p * (1.0 - E2 * n / (n + h)))
    n = A_WGS84 / math.sqrt(1.0 - E2 * math.sin(lat) ** 2)
    return lat / DEG, lon / DEG, p / math.cos(lat) - n


def from_origin_enu(east, north, up):
    o = ecef(*ORIGIN)
    e, n, u = enu_basis(ORIGIN[0], ORIGIN[1])
    return tuple(o[i] + east * e[i] + north * n[i] + up * u[i] for i in range(3))


def scenario(tracker_id, observer_ecef, targets_ecef, duration_s):
    """A scenario JSON (services/ldst/scenario_json.cpp) for one tracker: the common targets as
    references with common_target, each placed by range/azimuth/elevation in its ENU."""
    lat, lon, h = geodetic(*observer_ecef)
    e, n, u = enu_basis(lat, lon)
    references = []
    for target_id, point in targets_ecef.items():
        d = sub(point, observer_ecef)
        de, dn, du = dot(d, e), dot(d, n), dot(d, u)
        rng = math.sqrt(de * de + dn * dn + du * du)
        references.append({"reference_id": target_id, "range_m": rng,
                           "azimuth_deg": math.atan2(de, dn) / DEG,
                           "elevation_deg": math.asin(du / rng) / DEG, "common_target": True})
    errors = {name: {"constant": value * DEG} for name, value in TRACKERS[tracker_id][2].items()}
    return {"name": f"network-e2e-{tracker_id}", "tracker_id": tracker_id,
            "observer": {"lat_deg": lat, "lon_deg": lon, "height_m": h},
            "duration_s": duration_s, "target_rate_hz": 0, "reference_rate_hz": RATE_HZ,
            "references": references, "errors": errors,
            "noise": {"range_linearity": 0.0, "heading_sigma_rad": 0.01 * DEG,
                      "pitch_sigma_rad": 0.01 * DEG, "roll_sigma_rad": 0.01 * DEG}}


def mean_error_m(positions, truth):
    errors = [math.dist((p.ecef_x_m, p.ecef_y_m, p.ecef_z_m), truth[p.target_id])
              for p in positions if p.target_id in truth]
    return sum(errors) / len(errors) if errors else float("nan")


def query_all(api, pb, tracker):
    out, token = [], ""
    for _ in range(200):
        page = api.QueryTargetPositions(pb.QueryTargetPositionsRequest(
            tracker=f"trackers/{tracker}", page_size=500, page_token=token), timeout=10)
        out += list(page.target_positions)
        token = page.next_page_token
        if not token:
            return out
    fail(f"QueryTargetPositions of {tracker}: more than 200 pages")


def wait_run(api, pb, name, seconds):
    deadline = time.monotonic() + seconds
    while True:
        run = api.GetNetworkCalibrationRun(pb.GetNetworkCalibrationRunRequest(name=name), timeout=10)
        if run.state in (pb.CalibrationRun.SUCCEEDED, pb.CalibrationRun.FAILED):
            return run
        if time.monotonic() > deadline:
            fail(f"{name} still {pb.CalibrationRun.State.Name(run.state)} after {seconds} s: {run}")
        time.sleep(0.25)


def current_calibrations(api, pb):
    out = {}
    for tracker in TRACKERS:
        c = api.GetCalibration(pb.GetCalibrationRequest(
            name=f"trackers/{tracker}/calibrations/current"), timeout=10)
        out[tracker] = (c.name, c.version)
    return out


def check_success(api, pb, run, truth):
    if run.state != pb.CalibrationRun.SUCCEEDED:
        fail(f"network run did not succeed: {run.error_code} {run.error_message}")
    if [r.tracker for r in run.results] != [f"trackers/{t}" for t in TRACKERS]:
        fail(f"results are for {[r.tracker for r in run.results]}")
    for r in run.results:
        tracker = r.tracker.split("/")[1]
        # The calibrations reach the gateway on ldst/CalibrationParameters, possibly a moment
        # after the run's final reply.
        deadline = time.monotonic() + 5.0
        while True:
            try:
                current = api.GetCalibration(pb.GetCalibrationRequest(
                    name=f"{r.tracker}/calibrations/current"), timeout=10)
                if current.name == r.calibration or time.monotonic() > deadline:
                    break
            except grpc.RpcError as error:
                if error.code() != grpc.StatusCode.NOT_FOUND or time.monotonic() > deadline:
                    raise
            time.sleep(0.1)
        if current.name != r.calibration or current.version != r.calibration_version:
            fail(f"{tracker}: current is {current.name} v{current.version}, the run made "
                 f"{r.calibration} v{r.calibration_version}")
        if r.observability.rank < 1 or r.observability.sightings_used < COLLECT:
            fail(f"{tracker}: observability {r.observability}")
        log(f"  {tracker}: {r.calibration} v{r.calibration_version}, rank "
            f"{r.observability.rank} of {r.observability.parameters}, "
            f"{r.observability.sightings_used} sightings")
    if sorted(t.target_id for t in run.targets) != sorted(truth):
        fail(f"targets {[t.target_id for t in run.targets]}, expected {sorted(truth)}")
    for t in run.targets:
        error = math.dist((t.ecef_x_m, t.ecef_y_m, t.ecef_z_m), truth[t.target_id])
        if error > 1.5 or t.trackers != 3 or len(t.covariance_enu_m2) != 9 or t.sigma_east_m <= 0:
            fail(f"target {t.target_id}: {error:.3f} m from the truth, {t}")
    if not run.report:
        fail("the run has no network report")
    log(f"  {len(run.targets)} targets within 1.5 m of the truth; undetermined: "
        f"{list(run.undetermined) or 'none'}")


def check_before_after(api, pb, calibration_of, truth, seconds):
    deadline = time.monotonic() + seconds
    while True:
        positions = {t: query_all(api, pb, t) for t in TRACKERS}
        after = {t: [p for p in positions[t] if p.calibration == calibration_of[t]]
                 for t in TRACKERS}
        if all(len(a) >= 16 for a in after.values()):
            break
        if time.monotonic() > deadline:
            fail(f"calibrated positions after {seconds} s: { {t: len(a) for t, a in after.items()} }")
        time.sleep(0.5)
    for t in TRACKERS:
        before = [p for p in positions[t] if not p.calibration]
        e_before, e_after = mean_error_m(before, truth), mean_error_m(after[t], truth)
        log(f"  {t}: mean target error at ~1 km before {e_before:.3f} m ({len(before)} positions), "
            f"after {e_after:.3f} m ({len(after[t])} positions)")
        if not (len(before) >= 16 and e_after < 0.5 * e_before and e_after < 1.5):
            fail(f"{t}: error after calibration {e_after:.3f} m is not well below before "
                 f"{e_before:.3f} m")


def check_all_or_none(api, pb, start_ns, timeout_s):
    before = current_calibrations(api, pb)
    window = pb.TimeWindow(start_time=timestamp_pb2.Timestamp(seconds=start_ns // 10**9))
    created = api.CreateNetworkCalibrationRun(pb.CreateNetworkCalibrationRunRequest(
        network_calibration_run=pb.NetworkCalibrationRun(
            trackers=["trackers/net-a", "trackers/net-b", f"trackers/{GHOST}"],
            model=pb.ATTITUDE_MODEL_TILT, window=window)), timeout=10)
    run = wait_run(api, pb, created.name, timeout_s)
    if (run.state != pb.CalibrationRun.FAILED or
            run.error_code != grpc.StatusCode.FAILED_PRECONDITION.value[0] or
            GHOST not in run.error_message or run.results):
        fail(f"a run with a tracker without sightings: {run}")
    after = current_calibrations(api, pb)
    if after != before:
        fail(f"a FAILED network run changed calibrations: before {before}, after {after}")
    log(f"all or none: {run.name} FAILED ({run.error_message.splitlines()[0]}); "
        "no current calibration changed")
    return run


def check_lists(api, pb, names, ldstctl, target):
    listed, token = [], ""
    for _ in range(5):
        page = api.ListNetworkCalibrationRuns(pb.ListNetworkCalibrationRunsRequest(
            page_size=1, page_token=token), timeout=10)
        listed += [r.name for r in page.network_calibration_runs]
        token = page.next_page_token
        if not token:
            break
    if listed != list(reversed(names)):
        fail(f"ListNetworkCalibrationRuns page by page: {listed}, expected newest first {names[::-1]}")
    expect_error(grpc.StatusCode.NOT_FOUND, lambda: api.GetNetworkCalibrationRun(
        pb.GetNetworkCalibrationRunRequest(name="networkCalibrationRuns/nope"), timeout=10),
        "an unknown network run")
    expect_error(grpc.StatusCode.INVALID_ARGUMENT, lambda: api.CreateNetworkCalibrationRun(
        pb.CreateNetworkCalibrationRunRequest(network_calibration_run=pb.NetworkCalibrationRun(
            trackers=["trackers/net-a", "trackers/net-a"], collect=pb.CollectSightings(count=5))),
        timeout=10), "a tracker listed twice")
    audit = api.ListAuditRecords(pb.ListAuditRecordsRequest(page_size=50), timeout=10)
    audited = [r.resource for r in audit.audit_records if r.method == "CreateNetworkCalibrationRun"]
    if not all(n in audited for n in names):
        fail(f"audit records of CreateNetworkCalibrationRun name {audited}, expected {names}")
    shown = subprocess.run([ldstctl, "network-runs", "get", names[0], "--server", target],
                           capture_output=True, text=True, timeout=20)
    if shown.returncode != 0 or "SUCCEEDED" not in shown.stdout or "T1" not in shown.stdout:
        fail(f"ldstctl network-runs get: {shown.returncode}\n{shown.stdout}\n{shown.stderr}")
    for tracker in TRACKERS:
        if f"tracker trackers/{tracker}:" not in shown.stdout:
            fail(f"ldstctl network-runs get prints no line for {tracker}:\n{shown.stdout}")
    listing = subprocess.run([ldstctl, "network-runs", "list", "--server", target, "--format", "csv"],
                             capture_output=True, text=True, timeout=20)
    if listing.returncode != 0 or not all(n in listing.stdout for n in names):
        fail(f"ldstctl network-runs list: {listing.returncode}\n{listing.stdout}\n{listing.stderr}")
    log("listed page by page, audited, and shown by ldstctl network-runs get/list")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for binary in ("ingest", "positioning", "calibration", "gateway", "ldstctl"):
        parser.add_argument(f"--{binary}", required=True, help=f"path of the {binary} binary")
    parser.add_argument("--proto-dir", required=True, help="folder holding ldst/v1/ldst.proto")
    parser.add_argument("--loopback-xml", required=True, help="deploy/cyclonedds/loopback.xml")
    parser.add_argument("--duration", type=float, default=45.0, help="simulated session, s")
    args = parser.parse_args()
    watchdog(80)  # ctest TIMEOUT 90

    loopback_only(args.loopback_xml)
    domain, domain_lock = reserve_domain()
    work_dir = tempfile.mkdtemp(prefix="ldst-network-e2e-")
    log(f"work dir {work_dir}, DDS domain {domain}")
    pb, pb_grpc = generate_client(args.proto_dir, os.path.join(work_dir, "gen"))

    centroid = (sum(v[0] for v in TRACKERS.values()) / 3, sum(v[1] for v in TRACKERS.values()) / 3)
    truth = {t: from_origin_enu(centroid[0] + d * math.sin(az * DEG),
                                centroid[1] + d * math.cos(az * DEG), up)
             for t, (az, d, up) in TARGETS.items()}
    net = Network(work_dir, domain)
    passed = False
    try:
        d = ["--domain", str(domain), "--log-level", "info"]
        net.start("positioning", [args.positioning] + d)
        net.start("calibration", [args.calibration, "--db", os.path.join(work_dir, "cal.db")] + d)
        gateway = net.start("gateway", [args.gateway, "--listen", "127.0.0.1:0",
                                        "--db", os.path.join(work_dir, "gateway.db")] + d,
                            capture_stdout=True)
        target = f"127.0.0.1:{wait_listening(net, gateway)}"
        channel = grpc.insecure_channel(target, options=[("grpc.enable_http_proxy", 0)])
        wait_serving(channel, 20.0)
        api = pb_grpc.TrackerApiStub(channel)
        start_ns = time.time_ns()
        for tracker, (east, north, _) in TRACKERS.items():
            path = os.path.join(work_dir, f"{tracker}.json")
            with open(path, "w") as f:
                json.dump(scenario(tracker, from_origin_enu(east, north, 0.0), truth,
                                   args.duration), f)
            net.start(f"ingest-{tracker}", [args.ingest, "--tracker", tracker, "--source", "sim",
                                            "--scenario", path, "--speed", "realtime"] + d)
        time.sleep(4.0)  # uncalibrated positions first

        created = api.CreateNetworkCalibrationRun(pb.CreateNetworkCalibrationRunRequest(
            network_calibration_run=pb.NetworkCalibrationRun(
                trackers=[f"trackers/{t}" for t in TRACKERS], model=pb.ATTITUDE_MODEL_TILT,
                collect=pb.CollectSightings(count=COLLECT,
                                            timeout=duration_pb2.Duration(seconds=30)))),
            timeout=10)
        log(f"created {created.name}: {pb.CalibrationRun.State.Name(created.state)}")
        run = wait_run(api, pb, created.name, 40.0)
        log(f"{run.name}: {pb.CalibrationRun.State.Name(run.state)}")
        check_success(api, pb, run, truth)
        calibration_of = {r.tracker.split("/")[1]: r.calibration for r in run.results}
        check_before_after(api, pb, calibration_of, truth, 20.0)
        failed = check_all_or_none(api, pb, start_ns, 20.0)
        check_lists(api, pb, [run.name, failed.name], args.ldstctl, target)
        net.check_running()
        passed = True
    finally:
        codes = net.stop_all()
        domain_lock.close()
        if not passed:
            for name in ("calibration", "gateway"):
                print(f"--- {name} log tail:\n{net.tail(name)}", file=sys.stderr)
    bad = {n: c for n, c in codes.items() if c != 0}
    if bad:
        fail(f"processes did not stop cleanly: {bad}")
    log("PASS")


if __name__ == "__main__":
    main()
