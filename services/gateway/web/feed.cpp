#include "gateway/web/feed.hpp"

#include <fmt/format.h>

#include "gateway/convert.hpp"
#include "io/json.hpp"

namespace ldst::gateway {

bool FeedClient::PushPosition(std::string json) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (closed_) return false;
  bool dropped = false;
  if (positions_.size() >= depth_) {
    positions_.pop_front();
    ++dropped_;
    dropped = true;
  }
  positions_.push_back(std::move(json));
  ready_.notify_one();
  return dropped;
}

void FeedClient::PushSnapshot(const std::string& event, std::string json) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (closed_) return;
  snapshots_[event] = std::move(json);
  ready_.notify_one();
}

void FeedClient::Close() {
  std::lock_guard<std::mutex> lock(mutex_);
  closed_ = true;
  ready_.notify_all();
}

bool FeedClient::Next(std::string* frame, std::chrono::milliseconds wait) {
  std::unique_lock<std::mutex> lock(mutex_);
  ready_.wait_for(lock, wait,
                  [this] { return closed_ || !positions_.empty() || !snapshots_.empty(); });
  if (closed_) return false;
  frame->clear();
  for (const auto& [event, json] : snapshots_)
    *frame += fmt::format("event: {}\ndata: {}\n\n", event, json);
  snapshots_.clear();
  if (!positions_.empty()) {
    *frame += fmt::format("event: positions\ndata: {{\"dropped\":{},\"positions\":[", dropped_);
    for (std::size_t i = 0; i < positions_.size(); ++i) {
      if (i > 0) *frame += ',';
      *frame += positions_[i];
    }
    *frame += "]}\n\n";
    positions_.clear();
  }
  if (frame->empty()) *frame = ": keep-alive\n\n";
  return true;
}

std::shared_ptr<FeedClient> EventFeed::Add() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (closed_ || clients_.size() >= max_clients_) {
    counters_->Increment("web_feed_clients_refused");
    return nullptr;
  }
  auto client = std::make_shared<FeedClient>(depth_);
  clients_.insert(client);
  counters_->Increment("web_feed_clients_total");
  return client;
}

void EventFeed::Remove(const std::shared_ptr<FeedClient>& client) {
  client->Close();
  std::lock_guard<std::mutex> lock(mutex_);
  clients_.erase(client);
}

void EventFeed::Close() {
  std::lock_guard<std::mutex> lock(mutex_);
  closed_ = true;
  for (const auto& client : clients_) client->Close();
}

std::size_t EventFeed::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return clients_.size();
}

std::string PositionJson(const v1::TargetPosition& p) {
  // Strings through the JSON writer (escaping); numbers shortest round-trip.
  const auto text = [](const std::string& s) { return io::WriteJson(io::JsonValue(s), 0); };
  const auto cov = [&p](int i) {
    return p.covariance_enu_m2_size() == 9 ? p.covariance_enu_m2(i) : 0.0;
  };
  return fmt::format(
      "{{\"tracker\":{},\"target_id\":{},\"time_ns\":{},\"lat_deg\":{},\"lon_deg\":{},"
      "\"height_m\":{},\"sigma_east_m\":{},\"sigma_north_m\":{},\"sigma_up_m\":{},"
      "\"cov_ee_m2\":{},\"cov_en_m2\":{},\"cov_nn_m2\":{},\"calibration\":{},"
      "\"calibration_version\":{},\"flags\":{},\"observation_sequence\":{}}}",
      text(p.tracker()), text(p.target_id()), NsOf(p.time()), p.lat_deg(), p.lon_deg(),
      p.height_m(), p.sigma_east_m(), p.sigma_north_m(), p.sigma_up_m(), cov(0), cov(1), cov(4),
      text(p.calibration()), p.calibration_version(), p.flags(), p.observation_sequence());
}

}  // namespace ldst::gateway
