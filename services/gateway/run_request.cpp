#include "gateway/run_request.hpp"

#include <fmt/format.h>

#include "gateway/api_util.hpp"
#include "gateway/convert.hpp"

namespace ldst::gateway {
namespace {

constexpr std::uint32_t kMaxCollectCount = 1000000;
constexpr std::int64_t kDefaultCollectTimeoutMs = 60000;
constexpr std::int64_t kMaxCollectTimeoutMs = 24LL * 3600 * 1000;

grpc::Status Invalid(std::string_view prefix, std::string_view rest) {
  return {grpc::StatusCode::INVALID_ARGUMENT, fmt::format("{}.{}", prefix, rest)};
}

grpc::Status ReadWindow(std::string_view prefix, const v1::TimeWindow& w, std::int64_t now_ns,
                        RunRow* row) {
  if (w.has_start_time() && !ValidTimestamp(w.start_time()))
    return Invalid(prefix, "window.start_time: out of range");
  if (w.has_end_time() && !ValidTimestamp(w.end_time()))
    return Invalid(prefix, "window.end_time: out of range");
  row->window_start_ns = w.has_start_time() ? NsOf(w.start_time()) : 0;
  row->window_end_ns = w.has_end_time() ? NsOf(w.end_time()) : now_ns;
  if (row->window_end_ns <= 0) return Invalid(prefix, "window.end_time: must be after 1970-01-01");
  if (row->window_end_ns <= row->window_start_ns)
    return Invalid(prefix, "window.end_time: must be after start_time");
  return grpc::Status::OK;
}

grpc::Status ReadCollect(std::string_view prefix, const v1::CollectSightings& c,
                         std::uint32_t min_count, RunRow* row) {
  if (c.count() < min_count)
    return Invalid(prefix,
                   fmt::format("collect.count: must be >= {}, got {}", min_count, c.count()));
  if (c.count() > kMaxCollectCount)
    return Invalid(prefix, fmt::format("collect.count: at most {}", kMaxCollectCount));
  std::int64_t timeout_ms = kDefaultCollectTimeoutMs;
  if (c.has_timeout()) {
    const auto& d = c.timeout();
    if (d.seconds() < 0 || d.nanos() < 0 || d.nanos() >= 1000000000)
      return Invalid(prefix, "collect.timeout: must be a positive duration");
    if (d.seconds() > kMaxCollectTimeoutMs / 1000)
      return Invalid(prefix, "collect.timeout: at most 24 h");
    timeout_ms = d.seconds() * 1000 + d.nanos() / 1000000;
    if (timeout_ms <= 0) return Invalid(prefix, "collect.timeout: must be at least 1 ms");
  }
  row->collect_count = c.count();
  row->timeout_ms = static_cast<std::uint32_t>(timeout_ms);
  row->sightings_needed = c.count();
  return grpc::Status::OK;
}

}  // namespace

grpc::Status ReadRunModel(std::string_view prefix, int model,
                          const google::protobuf::RepeatedPtrField<std::string>& params,
                          RunRow* row) {
  const std::optional<AttitudeModel> parsed = ModelFromProto(model);
  if (!parsed) return Invalid(prefix, fmt::format("model: unknown AttitudeModel value {}", model));
  std::vector<std::string> elements(params.begin(), params.end());
  Result<std::vector<std::string>> list =
      ParseParamList(fmt::format("{}.params", prefix), elements, *parsed);
  if (!list.ok()) return ToGrpc(list.status());
  row->model = *parsed;
  row->params = *list;
  return grpc::Status::OK;
}

grpc::Status ReadRunSightings(std::string_view prefix, const v1::TimeWindow* window,
                              const v1::CollectSightings* collect, std::uint32_t min_count,
                              std::int64_t now_ns, RunRow* row) {
  if (window != nullptr) return ReadWindow(prefix, *window, now_ns, row);
  if (collect != nullptr) return ReadCollect(prefix, *collect, min_count, row);
  return Invalid(prefix, "sightings: set either window or collect");
}

}  // namespace ldst::gateway
