#!/usr/bin/env python3
"""Writes the seed corpora of tests/fuzz/corpus/<target>/seed-* from the repository's own data.

Provenance of each target's seeds:
  nmea_sentence, nmea_stream  tests/data/nmea (gpsd's real receiver logs, see its README/LICENSE)
  lds_line                    the LDS examples of services/ingest/lds_line.hpp and its unit test
  rangefinder_sentence        tests/data/rangefinder (hand-written TruPulse/LaserAce streams)
  observations_csv,           the column sets of common/io/sightings_csv.hpp, with rows in the
  references_csv              style of tests/unit/io/sightings_csv_test.cpp
  json, *_config, scenario    deploy/config, deploy/package/etc, deploy/compose,
                              services/ingest/examples (the shipped config files)
  grpc_requests               one request of each of the 17 TrackerApi types, encoded here by
                              hand in the protobuf wire format (field numbers of
                              proto/ldst/v1/ldst.proto); the first byte selects the type.
Files named crash-*, timeout-*, leak-* or regress-* are inputs that found a bug; this script
never touches them. Run it from anywhere: python3 tests/fuzz/make_seeds.py
"""
import pathlib
import struct

ROOT = pathlib.Path(__file__).resolve().parents[2]
CORPUS = ROOT / "tests" / "fuzz" / "corpus"
NMEA_LOGS = ["rst39.log", "ublox-zed-f9p-nmea.log", "polarx2.log", "hemi.log"]


def write(target, name, data):
    folder = CORPUS / target
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"seed-{name}").write_bytes(data if isinstance(data, bytes) else data.encode())


def clear_seeds(target):
    for old in (CORPUS / target).glob("seed-*"):
        old.unlink()


def nmea_seeds():
    seen = set()
    for log in NMEA_LOGS:
        text = (ROOT / "tests" / "data" / "nmea" / log).read_bytes()
        for line in text.splitlines():
            if not line.startswith(b"$") or len(line) < 7:
                continue
            kind = line[3:6] if not line.startswith(b"$P") else line[1:6]
            if (log, kind) in seen:
                continue
            seen.add((log, kind))
            tag = kind.decode(errors="replace")
            write("nmea_sentence", f"{log}-{tag}", b"\x00" + line)
        write("nmea_stream", log, b"\x10\x40\x07\xff" + text[:3000])


def lds_seeds():
    lines = ["123.456", "123.456,87", "123.456,87,ref=R1", "123.456,,ref=R1", "99.5,ref=R_2.a",
             "1.5e2\r\n", "  42.0\t", "# LDS started", "12,5x", "0", "nan", "E255"]
    for i, line in enumerate(lines):
        write("lds_line", f"line{i:02d}", "\x08\x01\x20\x05" + line)
    write("lds_line", "stream", "\x03\x07\x01\x40" + "10.5,80\r\n20.25\n\nbad\r30,1,ref=R1\n# c\n40")


def rangefinder_seeds():
    folder = ROOT / "tests" / "data" / "rangefinder"
    for stream in ["trupulse_hv.nmea", "laserace_hv.nmea"]:
        text = (folder / stream).read_bytes()
        write("rangefinder_sentence", stream.split("_")[0], b"\x05\x0b\x02\x30" + text)
        for i, line in enumerate(text.splitlines()):
            write("rangefinder_sentence", f"{stream.split('_')[0]}-line{i:02d}",
                  b"\x08\x01\x20\x05" + line + b"\r\n")
    # Shapes the streams do not hold: gons, space-only fields, a comma before '*'.
    for i, line in enumerate([b"$PTNLA,HV,,,100.0,G,10.0,G,50.00,M", b"$PLTIT,HV,27.5,F, , ,0.00,D,27.5,F*3D",
                              b"$PLTIT,HV,11.80,M,0.00,D,3.70,D,11.80,M,*4F", b"$PLTIT,ID,TP200,1.02,*73"]):
        write("rangefinder_sentence", f"shape{i:02d}", b"\x08\x01\x20\x05" + line + b"\r\n")


def csv_seeds():
    obs = ("stamp_s,tracker_id,lat_deg,lon_deg,height_m,heading_deg,pitch_deg,roll_deg,range_m,"
           "reference_id,target_id,sigma_position_m,sigma_heading_deg,sigma_pitch_deg,"
           "sigma_roll_deg,sigma_range_m\n"
           "1.500000,T1,47.500000000,8.250000000,400.0000,90.000000000,0.000000000,0.000000000,"
           "300.0000,R1,,0.2,0.01,0.01,0.01,0.005\n"
           "2.000000,T1,47.5,8.25,400,91,0.5,-0.25,512.5,,boat,,,,,\n")
    write("observations_csv", "all-columns", obs)
    write("observations_csv", "required",
          "stamp_s,tracker_id,lat_deg,lon_deg,height_m,heading_deg,pitch_deg,roll_deg,range_m,"
          "reference_id\n1,T1,47,8,400,10,0,0,50,\n2,\"T,2\",-90,180,0,359.9,0,0,1e3,R2\n")
    write("references_csv", "all-columns",
          "reference_id,lat_deg,lon_deg,height_m,sigma_m\nR1,47.501,8.251,401.5,0.01\n"
          "R2,47.499,8.249,399.25,0\n")
    write("references_csv", "required", "lat_deg,reference_id,lon_deg,height_m\n47,\"R 1\",8,400\n")


