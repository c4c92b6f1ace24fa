#pragma once
// Internal to ldst-calibration: the private state and helpers shared by the two files of
// CalibrationService (calibration_service.cpp and calibration_requests.cpp).

#include <chrono>
#include <cstddef>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "base/result.hpp"
#include "bus/bus.hpp"
#include "calibration_run.hpp"
#include "calibration_service.hpp"
#include "calibration_store.hpp"
#include "estimation/recursive_estimator.hpp"
#include "estimation/summary.hpp"
#include "io/json.hpp"
#include "model/parameters.hpp"
#include "service/replay_trackers.hpp"
#include "service/status.hpp"

namespace ldst::calibration {

struct CalibrationService::Bus {
  bus::Participant participant;
  bus::Topic<ldst_Observation> observation_topic;
  bus::Topic<ldst_ReferencePoint> catalog_topic;
  bus::Topic<ldst_CalibrationRequest> request_topic;
  bus::Topic<ldst_CalibrationReply> reply_topic;
  bus::Topic<ldst_CalibrationParameters> calibration_topic;
  bus::Reader<ldst_Observation> observations;
  bus::WriterTrackers writers;  ///< the tracker each Observation writer is bound to
  service::ReplayTrackers observation_trackers;  ///< the trackers the replay reader carries
  bus::Reader<ldst_ReferencePoint> catalog;
  bus::Reader<ldst_CalibrationRequest> requests;
  bus::Writer<ldst_CalibrationReply> replies;
  bus::Writer<ldst_CalibrationParameters> calibrations;
  bus::ReadCondition observation_ready;
  bus::ReadCondition catalog_ready;
  bus::ReadCondition request_ready;
  bus::GuardCondition worker_done;
  std::unique_ptr<bus::ShutdownSignal> stop;
  bus::WaitSet waitset;
  std::unique_ptr<service::StatusPublisher> status;
};

struct CalibrationService::ActiveRun {
  RunSpec spec;
  bool computing = false;
  std::vector<Observation> collected;
  std::chrono::steady_clock::time_point started;
  std::chrono::steady_clock::time_point deadline;
  std::chrono::steady_clock::time_point last_progress;
  std::size_t reported = 0;              ///< collected count of the last progress reply
  std::size_t estimating_sightings = 0;  ///< handed to the estimator (computing)
  std::thread worker;
};

/// A network run in collect mode (window runs are estimated when they arrive).
struct CalibrationService::NetworkRun {
  RunSpec spec;
  std::map<std::string, std::size_t> common_collected;  ///< per tracker: common-target sightings
  std::vector<Observation> collected;                   ///< common-target and reference ones
  std::chrono::steady_clock::time_point deadline;
  std::chrono::steady_clock::time_point last_progress;
  std::size_t reported = 0;  ///< the fewest collected, as last reported
  /// The fewest common-target sightings collected by any listed tracker.
  std::size_t Fewest() const;
};

struct CalibrationService::Finished {
  std::string tracker_id;
  Result<RunOutcome> outcome = Status(StatusCode::kInternal, "not run");
};

struct CalibrationService::Continuous {
  explicit Continuous(RecursiveEstimator f) : filter(std::move(f)) {}
  RecursiveEstimator filter;
  int applied_since_publish = 0;
};

namespace detail {

/// A status code as CalibrationReply.status_code carries it (google.rpc.Code numbering).
inline int Code(StatusCode code) { return static_cast<int>(code); }

/// A new calibration version to store: the parameters with the observability part ("report") of
/// its cal.json, which CalibrationParameters.observability_report carries.
StoredCalibration NewCalibration(const Calibration& calibration, const EstimationSummary& summary,
                                 const io::JsonValue& report, int sightings_used,
                                 const char* source, std::string request_id);

}  // namespace detail
}  // namespace ldst::calibration
