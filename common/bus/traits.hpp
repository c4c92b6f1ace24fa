#pragma once
// What the bus needs to know about an IDL-generated C type, and ownership of received samples.

#include <concepts>
#include <cstring>
#include <string_view>
#include <type_traits>

#include <dds/dds.h>

#include "bus/qos.hpp"

namespace ldst::bus {

/// Specialised once per IDL type (bus/topics.hpp does it for idl/ldst.idl):
///   static const dds_topic_descriptor_t* Descriptor();   // idlc's <Type>_desc
///   static constexpr std::string_view kName;              // default topic name
///   static constexpr QosProfile kProfile;                 // the topic's QoS profile
///   static constexpr bool kHasHeapMembers;                // any char* / sequence member?
template <typename T>
struct TopicTraits;

template <typename T>
concept BusType = std::is_trivially_copyable_v<T> && std::is_standard_layout_v<T> && requires {
  { TopicTraits<T>::Descriptor() } -> std::same_as<const dds_topic_descriptor_t*>;
  { TopicTraits<T>::kName } -> std::convertible_to<std::string_view>;
  { TopicTraits<T>::kProfile } -> std::convertible_to<QosProfile>;
  { TopicTraits<T>::kHasHeapMembers } -> std::convertible_to<bool>;
};

/// True for the topics whose samples belong to one tracker and are written by that tracker's
/// ingest: their writers may be bound to a tracker partition, their readers read every tracker
/// partition of the site (bus/tracker_partition.hpp). Specialised in bus/topics.hpp.
template <typename T>
inline constexpr bool kPerTrackerTopic = false;

/// A sample whose heap members (unbounded strings, sequences) belong to DDS's allocator and are
/// released with dds_sample_free(DDS_FREE_CONTENTS) when it is destroyed. It *is a* T (public
/// base), so fields read as usual: `sample.message`, `const T& t = sample;`. Move-only (a move
/// transfers the pointers and leaves the source zeroed); default-constructed all-zero.
/// Use it for received samples of types with heap members (Reader<T>::Sample) and for samples
/// you build with AssignDds / AssignSequence before writing.
template <BusType T>
class Owned : public T {
 public:
  Owned() : T{} {}
  /// Takes over `raw`'s heap members; `raw` is zeroed.
  explicit Owned(T&& raw) noexcept : T(raw) { Zero(raw); }
  Owned(Owned&& other) noexcept : T(static_cast<T&>(other)) { Zero(other); }
  Owned& operator=(Owned&& other) noexcept {
    if (this != &other) {
      FreeContents(*this);
      static_cast<T&>(*this) = static_cast<T&>(other);
      Zero(other);
    }
    return *this;
  }
  Owned(const Owned&) = delete;
  Owned& operator=(const Owned&) = delete;
  ~Owned() { FreeContents(*this); }

  T& get() { return *this; }
  const T& get() const { return *this; }

  /// Releases a T's DDS-owned heap members and zeroes it.
  static void FreeContents(T& sample) {
    if constexpr (TopicTraits<T>::kHasHeapMembers) {
      dds_sample_free(&sample, TopicTraits<T>::Descriptor(), DDS_FREE_CONTENTS);
    }
    Zero(sample);
  }

 private:
  static void Zero(T& sample) { std::memset(static_cast<void*>(&sample), 0, sizeof(T)); }
};

/// What a Reader<T> returns per sample: T itself for flat types (bounded strings and fixed
/// arrays only: copyable values), Owned<T> when T has heap members.
template <BusType T>
using SampleOf = std::conditional_t<TopicTraits<T>::kHasHeapMembers, Owned<T>, T>;

}  // namespace ldst::bus
