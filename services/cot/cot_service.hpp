#pragma once
// ldst-cot: Cursor-on-Target out. Subscribes ldst/TargetPosition and ldst/Observation (live
// readers: volatile, keep-last LiveDepth() per tracker, common/bus/qos.hpp) and sends
//   - every target position as a CoT event (uid ldst.<site>.<tracker>.<target>, type
//     target_type, how m-c), and
//   - each tracker's own position, the observer pose an Observation carries (uid
//     ldst.<site>.<tracker>, type tracker_type, how m-g), naming the calibration of the
//     tracker's last TargetPosition seen (none yet: calibrated="false", calibration_id "").
// Both rate-limited per uid by min_interval_ms (rate_limiter.hpp), to every configured UDP and
// TCP endpoint (cot_outputs.hpp). Event layout and the ce/le formula: cot_event.hpp.
//
// Why Observation for the tracker: TargetPosition does not carry the observer; PoseSample (the
// INS/GPS stream) stays on the tracker host, while Observation (observer pose at each range
// stamp) reaches the central host, where positioning and the gateway run.
//
// One thread: a WaitSet wakes on TargetPosition or Observation data or the shutdown signal, and
// at least every 100 ms to service the TCP connections (connect, reconnect, write). A
// ProcessStatus heartbeat with the counters goes out every status_period_ms.

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "base/result.hpp"
#include "cot_event.hpp"
#include "cot_outputs.hpp"
#include "io/json.hpp"
#include "rate_limiter.hpp"
#include "service/counters.hpp"
#include "service/log.hpp"
#include "service/matched_writers.hpp"

namespace ldst::cot {

/// The config file (a JSON object; every member optional, flags override it): see
/// CotConfigHelp() for the members and their ranges.
struct CotConfig {
  std::int64_t domain = 0;
  std::string log_level = "info";
  std::string process_id;  ///< ProcessStatus key; "" = cot@<host>/<pid>
  std::string site;        ///< the uids' <site>; "" = LDST_SITE, or "default" when that is unset
  std::string target_type = "a-u-G";
  std::string tracker_type = "a-f-G-E-S";
  bool trackers = true;                 ///< also send each tracker's own position
  double stale_s = 60.0;                ///< stale = time + stale_s, (0, 86400]
  std::int64_t min_interval_ms = 1000;  ///< per uid, [0, 3600000]
  std::int64_t status_period_ms = 1000;
  std::vector<UdpEndpoint> udp;
  std::vector<TcpEndpoint> tcp;
};

Status ReadCotConfig(const io::JsonValue& json, CotConfig* config);
Status ValidateCotConfig(const CotConfig& config);
const char* CotConfigHelp();

class CotService {
 public:
  static Result<std::unique_ptr<CotService>> Create(const CotConfig& config,
                                                    service::Logger* logger);
  ~CotService();
  Status Run();
  void Stop();
  service::Counters& counters() { return counters_; }

 private:
  struct Bus;
  CotService(const CotConfig& config, service::Logger* logger);
  Status DrainPositions();
  Status DrainObservations();
  /// Checks, rate-limits and sends one event to every output.
  void Emit(const CotEvent& event);

  CotConfig config_;
  EventOptions options_;
  service::Logger* logger_;
  service::Counters counters_;
  RateLimiter limiter_;
  std::unique_ptr<Bus> bus_;
  std::vector<std::unique_ptr<UdpOutput>> udp_;
  std::vector<std::unique_ptr<TcpOutput>> tcp_;
  std::map<std::string, CalibrationRef, std::less<>> calibration_of_;  ///< per tracker
  service::MatchedWritersLog matched_writers_;
  std::int64_t invalid_logged_window_start_ns_ = 0;
  std::int64_t invalid_logged_in_window_ = 0;
};

}  // namespace ldst::cot
