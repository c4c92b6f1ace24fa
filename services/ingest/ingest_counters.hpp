#pragma once
// The names of the ingest's counters (ProcessStatus counters; with several trackers each is also
// kept as "<tracker_id>/<name>"). services/ingest/README.md says what each counts.

#include <string>
#include <vector>

namespace ldst::ingest::counter {

inline constexpr const char* kPosesIn = "poses_in";
inline constexpr const char* kRangesIn = "ranges_in";
inline constexpr const char* kAttitudeSamplesIn = "attitude_samples_in";
inline constexpr const char* kPositionFixesIn = "position_fixes_in";
inline constexpr const char* kObservationsOut = "observations_out";
inline constexpr const char* kObservationsExtrapolated = "observations_extrapolated";
inline constexpr const char* kRangesRejectedNoPose = "ranges_rejected_no_pose";
inline constexpr const char* kRangesRejectedNoAttitude = "ranges_rejected_no_attitude";
inline constexpr const char* kRangesRejectedNoPosition = "ranges_rejected_no_position";
inline constexpr const char* kPosesOutOfOrder = "poses_out_of_order";
inline constexpr const char* kPosesDuplicate = "poses_duplicate";
inline constexpr const char* kReferencesPublished = "references_published";
inline constexpr const char* kPublishErrors = "publish_errors";
inline constexpr const char* kNmeaSentencesOk = "nmea_sentences_ok";
inline constexpr const char* kNmeaChecksumErrors = "nmea_checksum_errors";
inline constexpr const char* kNmeaMalformed = "nmea_malformed";
inline constexpr const char* kNmeaUnsupported = "nmea_unsupported";
inline constexpr const char* kNmeaNoFixSkipped = "nmea_no_fix_skipped";
inline constexpr const char* kNmeaEmptyFieldSkipped = "nmea_empty_field_skipped";
inline constexpr const char* kNmeaUndatedSkipped = "nmea_undated_skipped";
inline constexpr const char* kNmeaNoHeightRejected = "nmea_no_height_rejected";
inline constexpr const char* kNmeaNoGeoidRejected = "nmea_no_geoid_rejected";
inline constexpr const char* kNmeaNoAttitudeRejected = "nmea_no_attitude_rejected";
inline constexpr const char* kNmeaGstMatched = "nmea_gst_matched";
inline constexpr const char* kNmeaRmcVelocityMatched = "nmea_rmc_velocity_matched";
inline constexpr const char* kLdsMalformed = "lds_malformed";
inline constexpr const char* kLdsIgnoredLines = "lds_ignored_lines";
inline constexpr const char* kRangefinderSentencesOk = "rangefinder_sentences_ok";
inline constexpr const char* kRangefinderChecksumErrors = "rangefinder_checksum_errors";
inline constexpr const char* kRangefinderMalformed = "rangefinder_malformed";
inline constexpr const char* kRangefinderOtherMessages = "rangefinder_other_messages";
inline constexpr const char* kRangefinderIgnoredLines = "rangefinder_ignored_lines";
inline constexpr const char* kRangefinderNoRange = "rangefinder_no_range";
inline constexpr const char* kRangefinderNoPointing = "rangefinder_no_pointing";
inline constexpr const char* kPointingChecked = "pointing_checked";
inline constexpr const char* kPointingMismatch = "pointing_mismatch";
inline constexpr const char* kBytesIn = "bytes_in";
inline constexpr const char* kUdpDatagramsIn = "udp_datagrams_in";
inline constexpr const char* kTransportErrors = "transport_errors";
inline constexpr const char* kTcpConnects = "tcp_connects";
inline constexpr const char* kSerialOpens = "serial_opens";
inline constexpr const char* kSimObservations = "sim_observations";
inline constexpr const char* kReplayObservations = "replay_observations";
inline constexpr const char* kReplayRowsSkipped = "replay_rows_skipped";
inline constexpr const char* kRecordedLines = "recorded_lines";
inline constexpr const char* kRecordErrors = "record_errors";
inline constexpr const char* kRecordingLinesReplayed = "recording_lines_replayed";

}  // namespace ldst::ingest::counter

namespace ldst::ingest {
/// Every counter the service publishes (registered at zero at start-up).
const std::vector<std::string>& CounterNames();
}  // namespace ldst::ingest
