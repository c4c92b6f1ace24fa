#pragma once
// Typed topics, writers and readers over the Cyclone DDS C API.

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <dds/dds.h>

#include "base/result.hpp"
#include "bus/entity.hpp"
#include "bus/qos.hpp"
#include "bus/status.hpp"
#include "bus/tracker_partition.hpp"
#include "bus/traits.hpp"

namespace ldst::bus {

/// A topic of type T on one participant, with its QoS profile.
template <BusType T>
class Topic {
 public:
  /// The topic TopicTraits<T>::kName with TopicTraits<T>::kProfile.
  static Result<Topic> Create(const Participant& participant) {
    return Create(participant, std::string(TopicTraits<T>::kName), TopicTraits<T>::kProfile);
  }
  /// A topic of type T under another name (tests, side channels); same profile by default.
  static Result<Topic> Create(const Participant& participant, std::string name,
                              QosProfile profile = TopicTraits<T>::kProfile) {
    if (name.empty()) return InvalidArgument("topic name must not be empty");
    QosPtr qos = MakeQos(profile, QosTarget::kTopic, participant.replay_window());
    const dds_entity_t h = dds_create_topic(participant.handle(), TopicTraits<T>::Descriptor(),
                                            name.c_str(), qos.get(), nullptr);
    if (h < 0) return FromDds(h, "dds_create_topic(" + name + ")");
    return Topic(h, std::move(name), profile);
  }

  dds_entity_t handle() const { return entity_.handle(); }
  const std::string& name() const { return name_; }
  QosProfile profile() const { return profile_; }

 private:
  Topic(dds_entity_t h, std::string name, QosProfile profile)
      : entity_(h), name_(std::move(name)), profile_(profile) {}
  Entity entity_;
  std::string name_;
  QosProfile profile_;
};

/// Publishes samples of T.
template <BusType T>
class Writer {
 public:
  /// A writer with the topic's QoS profile.
  static Result<Writer> Create(const Participant& participant, const Topic<T>& topic) {
    return Create(participant, topic, topic.profile());
  }
  /// A writer in the site's partition (publisher()). For a per-tracker topic it is bound to no
  /// tracker (tests, tools, bus_bench); a tracker's ingest uses Create(..., tracker).
  static Result<Writer> Create(const Participant& participant, const Topic<T>& topic,
                               QosProfile profile) {
    QosPtr qos = MakeQos(profile, QosTarget::kWriter, participant.replay_window());
    const dds_entity_t h =
        dds_create_writer(participant.publisher(), topic.handle(), qos.get(), nullptr);
    if (h < 0) return FromDds(h, "dds_create_writer(" + topic.name() + ")");
    return Writer(h);
  }
  /// A writer of a per-tracker topic bound to `tracker`: under a publisher of its own (owned by
  /// the writer) in the partition TrackerPartition(site, tracker). InvalidArgument for an
  /// invalid tracker id; "Not Allowed By Security" when DDS Security does not grant the
  /// participant that partition.
  static Result<Writer> Create(const Participant& participant, const Topic<T>& topic,
                               std::string_view tracker) requires kPerTrackerTopic<T> {
    Result<std::string> partition = TrackerPartitionFor(participant.site(), tracker);
    if (!partition.ok()) return partition.status();
    QosPtr pqos(dds_create_qos());
    dds_qset_partition1(pqos.get(), partition->c_str());
    Entity publisher(dds_create_publisher(participant.handle(), pqos.get(), nullptr));
    if (!publisher.valid()) {
      return FromDds(publisher.release(), "dds_create_publisher(" + *partition + ")");
    }
    QosPtr qos = MakeQos(topic.profile(), QosTarget::kWriter, participant.replay_window());
    const dds_entity_t h =
        dds_create_writer(publisher.handle(), topic.handle(), qos.get(), nullptr);
    if (h < 0) {
      return FromDds(h, "dds_create_writer(" + topic.name() + ", partition " + *partition + ")");
    }
    Writer writer(h);
    writer.publisher_ = std::move(publisher);
    return writer;
  }

  /// Serialises and sends `sample` (DDS keeps no reference to it).
  Status Write(const T& sample) {
    const dds_return_t rc = dds_write(handle(), &sample);
    return rc < 0 ? FromDds(rc, "dds_write") : Status::Ok();
  }
  /// Marks the instance with `key_sample`'s key as disposed (deleted) for all readers.
  Status Dispose(const T& key_sample) {
    return FromDds(dds_dispose(handle(), &key_sample), "dds_dispose");
  }
  /// Tells readers this writer no longer updates the instance with `key_sample`'s key.
  Status Unregister(const T& key_sample) {
    return FromDds(dds_unregister_instance(handle(), &key_sample), "dds_unregister_instance");
  }

