#pragma once
// The one gate every received Observation passes before a service uses it (positioning,
// calibration, the gateway's last-seen): the field checks of ValidateIncomingObservation plus the
// checks that need memory of earlier samples or the local clock.
//
// Rules, in order (the first that fails rejects the sample; `field` names it):
//   0. The writer binding (the overload with `writer_tracker`, bus::WriterTrackers::Of): a
//      writer in a tracker partition "S.trk.T" may only send tracker_id T; a writer whose
//      partition names no tracker of the site, or that left before its sample was taken (its
//      partition is unknown), is rejected too ("tracker_id"). A writer in the site partition
//      itself ("" : tests, tools, bus_bench) is not bound to a tracker.
//   1. tracker_id not empty, and in `trackers` when that allow-list is not empty. With an empty
//      list any id is accepted, but at most `max_trackers` distinct ids are ever remembered: past
//      that, a new id is rejected (a peer inventing ids cannot grow this state, or a service's
//      per-tracker state, without bound).
//   2. ValidateIncomingObservation (finite values, latitude, longitude, angles, range and sigmas in
//      their domains, stamp_ns > 0).
//   3. stamp_ns at most max_future_ns ahead of the local UTC clock (now_ns).
//   4. Against the last ACCEPTED sample of the same tracker (a rejected one changes nothing):
//        sequence == last: a duplicate -> rejected ("sequence");
//        sequence <  last: the writer restarted (a new ingest session; a reader that matched
//          late misses its first samples), whatever its stamp -> accepted, `restarted` set;
//          a replay of old samples looks the same (DDS Security stops that);
//        sequence >  last and stamp_ns < last stamp: the stamp goes backwards -> rejected
//          ("stamp_ns");
//        sequence >  last + 1: samples were lost upstream -> accepted, `skipped` = how many.
//
// What this cannot stop alone: a peer that copies a tracker's id and sends plausible, in-order
// samples from the site partition is indistinguishable from the tracker here; DDS Security
// (permissions per topic and partition: ingest-T may publish only in "S.trk.T", no ingest
// identity in S) with rule 0 is the defence against that. A sample stamped up to max_future_ns
// ahead is accepted and then holds the tracker's stamp high, so keep max_future_ns as small as the
// trackers' clocks and simulators allow (a simulator at N x real time stamps ahead of the clock).

#include <cstdint>
#include <set>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "base/result.hpp"
#include "bus/topics.hpp"
#include "model/observation.hpp"

namespace ldst::msg {

struct ScreenOptions {
  std::vector<std::string> trackers;                        ///< allow-list; empty = any id
  std::int64_t max_future_ns = 86'400LL * 1'000'000'000LL;  ///< one day
  std::size_t max_trackers = 4096;  ///< distinct ids remembered when `trackers` is empty
};

/// The verdict on one sample.
struct Screening {
  Status status;      ///< Ok = accepted; else InvalidArgument, message starts with the field
  std::string field;  ///< the rejected field ("tracker_id", "range_m", ...); "" if accepted
  std::uint64_t skipped = 0;  ///< accepted after a gap: sequence numbers missing before it
  bool restarted = false;     ///< accepted: the sequence stepped back (a restarted writer)
  bool ok() const { return status.ok(); }
};

/// Not thread-safe: one thread (the service loop) owns it.
class ObservationScreen {
 public:
  explicit ObservationScreen(ScreenOptions options = {});

  /// Checks `idl` at local UTC time now_ns (ns since the Unix epoch); on success `parsed` holds
  /// the converted Observation and the tracker's last accepted sample becomes this one.
  Screening Check(const ldst_Observation& idl, Observation* parsed, std::int64_t now_ns);
  /// Check after rule 0: `writer_tracker` is the tracker the sample's writer is bound to
  /// (bus::WriterTrackers::Of: "" = the site partition, unbound; an error = unknown).
  Screening Check(const ldst_Observation& idl, Observation* parsed, std::int64_t now_ns,
                  const Result<std::string>& writer_tracker);

  /// Trackers with state (at most max_trackers, or the allow-list's size).
  std::size_t tracker_count() const { return last_.size(); }

 private:
  struct Last {
    std::uint64_t sequence = 0;
    std::int64_t stamp_ns = 0;
  };
  struct Hash {
    using is_transparent = void;
    std::size_t operator()(std::string_view s) const { return std::hash<std::string_view>{}(s); }
  };
  Screening CheckOrder(const ldst_Observation& idl, Last* last) const;

  ScreenOptions options_;
  std::set<std::string, std::less<>> allowed_;
  std::unordered_map<std::string, Last, Hash, std::equal_to<>> last_;
};

/// The field an InvalidArgument message of ValidateIncomingObservation names: its text up to
/// the first ' ' or ':' ("range_m = nan: ..." -> "range_m").
std::string FieldOfMessage(std::string_view message);

}  // namespace ldst::msg
