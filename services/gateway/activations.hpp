#pragma once
// Internal to the gateway: ActivateCalibration calls waiting for the calibration service. Each
// sends a CalibrationRequest of kind ACTIVATE and is answered when the service republished the
// calibration set with a newer version of that calibration current, or with the service's error,
// or DEADLINE_EXCEEDED after activate_timeout_ms.

#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "gateway/call.hpp"
#include "gateway/request_writer.hpp"
#include "gateway/store.hpp"
#include "gateway/tracker_directory.hpp"
#include "ldst/v1/ldst.pb.h"
#include "service/counters.hpp"
#include "service/log.hpp"

namespace ldst::gateway {

class Activations {
 public:
  Activations(std::int64_t timeout_ms, RequestWriter* requests, Store* store,
              const TrackerDirectory* trackers, service::Counters* counters,
              service::Logger* logger)
      : timeout_ms_(timeout_ms),
        requests_(requests),
        store_(store),
        trackers_(trackers),
        counters_(counters),
        logger_(logger) {}

  /// Sends the ACTIVATE request; `call` is finished as the file comment says, `response` filled
  /// in on success.
  void Start(const std::string& tracker_id, const std::string& calibration_id, PendingCall call,
             v1::Calibration* response);

  // ---- the DDS loop ------------------------------------------------------------------------
  /// A reply to one of the ACTIVATE requests in progress: true when it was one (an OK reply
  /// waits for the republished set, an error finishes the call); false for any other request.
  bool OnReply(const ldst_CalibrationReply& reply);
  /// A calibration set received: finishes the activations it completes.
  void OnCalibration(const std::string& tracker_id, const std::string& calibration_id,
                     std::int64_t version);
  /// Finishes with DEADLINE_EXCEEDED those past their deadline.
  void CheckDeadlines();
  /// Finishes every one with `status` (shutdown).
  void CloseAll(const grpc::Status& status);

 private:
  struct Pending {
    std::string request_id;
    std::string tracker_id;
    std::string calibration_id;
    std::int64_t version_before = 0;
    std::chrono::steady_clock::time_point deadline;
    PendingCall call;
    v1::Calibration* response = nullptr;
    bool replied_ok = false;
  };

  const std::int64_t timeout_ms_;
  RequestWriter* requests_;
  Store* store_;
  const TrackerDirectory* trackers_;
  service::Counters* counters_;
  service::Logger* logger_;
  std::mutex mutex_;
  std::vector<Pending> pending_;
};

}  // namespace ldst::gateway