  Result<uint32_t> MatchedReaders() const { return detail::MatchedCount(handle(), true); }
  /// Waits until at least `count` readers are matched (kUnavailable on timeout). Use before
  /// the first write on VOLATILE topics, where samples written earlier are not delivered.
  Status WaitForReaders(uint32_t count, std::chrono::nanoseconds timeout) const {
    return detail::WaitForMatched(handle(), true, count, timeout);
  }
  /// Waits until every matched reliable reader acknowledged everything written so far.
  Status WaitForAcks(std::chrono::nanoseconds timeout) const {
    return FromDds(dds_wait_for_acks(handle(), detail::ToDdsDuration(timeout)),
                   "dds_wait_for_acks");
  }

  dds_entity_t handle() const { return entity_.handle(); }

 private:
  explicit Writer(dds_entity_t h) : entity_(h) {}
  Entity publisher_;  ///< a tracker-bound writer's own publisher (deleted after the writer)
  Entity entity_;
};

/// What a reader lost inside DDS so far (totals since it was created): `lost` samples it will
/// never receive (SAMPLE_LOST: a writer dropped them before this reader acknowledged them, or a
/// best-effort gap), `rejected` samples it refused (SAMPLE_REJECTED: a resource limit; a reliable
/// writer sends them again). A KEEP_LAST history that overwrote an unread sample of an instance
/// counts in neither: a service sees that as a gap in the tracker's sequence.
struct ReaderLosses {
  std::uint64_t lost = 0;
  std::uint64_t rejected = 0;
};

/// A received sample with its DDS sample info (instance state, source timestamp, ...). When
/// info.valid_data is false the sample only carries the key of an instance whose state changed
/// (disposed / no writers).
template <BusType T>
struct Received {
  SampleOf<T> data;
  dds_sample_info_t info;
};

/// A sample of a per-tracker topic with the tracker its writer is bound to
/// (WriterTrackers::Of: "" = the site partition, an error = unknown).
template <BusType T>
struct FromWriter {
  SampleOf<T> data;
  Result<std::string> writer_tracker;
};

/// Receives samples of T. Take/Read deserialize into a reader-owned buffer of T (the "sample
/// buffer" form of dds_take/dds_read, no loans), then hand the samples out by value: for types
/// with heap members the pointers move into Owned<T>, which frees them; nothing stays with DDS.
/// A reader of a per-tracker topic (kPerTrackerTopic) is under the participant's tracker
/// subscriber: it reads the site's partition and every tracker partition of the site.
template <BusType T>
class Reader {
 public:
  using Sample = SampleOf<T>;
  static constexpr uint32_t kDefaultMax = 256;

  /// A reader with the topic's QoS profile.
  static Result<Reader> Create(const Participant& participant, const Topic<T>& topic) {
    return Create(participant, topic, topic.profile());
  }
  static Result<Reader> Create(const Participant& participant, const Topic<T>& topic,
                               QosProfile profile) {
    return Create(participant, topic, profile, QosTarget::kReader);
  }
  /// A reader that receives the writers' replay window (the site's, participant.
  /// replay_window()) when it (re)joins: transient-local with that depth per instance. Only
  /// differs from Create for kObservations and kTargetPositions.
  static Result<Reader> CreateReplay(const Participant& participant, const Topic<T>& topic) {
    return Create(participant, topic, topic.profile(), QosTarget::kReplayReader);
  }
  static Result<Reader> Create(const Participant& participant, const Topic<T>& topic,
                               QosProfile profile, QosTarget target) {
    QosPtr qos = MakeQos(profile, target, participant.replay_window());
    const dds_entity_t subscriber =
        kPerTrackerTopic<T> ? participant.tracker_subscriber() : participant.subscriber();
    const dds_entity_t h = dds_create_reader(subscriber, topic.handle(), qos.get(), nullptr);
    if (h < 0) return FromDds(h, "dds_create_reader(" + topic.name() + ")");
    return Reader(h);
  }

