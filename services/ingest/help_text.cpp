#include "ingest_config.hpp"

namespace ldst::ingest {

// One raw string over 80 lines on purpose: the reference a user reads, kept whole so that it
// reads top to bottom.
std::string HelpText() {
  return R"(usage: ldst-ingest [flags]

Sensor ingest of lds-tracker: reads INS/GPS poses and LDS ranges (or simulates or replays a
session), publishes the raw PoseSample and RangeSample and the fused Observation (the pose
interpolated to each range's time) on DDS, keyed by tracker_id, plus a ProcessStatus heartbeat
with counters every second. Exit codes: 0 on SIGINT/SIGTERM (or --exit-when-done), 2 on a bad
flag or config (the message names it), 1 on a runtime failure.

Flags (they override the config file):
  --config FILE          JSON config file (below). Without one, a single tracker is built from
                         the flags.
  --domain N             DDS domain id, 0..230 (default 0).
  --log-level L          debug | info | warn | error (default info). Logs: JSON lines on stderr.
  --tracker ID           tracker id (default tracker-1); with a config file only when it has
                         exactly one tracker.
  --source S             sim (default) | replay | sensors | recorded. With a config file
                         every tracker must be of this source. recorded: play the recording
                         of --recording DIR through the live sensor path (trackers from its
                         manifest; Observations identical to the live run's).
  --recording DIR        recorded: the directory a --record session wrote.
  --record DIR           record every raw input line of the sensor trackers into DIR (a new
                         directory; format in services/ingest/README.md).
  --scenario SPEC        sim: paper:1 .. paper:13 or a scenario JSON file (as `ldst simulate`;
                         default paper:12).
  --seed S               sim: random seed (default 1); same seed = same session as
                         `ldst simulate --seed S`.
  --speed P              sim/replay/recorded: realtime (default) | max | a factor (2, 0.5, 10x).
                         max = as fast as the matched readers acknowledge.
  --publish-references   sim: publish the scenario's reference points on the ReferencePoint
                         catalog topic (transient-local), for runs without a gateway.
  --replay FILE          replay: an observations CSV (the format `ldst simulate` writes).
  --session-start-ns N   sim/replay: UTC ns of stamp_s = 0 (default: the time the session
                         starts). Published stamps are session_start_ns + stamp_s * 1e9.
  --exit-when-done       exit 0 once every finite source (sim, replay, file without follow)
                         is done, after a 1 s drain. Finite sources first wait up to 5 s for a
                         reader (sim/replay/recorded: --wait-for-readers Observation readers)
                         to match.
  --wait-for-readers N   sim/replay/recorded: wait for N Observation readers (default 1; e.g. 2
                         for positioning and calibration, so neither misses the first ones).
  --process-id ID        ProcessStatus.process_id (default sensor-ingest@<host>/<pid>).
  --help                 this text.

Config file (JSON; every member optional unless marked; an unknown member is an error that
names its path, e.g. "config.trackers[0].range.transport.baud: unknown member"):
  {
    "domain": 0, "log_level": "info", "process_id": "", "status_period_ms": 1000,
    "exit_when_done": false, "wait_for_readers_s": 5, "wait_for_readers": 1,
    "drain_s": 1, "description": "...",
    "record": {"dir": "DIR" (required), "max_file_bytes": 67108864},   as --record
    "trackers": [ TRACKER, ... ]
  }
  TRACKER = {
    "tracker_id": "t1",                    (required; unique; at most 63 bytes)
    "target_id": "",                       Observation.target_id of LDS sightings without ref=
    "description": "...",
    one source:
    "sim":    {"scenario": "paper:12", "seed": 1, "speed": "realtime" | "max" | 2.0,
               "publish_references": false, "session_start_ns": 0 (0 = now; a string for
               exact large values)},
    "replay": {"path": "observations.csv" (required), "speed": "realtime",
               "session_start_ns": 0, "select_tracker_id": "" (rows of this tracker only;
               needed when the file has several)},
    or sensors: "pose" (and optionally "position") and/or "range" (Observations need both):
    "pose": {
      "format": "nmea", "transport": TRANSPORT (required),
      "latency_offset_s": 0,               pose stamps are this late (subtracted)
      "attitude": "pashr" | "hdt" | "fixed",  PASHR heading/roll/pitch; HDT heading with
                                           pitch_deg/roll_deg constants; or all constants
      "heading_deg": 0 (fixed only), "pitch_deg": 0, "roll_deg": 0 (hdt, fixed),
      "sigma_position_m": -1,              when no GST of the epoch (negative = unknown)
      "sigma_heading_deg": -1, "sigma_pitch_deg": -1, "sigma_roll_deg": -1,
                                           for constants / PASHR without accuracies
      "attitude_max_gap_s": 0.2,           older name of alignment.attitude.max_gap_s
      "hdt_stamp": "next" | "previous",    HDT takes the time of the next/previous stamped
                                           sentence (hdt only)
      "geoid": "auto" | "none" | PATH      for GGA without geoid separation: auto = EGM96
                                           (GeographicLib egm96-5/-15 or proj-data's
                                           /usr/share/proj/egm96_15.gtx); none = reject
    },
    "position": {                          a separate GNSS receiver: its GGA/RMC/GST give the
                                           fixes ("pose" then gives the attitude only)
      "format": "nmea", "transport": TRANSPORT (required), "latency_offset_s": 0,
      "sigma_position_m": -1, "geoid": "auto" | "none" | PATH
    },
    "range": {
      "format": "lds" | "pltit" | "ptnla", LDS lines, TruPulse $PLTIT or LaserAce $PTNLA
                                           sentences (no auto-detection)
      "transport": TRANSPORT (required),
      "latency_offset_s": 0,               readings are taken this long before arrival
      "sigma_range_m": -1,                 RangeSample sigma (negative = unknown)
      "weak_signal_below": absent          signal strength under this flags the sighting
                                           OBS_WEAK_SIGNAL (absent = never)
      "pointing_check_deg": 5,             pltit/ptnla: the device's azimuth or inclination
                                           this far off the INS/GPS beam flags the sighting
                                           OBS_POINTING_MISMATCH (> 0, <= 180)
      "declination_deg": 0,                pltit/ptnla: added to the device's compass azimuth
                                           (east positive; 0 if the device applies it)
      "check_azimuth": true                pltit/ptnla: false for a device without a compass
                                           (TruPulse 200: azimuth always 0.00): inclination only
    },
    "alignment": {
      "attitude": {"max_gap_s": 0.2,       attitude sample needed this close on both sides
                   "sigma_accel_rad_s2": 0.5},   sigma growth over the span
      "position": {"max_gap_s": 1.5,       GNSS fix needed this close on both sides
                   "interpolation": "hermite" | "ecef" | "geodetic",
                   "sigma_velocity_mps": 0.1, "sigma_velocity_differenced_mps": 0.5},
      "max_gap_s": absent,                 sets both gaps at once
      "extrapolate": false, "max_extrapolation_s": 0.2, "pose_history_s": 30,
      "position_interpolation": absent     older name of position.interpolation
    },
    "pose_sample_rate": "fix" | "attitude",  a PoseSample at every fix or attitude sample
    "max_wait_s": 2.0,                     a range waits at most this long for its streams
    "default_sigmas": {"position_m": 0.2, "heading_deg": 0, "pitch_deg": 0, "roll_deg": 0,
                       "range_m": 0.005}   Observation sigmas where the sensor gave none
  }
  TRANSPORT =
    {"type": "udp", "bind_address": "127.0.0.1", "port": 10110}      (port 0: ephemeral; the
                                           bound port is logged as event udp_listening)
    {"type": "tcp", "host": "127.0.0.1", "port": 4001 (required), "reconnect_initial_s": 0.2,
     "reconnect_max_s": 5}                 client; reconnects with doubling backoff
    {"type": "serial", "device": "/dev/ttyUSB0" (required), "baud": 9600,
     "parity": "none" | "even" | "odd", "data_bits": 8, "stop_bits": 1,
     "reconnect_initial_s": 0.2, "reconnect_max_s": 5}                   raw termios
    {"type": "file", "path": "x.log" (required), "follow": false, "follow_poll_s": 0.2}

Example (one simulated tracker, one tracker with an INS on UDP and an LDS on a serial port):
  {
    "domain": 7,
    "trackers": [
      {"tracker_id": "sim-1", "sim": {"scenario": "paper:12", "seed": 3, "speed": "max"}},
      {"tracker_id": "mast-2", "target_id": "T1",
       "pose": {"transport": {"type": "udp", "bind_address": "0.0.0.0", "port": 10110},
                "attitude": "pashr", "latency_offset_s": 0.02},
       "range": {"transport": {"type": "serial", "device": "/dev/ttyUSB0", "baud": 115200},
                 "latency_offset_s": 0.005, "sigma_range_m": 0.003},
       "alignment": {"max_gap_s": 0.2}}
    ]
  }
More examples: services/ingest/examples/*.json.

NMEA 0183 (pose): GGA, RMC, GST, HDT, ZDA (talkers GP GN GL GA GB BD) and $PASHR, checksums
required. Two streams: attitude samples (PASHR, or HDT) at their own rate and one position
fix per GGA, stamped with its UTC time (date from RMC/ZDA; earlier sentences are counted as
undated and skipped); height = GGA altitude + geoid separation (GGA field 11, else the geoid
model, else the fix is rejected and counted); sigma from the GST of the epoch, velocity from
its RMC. No-fix and empty fields are counted and skipped, never turned into zeros. A UDP datagram
ends a line.

LDS lines (range): ASCII, one range per line, metres:
  123.456              range only
  123.456,87           range and signal strength
  123.456,87,ref=R1    ... and an operator's mark: this is a sighting of reference point R1
  123.456,,ref=R1      (also "123.456,ref=R1") reference sighting without signal strength
Range finite and > 0; reference ids up to 63 of A-Z a-z 0-9 _ . : -. Empty and '#' lines are
ignored; anything else is malformed: counted (lds_malformed) and logged with the text. A range
is stamped when it arrives (UTC) minus the range latency_offset_s.

Rangefinder sentences (range format "pltit" or "ptnla"), one per line:
  $PLTIT,HV,<HD>,<unit>,<AZ>,D,<INC>,D,<SD>,<unit>*hh     Laser Technology TruPulse
  $PTNLA,HV,<HD>,<unit>,<HA>,D,<VA>,D,<SD>,<unit>*hh      Trimble LaserAce
Units M (metres), F (feet, 0.3048 m), Y (yards, 0.9144 m), D (degrees), G (gons, 0.9 deg);
space-only fields are empty; a comma before '*' is accepted. The slope distance SD is
the range; the checksum is checked when present (rangefinder_checksum_errors). No SD: no range
(rangefinder_no_range); no azimuth or inclination: the range is kept without a pointing check
(rangefinder_no_pointing); other message types (HT, ML, ...) are ignored
(rangefinder_other_messages); anything else is malformed (rangefinder_malformed). With both
angles, the beam of the interpolated INS/GPS attitude (nominal boresight, no calibration) is
compared with them: azimuth (+ declination_deg, modulo 360) or inclination more than
pointing_check_deg off flags OBS_POINTING_MISMATCH (pointing_checked, pointing_mismatch); the
sighting is never corrected.

Time alignment: at each range's stamp the attitude is interpolated on the rotation (wrap-safe)
between the attitude samples around it and the position by a cubic Hermite in local ENU with
the fixes' velocities (RMC, else differenced), each needing a sample within its stream's
max_gap_s on both sides; sigmas grow with the span. Otherwise the range is rejected
(ranges_rejected_no_pose, ..._no_attitude, ..._no_position) or, with "extrapolate": true,
extrapolated (observations_extrapolated).

Counters on ProcessStatus (process totals; with several trackers also "<tracker_id>/<name>"):
  poses_in ranges_in attitude_samples_in position_fixes_in observations_out
  observations_extrapolated ranges_rejected_no_pose ranges_rejected_no_attitude
  ranges_rejected_no_position poses_out_of_order poses_duplicate references_published
  publish_errors
  nmea_sentences_ok nmea_checksum_errors nmea_malformed nmea_unsupported nmea_no_fix_skipped
  nmea_empty_field_skipped nmea_undated_skipped nmea_no_height_rejected nmea_no_geoid_rejected
  nmea_no_attitude_rejected nmea_gst_matched nmea_rmc_velocity_matched lds_malformed
  lds_ignored_lines
  rangefinder_sentences_ok rangefinder_checksum_errors rangefinder_malformed
  rangefinder_other_messages rangefinder_ignored_lines rangefinder_no_range
  rangefinder_no_pointing pointing_checked pointing_mismatch
  bytes_in udp_datagrams_in transport_errors tcp_connects serial_opens
  sim_observations replay_observations replay_rows_skipped recorded_lines record_errors
  recording_lines_replayed
)";
}

}  // namespace ldst::ingest
