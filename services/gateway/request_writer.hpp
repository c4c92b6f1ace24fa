#pragma once
// Internal to the gateway: the one writer of ldst/CalibrationRequest, shared by the run
// coordinator (RUN / NETWORK requests) and the activations (ACTIVATE), which write from the DDS
// loop and from gRPC threads: writes are serialised here.

#include <cstdint>
#include <mutex>

#include "base/result.hpp"
#include "bus/bus.hpp"

namespace ldst::gateway {

class RequestWriter {
 public:
  /// `domain`: the DDS domain id, for error messages.
  RequestWriter(bus::Writer<ldst_CalibrationRequest>* writer, std::int64_t domain)
      : writer_(writer), domain_(domain) {}

  Status Write(const ldst_CalibrationRequest& sample);
  Result<std::uint32_t> MatchedReaders() const { return writer_->MatchedReaders(); }
  /// kUnavailable when no calibration service reads CalibrationRequest.
  Status CheckService() const;
  /// Whether a calibration service matched since the last call (the publication-matched total
  /// count grew); `current` gets the readers matched now. DDS loop only.
  bool NewMatch(std::uint32_t* current);
  std::int64_t domain() const { return domain_; }

 private:
  bus::Writer<ldst_CalibrationRequest>* writer_;
  const std::int64_t domain_;
  std::mutex mutex_;
  std::uint32_t matched_total_ = 0;
};

}  // namespace ldst::gateway