def config_seeds():
    sets = {
        "gateway_config": ["deploy/config/gateway.json", "deploy/package/etc/gateway.json"],
        "positioning_config": ["deploy/config/positioning.json",
                               "deploy/package/etc/positioning.json"],
        "calibration_config": ["deploy/config/calibration.json",
                               "deploy/package/etc/calibration.json"],
        "ingest_config": ["deploy/config/ingest.json", "deploy/package/etc/ingest-tracker-1.json",
                          "deploy/compose/config/ingest-tracker-a.json"]
                         + [str(p.relative_to(ROOT))
                            for p in sorted((ROOT / "services/ingest/examples").glob("*.json"))],
        "scenario": ["deploy/config/scenario-paper12-short.json",
                     "deploy/compose/scenarios/tracker-a.json"],
    }
    for target, files in sets.items():
        for f in files:
            name = f"{pathlib.Path(f).parent.name}-{pathlib.Path(f).name}"
            write(target, name, (ROOT / f).read_bytes())
            write("json", f"{target}-{name}", (ROOT / f).read_bytes())


def varint(n):
    out = b""
    n &= (1 << 64) - 1
    while True:
        b = n & 0x7F
        n >>= 7
        if n:
            out += bytes([b | 0x80])
        else:
            return out + bytes([b])


def field(number, value):
    """A protobuf field: str/bytes (length-delimited), int (varint) or float (fixed64)."""
    if isinstance(value, int):
        return varint(number << 3) + varint(value)
    if isinstance(value, float):
        return varint((number << 3) | 1) + struct.pack("<d", value)
    data = value.encode() if isinstance(value, str) else value
    return varint((number << 3) | 2) + varint(len(data)) + data


def timestamp(seconds, nanos=0):
    return field(1, seconds) + (field(2, nanos) if nanos else b"")


def grpc_seeds():
    point = field(2, 47.5) + field(3, 8.25) + field(4, 400.0) + field(5, 0.01)
    window = field(1, timestamp(1765800000)) + field(2, timestamp(1765803600, 500))
    run = field(2, 2) + field(3, "psi_u_rad") + field(3, "+gamma_rad") + field(4, window)
    collect = field(2, 1) + field(5, field(1, 5) + field(2, field(1, 30)))
    requests = [
        (0, "list-trackers", field(1, 10)),
        (1, "get-tracker", field(1, "trackers/tracker-1")),
        (2, "create-reference-point", field(1, "R1") + field(2, point)),
        (3, "get-reference-point", field(1, "referencePoints/R1")),
        (4, "list-reference-points", field(1, 1000) + field(2, "")),
        (5, "delete-reference-point", field(1, "referencePoints/R1")),
        (6, "create-run-window", field(1, "trackers/tracker-1") + field(2, run)),
        (6, "create-run-collect", field(1, "trackers/tracker-1") + field(2, collect)),
        (7, "get-run", field(1, "trackers/tracker-1/calibrationRuns/run-0123456789abcdef")),
        (8, "list-runs", field(1, "trackers/-") + field(2, 5)),
        (9, "watch-run", field(1, "trackers/tracker-1/calibrationRuns/run-0123456789abcdef")),
        (10, "get-calibration-current", field(1, "trackers/tracker-1/calibrations/current")),
        (11, "list-calibrations", field(1, "trackers/tracker-1") + field(2, 2)),
        (12, "activate-calibration", field(1, "trackers/tracker-1/calibrations/cal-1")),
        (13, "query-positions", field(1, "trackers/tracker-1") + field(2, "T1")
         + field(3, timestamp(1765800000)) + field(4, timestamp(1765803600)) + field(5, 100)),
        (14, "stream-positions", field(1, "trackers/tracker-1")),
        (15, "list-position-gaps", field(1, "trackers/-") + field(2, 0)),
        (16, "list-audit-records", field(1, 50)),
    ]
    for selector, name, body in requests:
        write("grpc_requests", name, bytes([selector]) + body)


if __name__ == "__main__":
    for t in ["nmea_sentence", "nmea_stream", "lds_line", "rangefinder_sentence", "observations_csv", "references_csv",
              "json", "gateway_config", "positioning_config", "calibration_config",
              "ingest_config", "scenario", "grpc_requests"]:
        if (CORPUS / t).exists():
            clear_seeds(t)
    nmea_seeds()
    lds_seeds()
    rangefinder_seeds()
    csv_seeds()
    config_seeds()
    grpc_seeds()
