#pragma once
// Per-tracker partitions: where a tracker's ingest writes its per-tracker topics (Observation,
// PoseSample, RangeSample), the pattern their readers read, and which tracker a received
// sample's writer is bound to (the partition it writes in).
//
// Names. The partition of tracker T at site S is "S.trk.T" ("trk.T" without a site); the
// readers of a per-tracker topic read the site's partition S itself and the pattern "S.trk.*"
// ("trk.*"). A site has no dot-separated element "trk" (ValidateSite), so the first ".trk."
// of a tracker partition ends the site: "S.trk.T" names exactly one (site, tracker), and the
// pattern of one site never matches another site's partition. Tracker ids in partitions are
// 1..63 bytes of [A-Za-z0-9._-] (ValidateTrackerId).
//
// Binding. DDS Security grants per topic and partition: the ingest-T identity may publish only
// in "S.trk.T". A reader looks up the partition of each sample's writer
// (SampleInfo.publication_handle, dds_get_matched_publication_data) with WriterTrackers, and
// msg::ObservationScreen accepts an Observation only when its tracker_id is that partition's
// tracker. A writer in the site partition itself (tests, tools, bus_bench: Writer::Create
// without a tracker) is not bound to a tracker; no ingest identity is granted that partition.

#include <cstddef>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include <dds/dds.h>

#include "base/result.hpp"

namespace ldst::bus {

/// The element between site and tracker in a tracker partition ("S.trk.T").
inline constexpr std::string_view kTrackerPartitionTag = "trk";

/// Ok when `tracker` can name a partition: 1..63 bytes of [A-Za-z0-9._-]; InvalidArgument
/// naming tracker_id otherwise.
Status ValidateTrackerId(std::string_view tracker);
/// "S.trk.T", or "trk.T" for the site "". Both arguments must be valid (ValidateSite,
/// ValidateTrackerId); use TrackerPartitionFor to check them.
std::string TrackerPartition(std::string_view site, std::string_view tracker);
/// TrackerPartition after checking both names (InvalidArgument saying which is wrong).
Result<std::string> TrackerPartitionFor(std::string_view site, std::string_view tracker);
/// The readers' pattern of every tracker partition of `site`: "S.trk.*", or "trk.*".
std::string TrackerPartitionPattern(std::string_view site);

/// The tracker a writer of `site` whose partition QoS is `partitions` is bound to: "" when it
/// writes in the site's partition itself (unbound); the tracker T for exactly one partition
/// "S.trk.T" with a valid T; InvalidArgument (naming the partitions) for anything else
/// (several partitions, a wildcard, another site's or no tracker).
Result<std::string> TrackerOfPartitions(std::string_view site,
                                        const std::vector<std::string>& partitions);

/// The trackers that a reader's matched writers are bound to, looked up once per writer.
/// Not thread-safe: one thread (the service loop that takes the samples) owns it.
class WriterTrackers {
 public:
  /// For readers of a participant of `site`.
  explicit WriterTrackers(std::string site);

  /// The tracker of the writer `publication` (a SampleInfo.publication_handle of `reader`):
  /// TrackerOfPartitions of its partition QoS, cached per handle (handles are never reused).
  /// NotFound when the reader no longer matches that writer (it left before its samples were
  /// taken). The reference is valid until the next call.
  const Result<std::string>& Of(dds_entity_t reader, dds_instance_handle_t publication);

  /// Writers looked up so far (at most kMaxCached; the cache starts over past that).
  std::size_t cached() const { return cache_.size(); }
  static constexpr std::size_t kMaxCached = 4096;

 private:
  Result<std::string> LookUp(dds_entity_t reader, dds_instance_handle_t publication) const;

  std::string site_;
  std::unordered_map<dds_instance_handle_t, Result<std::string>> cache_;
};

}  // namespace ldst::bus
