#include "gateway/activations.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "bus/bus.hpp"
#include "gateway/api_util.hpp"
#include "gateway/convert.hpp"
#include "messages/messages.hpp"

namespace ldst::gateway {

void Activations::Start(const std::string& tracker_id, const std::string& calibration_id,
                        PendingCall call, v1::Calibration* response) {
  if (Status s = requests_->CheckService(); !s.ok()) return call.Finish(ToGrpc(s));
  Pending a;
  a.call = std::move(call);
  a.request_id = RandomId("activate-");
  a.tracker_id = tracker_id;
  a.calibration_id = calibration_id;
  a.deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms_);
  a.response = response;
  const std::optional<TrackerInfo> info = trackers_->Tracker(tracker_id);
  a.version_before = info ? info->current_version : 0;
  bus::Owned<ldst_CalibrationRequest> sample;
  sample.kind = ldst_CALIBRATION_REQUEST_ACTIVATE;
  Status s = bus::CopyToFixed(sample.request_id, a.request_id, "request_id");
  if (s.ok()) s = bus::CopyToFixed(sample.tracker_id, tracker_id, "tracker_id");
  if (s.ok()) s = bus::CopyToFixed(sample.calibration_id, calibration_id, "calibration_id");
  if (s.ok()) s = bus::AssignDds(sample.params, "");
  sample.created_ns = msg::NowNs();
  if (!s.ok()) return a.call.Finish(ToGrpc(s));
  const std::string request_id = a.request_id;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    pending_.push_back(std::move(a));
  }
  s = requests_->Write(sample);
  if (!s.ok()) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = std::find_if(pending_.begin(), pending_.end(),
                           [&](const Pending& x) { return x.request_id == request_id; });
    if (it != pending_.end()) {
      it->call.Finish({grpc::StatusCode::UNAVAILABLE,
                       "activate request could not be published: " + s.message()});
      pending_.erase(it);
    }
    return;
  }
  counters_->Increment("activations_requested");
  logger_->Info(
      "activation_requested",
      {{"calibration", CalibrationName(tracker_id, calibration_id)}, {"request_id", request_id}});
}

void Activations::OnCalibration(const std::string& tracker_id, const std::string& calibration_id,
                                std::int64_t version) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto it = pending_.begin(); it != pending_.end();) {
    if (it->tracker_id != tracker_id || it->calibration_id != calibration_id ||
        version <= it->version_before) {
      ++it;
      continue;
    }
    Result<std::optional<CalibrationRow>> row =
        store_->GetCalibrationVersion(tracker_id, calibration_id, version);
    if (!row.ok() || !row->has_value()) {
      it->call.Finish(
          {grpc::StatusCode::INTERNAL, "activated calibration not readable from the store"});
    } else {
      *it->response = ToProto(**row, /*active=*/true);
      it->call.Finish(grpc::Status::OK);
    }
    it = pending_.erase(it);
  }
}

bool Activations::OnReply(const ldst_CalibrationReply& reply) {
  const std::string request_id = bus::FromFixed(reply.request_id);
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = std::find_if(pending_.begin(), pending_.end(),
                         [&](const Pending& a) { return a.request_id == request_id; });
  if (it == pending_.end()) return false;
  if (reply.kind != ldst_CALIBRATION_REPLY_FINAL) return true;
  if (reply.status_code == 0) {
    it->replied_ok = true;  // the republished set completes it (OnCalibration)
    return true;
  }
  const std::string message = bus::FromDds(reply.message);
  it->call.Finish(
      {static_cast<grpc::StatusCode>(GrpcCodeOf(reply.status_code)),
       "calibration service: " + (message.empty() ? std::string("activate failed") : message)});
  pending_.erase(it);
  return true;
}

void Activations::CheckDeadlines() {
  const auto now = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto it = pending_.begin(); it != pending_.end();) {
    if (now < it->deadline) {
      ++it;
      continue;
    }
    it->call.Finish({grpc::StatusCode::DEADLINE_EXCEEDED,
                     fmt::format("the calibration service did not republish {} within {} ms{}",
                                 CalibrationName(it->tracker_id, it->calibration_id), timeout_ms_,
                                 it->replied_ok ? " (it replied OK)" : " (no reply)")});
    it = pending_.erase(it);
  }
}

void Activations::CloseAll(const grpc::Status& status) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (Pending& a : pending_) a.call.Finish(status);
  pending_.clear();
}

}  // namespace ldst::gateway
