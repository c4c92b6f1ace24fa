#include "bus/tracker_partition.hpp"

#include <cctype>
#include <memory>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "bus/entity.hpp"

namespace ldst::bus {
namespace {

constexpr std::size_t kMaxTrackerBytes = 63;  // an Id of idl/ldst.idl

// "S.trk." or "trk.": what every tracker partition of the site starts with.
std::string Prefix(std::string_view site) {
  return site.empty() ? fmt::format("{}.", kTrackerPartitionTag)
                      : fmt::format("{}.{}.", site, kTrackerPartitionTag);
}

struct EndpointDeleter {
  void operator()(dds_builtintopic_endpoint_t* e) const { dds_builtintopic_free_endpoint(e); }
};

// The partition names of `qos` (the default partition "" when it sets none).
std::vector<std::string> PartitionsOf(const dds_qos_t* qos) {
  uint32_t n = 0;
  char** names = nullptr;
  std::vector<std::string> out;
  if (qos != nullptr && dds_qget_partition(qos, &n, &names)) {
    for (uint32_t i = 0; i < n; ++i) {
      out.emplace_back(names[i]);
      dds_free(names[i]);
    }
    dds_free(names);
  }
  if (out.empty()) out.emplace_back();
  return out;
}

}  // namespace

Status ValidateTrackerId(std::string_view tracker) {
  if (tracker.empty() || tracker.size() > kMaxTrackerBytes) {
    return InvalidArgument(fmt::format("tracker_id '{}' is {} bytes long; a tracker id is 1 to {}",
                                       tracker, tracker.size(), kMaxTrackerBytes));
  }
  for (const char c : tracker) {
    const bool ok =
        std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '.' || c == '_' || c == '-';
    if (!ok) {
      return InvalidArgument(
          fmt::format("tracker_id '{}' has the character '{}'; a tracker id is [A-Za-z0-9._-] "
                      "(it names the tracker's DDS partition)",
                      tracker, c));
    }
  }
  return Status::Ok();
}

std::string TrackerPartition(std::string_view site, std::string_view tracker) {
  return Prefix(site) + std::string(tracker);
}

Result<std::string> TrackerPartitionFor(std::string_view site, std::string_view tracker) {
  if (Status s = ValidateSite(site); !s.ok()) return s;
  if (Status s = ValidateTrackerId(tracker); !s.ok()) return s;
  return TrackerPartition(site, tracker);
}

std::string TrackerPartitionPattern(std::string_view site) { return Prefix(site) + "*"; }

Result<std::string> TrackerOfPartitions(std::string_view site,
                                        const std::vector<std::string>& partitions) {
  const std::string prefix = Prefix(site);
  const std::size_t count = partitions.size();
  const std::string_view only = count == 1 ? std::string_view(partitions[0]) : std::string_view();
  if (count == 0 || (count == 1 && only == site)) return std::string();  // the site partition
  if (count == 1 && only.starts_with(prefix)) {
    const std::string_view tracker = only.substr(prefix.size());
    if (ValidateTrackerId(tracker).ok()) return std::string(tracker);
  }
  return InvalidArgument(
      fmt::format("writer partition [\"{}\"] is neither the site's \"{}\" nor one \"{}<tracker>\"",
                  fmt::join(partitions, "\", \""), site, prefix));
}

WriterTrackers::WriterTrackers(std::string site) : site_(std::move(site)) {}

const Result<std::string>& WriterTrackers::Of(dds_entity_t reader,
                                              dds_instance_handle_t publication) {
  auto hit = cache_.find(publication);
  if (hit != cache_.end()) return hit->second;
  if (cache_.size() >= kMaxCached) cache_.clear();
  return cache_.emplace(publication, LookUp(reader, publication)).first->second;
}

Result<std::string> WriterTrackers::LookUp(dds_entity_t reader,
                                           dds_instance_handle_t publication) const {
  std::unique_ptr<dds_builtintopic_endpoint_t, EndpointDeleter> endpoint(
      dds_get_matched_publication_data(reader, publication));
  if (endpoint == nullptr) {
    return NotFound(fmt::format(
        "writer {:#x} is no longer matched: its partition (and tracker) is unknown", publication));
  }
  return TrackerOfPartitions(site_, PartitionsOf(endpoint->qos));
}

}  // namespace ldst::bus
