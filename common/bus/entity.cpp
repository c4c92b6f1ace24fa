#include "bus/entity.hpp"

#include <cctype>
#include <cstdlib>
#include <string>

#include <fmt/format.h>

#include "bus/qos.hpp"
#include "bus/security_plugins.hpp"
#include "bus/status.hpp"
#include "bus/tracker_partition.hpp"

namespace ldst::bus {

Entity& Entity::operator=(Entity&& other) noexcept {
  if (this != &other) {
    reset();
    handle_ = other.release();
  }
  return *this;
}

void Entity::reset() {
  if (handle_ > 0) {
    // ALREADY_DELETED / BAD_PARAMETER when a parent was deleted first: nothing left to do.
    (void)dds_delete(handle_);
  }
  handle_ = 0;
}

Status ValidateSite(std::string_view site) {
  constexpr std::size_t kMaxSiteBytes = 63;  // an Id of idl/ldst.idl
  if (site.size() > kMaxSiteBytes) {
    return InvalidArgument(
        fmt::format("site '{}' is {} bytes long; at most {}", site, site.size(), kMaxSiteBytes));
  }
  for (const char c : site) {
    const bool ok =
        std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '.' || c == '_' || c == '-';
    if (!ok) {
      return InvalidArgument(fmt::format(
          "site '{}' has the character '{}'; a site is [A-Za-z0-9._-] (a DDS partition name "
          "without wildcards)",
          site, c));
    }
  }
  // "S.trk.T" must name one (site, tracker): a site has no element "trk" (tracker_partition.hpp).
  std::size_t start = 0;
  for (;;) {
    const std::size_t end = site.find('.', start);
    if (site.substr(start, end == std::string_view::npos ? end : end - start) ==
        kTrackerPartitionTag) {
      return InvalidArgument(fmt::format(
          "site '{}' has the element '{}', which is reserved for tracker partitions (S.{}.T)", site,
          kTrackerPartitionTag, kTrackerPartitionTag));
    }
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return Status::Ok();
}

Result<std::string> SiteFromEnvironment() {
  const char* value = std::getenv(kSiteEnvironmentVariable);
  std::string site = value == nullptr ? std::string() : std::string(value);
  if (Status s = ValidateSite(site); !s.ok()) {
    return InvalidArgument(std::string(kSiteEnvironmentVariable) + ": " + s.message());
  }
  return site;
}

Result<Participant> Participant::Create(dds_domainid_t domain) {
  Result<std::string> site = SiteFromEnvironment();
  if (!site.ok()) return site.status();
  return Create(domain, std::move(site).value());
}

Result<Participant> Participant::Create(dds_domainid_t domain, std::string site) {
  Result<ReplayWindow> replay = ReplayWindowFromEnvironment();
  if (!replay.ok()) return replay.status();
  return Create(domain, std::move(site), *replay);
}

Result<Participant> Participant::Create(dds_domainid_t domain, std::string site,
                                        ReplayWindow replay) {
  if (Status s = ValidateSite(site); !s.ok()) return s;
  if (Status s = ValidateReplayWindow(replay); !s.ok()) return s;
  SetDdsSecurityPluginDirUnlessSet();  // deploy/cyclonedds/secure.xml's ${LDST_DDS_PLUGINS}
  const dds_entity_t handle = dds_create_participant(domain, nullptr, nullptr);
  if (handle < 0) {
    return FromDds(
        handle,
        "dds_create_participant(domain " +
            (domain == DDS_DOMAIN_DEFAULT ? std::string("default") : std::to_string(domain)) + ")");
  }
  Participant participant(handle, std::move(site), replay);
  QosPtr qos(dds_create_qos());
  if (!participant.site_.empty()) dds_qset_partition1(qos.get(), participant.site_.c_str());
  participant.publisher_ = Entity(dds_create_publisher(handle, qos.get(), nullptr));
  if (!participant.publisher_.valid()) {
    return FromDds(participant.publisher_.release(), "dds_create_publisher");
  }
  participant.subscriber_ = Entity(dds_create_subscriber(handle, qos.get(), nullptr));
  if (!participant.subscriber_.valid()) {
    return FromDds(participant.subscriber_.release(), "dds_create_subscriber");
  }
  const std::string pattern = TrackerPartitionPattern(participant.site_);
  const char* partitions[] = {participant.site_.c_str(), pattern.c_str()};
  QosPtr trackers(dds_create_qos());
  dds_qset_partition(trackers.get(), 2, partitions);
  participant.tracker_subscriber_ = Entity(dds_create_subscriber(handle, trackers.get(), nullptr));
  if (!participant.tracker_subscriber_.valid()) {
    return FromDds(participant.tracker_subscriber_.release(), "dds_create_subscriber(trackers)");
  }
  return participant;
}

Result<dds_domainid_t> Participant::domain_id() const {
  dds_domainid_t id = 0;
  const dds_return_t rc = dds_get_domainid(handle(), &id);
  if (rc < 0) return FromDds(rc, "dds_get_domainid");
  return id;
}

namespace detail {

dds_duration_t ToDdsDuration(std::chrono::nanoseconds d) {
  if (d.count() <= 0) return 0;
  if (d == std::chrono::nanoseconds::max()) return DDS_INFINITY;
  return static_cast<dds_duration_t>(d.count());
}

Result<uint32_t> MatchedCount(dds_entity_t endpoint, bool is_writer) {
  if (is_writer) {
    dds_publication_matched_status_t st{};
    const dds_return_t rc = dds_get_publication_matched_status(endpoint, &st);
    if (rc < 0) return FromDds(rc, "dds_get_publication_matched_status");
    return st.current_count;
  }
  dds_subscription_matched_status_t st{};
  const dds_return_t rc = dds_get_subscription_matched_status(endpoint, &st);
  if (rc < 0) return FromDds(rc, "dds_get_subscription_matched_status");
  return st.current_count;
}

Status WaitForMatched(dds_entity_t endpoint, bool is_writer, uint32_t count,
                      std::chrono::nanoseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  const dds_entity_t participant = dds_get_participant(endpoint);
  if (participant < 0) return FromDds(participant, "dds_get_participant");
  Entity waitset(dds_create_waitset(participant));
  if (!waitset.valid()) return FromDds(waitset.release(), "dds_create_waitset");
  const uint32_t mask =
      is_writer ? DDS_PUBLICATION_MATCHED_STATUS : DDS_SUBSCRIPTION_MATCHED_STATUS;
  if (dds_return_t rc = dds_set_status_mask(endpoint, mask); rc < 0) {
    return FromDds(rc, "dds_set_status_mask");
  }
  if (dds_return_t rc = dds_waitset_attach(waitset.handle(), endpoint, 0); rc < 0) {
    return FromDds(rc, "dds_waitset_attach");
  }
  for (;;) {
    // Reading the status also resets its "changed" flag, so the waitset re-arms.
    Result<uint32_t> matched = MatchedCount(endpoint, is_writer);
    if (!matched.ok()) return matched.status();
    if (*matched >= count) return Status::Ok();
    const auto left = deadline - std::chrono::steady_clock::now();
    if (left <= std::chrono::nanoseconds::zero()) {
      return {StatusCode::kUnavailable, std::string(is_writer ? "writer" : "reader") + " matched " +
                                            std::to_string(*matched) + " of " +
                                            std::to_string(count) + " peers before the timeout"};
    }
    const dds_return_t rc =
        dds_waitset_wait(waitset.handle(), nullptr, 0,
                         ToDdsDuration(std::chrono::duration_cast<std::chrono::nanoseconds>(left)));
    if (rc < 0) return FromDds(rc, "dds_waitset_wait");
  }
}

}  // namespace detail
}  // namespace ldst::bus