  /// Removes and returns up to `max` valid samples (oldest first per instance). Instance-state
  /// notifications without data (dispose, no writers) are consumed and skipped; use
  /// TakeWithInfo to see them. An empty vector means nothing was available.
  Result<std::vector<Sample>> Take(uint32_t max = kDefaultMax) { return Collect(true, max); }
  /// Like Take but leaves the samples in the reader (marked read): the reader's history is the
  /// current state (e.g. the catalog, keep-last 1 per key).
  Result<std::vector<Sample>> Read(uint32_t max = kDefaultMax) { return Collect(false, max); }
  /// Takes up to `max` samples including data-less instance-state notifications.
  Result<std::vector<Received<T>>> TakeWithInfo(uint32_t max = kDefaultMax) {
    Result<uint32_t> n = Fetch(true, max);
    if (!n.ok()) return n.status();
    std::vector<Received<T>> out;
    out.reserve(*n);
    for (uint32_t i = 0; i < *n; ++i) out.push_back(Received<T>{Extract(i), infos_[i]});
    return out;
  }

  /// Takes up to `max` valid samples of a per-tracker topic, each with the tracker its writer
  /// is bound to (looked up in `writers`, once per writer).
  Result<std::vector<FromWriter<T>>> TakeFromWriters(
      WriterTrackers* writers, uint32_t max = kDefaultMax) requires kPerTrackerTopic<T> {
    Result<uint32_t> n = Fetch(true, max);
    if (!n.ok()) return n.status();
    std::vector<FromWriter<T>> out;
    out.reserve(*n);
    for (uint32_t i = 0; i < *n; ++i) {
      if (infos_[i].valid_data) {
        out.push_back({Extract(i), writers->Of(handle(), infos_[i].publication_handle)});
      } else {
        Owned<T>::FreeContents(buffer_[i]);
      }
    }
    return out;
  }

  /// SAMPLE_LOST and SAMPLE_REJECTED totals of this reader (ReaderLosses).
  Result<ReaderLosses> Losses() const {
    dds_sample_lost_status_t lost{};
    if (dds_return_t rc = dds_get_sample_lost_status(handle(), &lost); rc < 0) {
      return FromDds(rc, "dds_get_sample_lost_status");
    }
    dds_sample_rejected_status_t rejected{};
    if (dds_return_t rc = dds_get_sample_rejected_status(handle(), &rejected); rc < 0) {
      return FromDds(rc, "dds_get_sample_rejected_status");
    }
    return ReaderLosses{lost.total_count, rejected.total_count};
  }

  Result<uint32_t> MatchedWriters() const { return detail::MatchedCount(handle(), false); }
  /// Waits until at least `count` writers are matched (kUnavailable on timeout).
  Status WaitForWriters(uint32_t count, std::chrono::nanoseconds timeout) const {
    return detail::WaitForMatched(handle(), false, count, timeout);
  }

  dds_entity_t handle() const { return entity_.handle(); }

 private:
  explicit Reader(dds_entity_t h) : entity_(h) {}

  // dds_take/dds_read into buffer_[0, n); returns n.
  Result<uint32_t> Fetch(bool take, uint32_t max) {
    if (max == 0 || max > static_cast<uint32_t>(INT32_MAX)) {
      return InvalidArgument("Reader: max must be in [1, INT32_MAX]");
    }
    if (buffer_.size() < max) {
      buffer_.resize(max);  // value-initialised: all zero, no heap members yet
      infos_.resize(max);
      pointers_.resize(max);
      // Only when the buffer moved: filling `max` pointers on every take cost ~3,000
      // instructions per take, as much as the take itself at one sample per take (callgrind).
      for (std::size_t i = 0; i < buffer_.size(); ++i) pointers_[i] = &buffer_[i];
    }
    const dds_return_t rc = take ? dds_take(handle(), pointers_.data(), infos_.data(), max, max)
                                 : dds_read(handle(), pointers_.data(), infos_.data(), max, max);
    if (rc < 0) return FromDds(rc, take ? "dds_take" : "dds_read");
    return static_cast<uint32_t>(rc);
  }

  // Hands buffer_[i] out, leaving the buffer slot zeroed (no heap members) for the next fetch.
  Sample Extract(uint32_t i) {
    if constexpr (TopicTraits<T>::kHasHeapMembers) {
      return Owned<T>(std::move(buffer_[i]));
    } else {
      return buffer_[i];
    }
  }

  Result<std::vector<Sample>> Collect(bool take, uint32_t max) {
    Result<uint32_t> n = Fetch(take, max);
    if (!n.ok()) return n.status();
    std::vector<Sample> out;
    out.reserve(*n);
    for (uint32_t i = 0; i < *n; ++i) {
      if (infos_[i].valid_data) {
        out.push_back(Extract(i));
      } else {
        Owned<T>::FreeContents(buffer_[i]);  // key-only sample: release whatever was filled in
      }
    }
    return out;
  }

  Entity entity_;
  std::vector<T> buffer_;
  std::vector<dds_sample_info_t> infos_;
  std::vector<void*> pointers_;
};

}  // namespace ldst::bus
