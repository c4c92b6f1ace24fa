#pragma once
// RAII ownership of Cyclone DDS entities, and the domain participant.

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>

#include <dds/dds.h>

#include "base/result.hpp"
#include "bus/replay_window.hpp"

namespace ldst::bus {

/// Owns one dds_entity_t and dds_delete()s it (and with it every child entity) on destruction.
/// Move-only. Destroy children (readers, writers, conditions) before their participant: declare
/// the Participant first. Deleting a child whose parent is already gone is harmless.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t handle) : handle_(handle) {}
  Entity(Entity&& other) noexcept : handle_(other.release()) {}
  Entity& operator=(Entity&& other) noexcept;
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  ~Entity() { reset(); }

  dds_entity_t handle() const { return handle_; }
  bool valid() const { return handle_ > 0; }
  /// Deletes the entity now (no-op when empty).
  void reset();
  /// Gives up ownership without deleting.
  dds_entity_t release() {
    const dds_entity_t h = handle_;
    handle_ = 0;
    return h;
  }

 private:
  dds_entity_t handle_ = 0;
};

/// The environment variable that names the process's site (see Participant).
inline constexpr const char* kSiteEnvironmentVariable = "LDST_SITE";

/// The site named by LDST_SITE: "" (no site) when unset or empty. Sites are DDS partition
/// names: at most 63 bytes of [A-Za-z0-9._-] (no partition wildcards) without a dot-separated
/// element "trk" (reserved for tracker partitions, bus/tracker_partition.hpp); anything else is
/// InvalidArgument naming LDST_SITE.
Result<std::string> SiteFromEnvironment();
/// Ok when `site` is a valid site name ("" included), InvalidArgument saying why otherwise.
Status ValidateSite(std::string_view site);

/// A DDS domain participant with the publisher and subscriber every Writer and Reader of it is
/// created under. Its network configuration comes from the Cyclone configuration named by the
/// CYCLONEDDS_URI environment variable (read when the first participant of a domain is created
/// in the process).
///
/// Sites: a participant of site S puts its publisher and subscriber in the DDS partition S, so
/// every topic it writes or reads is in S and only matches endpoints of the same site; two sites
/// in one domain never exchange data (discovery still sees both). The site "" is the default
/// partition (what a participant without a site uses). Per-tracker topics (kPerTrackerTopic:
/// Observation, PoseSample, RangeSample) differ: a tracker's writer is under a publisher of its
/// own in the partition "S.trk.<tracker>", and their readers are under the tracker subscriber,
/// which reads S and every "S.trk.*" (bus/tracker_partition.hpp).
class Participant {
 public:
  /// Joins `domain` in the site named by LDST_SITE (SiteFromEnvironment()); DDS_DOMAIN_DEFAULT
  /// means the id of the configuration's <Domain> (0 when the configuration does not fix it).
  /// Fails (non-ok Status) e.g. for a domain id the port mapping cannot represent, a
  /// configuration that does not parse, or an invalid LDST_SITE.
  static Result<Participant> Create(dds_domainid_t domain = DDS_DOMAIN_DEFAULT);
  /// Joins `domain` in `site` ("" = no site), whatever LDST_SITE says. Both forms take the
  /// site's replay window from the environment (ReplayWindowFromEnvironment(); an invalid
  /// LDST_REPLAY_* variable fails the creation).
  static Result<Participant> Create(dds_domainid_t domain, std::string site);
  /// Joins `domain` in `site` with the replay window `replay`, whatever the environment says.
  static Result<Participant> Create(dds_domainid_t domain, std::string site, ReplayWindow replay);

  dds_entity_t handle() const { return entity_.handle(); }
  /// The publisher (partition = site) that Writers are created under.
  dds_entity_t publisher() const { return publisher_.handle(); }
  /// The subscriber (partition = site) that Readers are created under.
  dds_entity_t subscriber() const { return subscriber_.handle(); }
  /// The subscriber (partitions S and "S.trk.*") that Readers of per-tracker topics are
  /// created under.
  dds_entity_t tracker_subscriber() const { return tracker_subscriber_.handle(); }
  /// The site ("" = none).
  const std::string& site() const { return site_; }
  /// The site's replay window: sizes the kObservations / kTargetPositions topics, writers and
  /// replay readers created on this participant.
  const ReplayWindow& replay_window() const { return replay_; }
  /// The domain id actually joined.
  Result<dds_domainid_t> domain_id() const;

 private:
  Participant(dds_entity_t handle, std::string site, ReplayWindow replay)
      : entity_(handle), site_(std::move(site)), replay_(replay) {}
  Entity entity_;  // first: destroyed last, after the publisher and subscriber
  Entity publisher_;
  Entity subscriber_;
  Entity tracker_subscriber_;
  std::string site_;
  ReplayWindow replay_;
};

namespace detail {
/// Waits until the writer (publication matched) or reader (subscription matched) `endpoint`
/// has at least `count` matched peers; kUnavailable after `timeout`.
Status WaitForMatched(dds_entity_t endpoint, bool is_writer, uint32_t count,
                      std::chrono::nanoseconds timeout);
/// current_count of the endpoint's publication / subscription matched status.
Result<uint32_t> MatchedCount(dds_entity_t endpoint, bool is_writer);
/// A std::chrono duration as a dds_duration_t: clamped to [0, DDS_INFINITY].
dds_duration_t ToDdsDuration(std::chrono::nanoseconds d);
}  // namespace detail

}  // namespace ldst::bus
