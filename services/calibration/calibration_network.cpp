// CalibrationService, part 3: network calibration runs (CalibrationRequest kind NETWORK, issue
// 13). A window run is estimated when it arrives; a collect run gathers collect_count new
// common-target sightings of every listed tracker (and the reference sightings meanwhile).
// The estimation runs on the service loop (EstimateNetwork takes milliseconds for a few
// trackers and tens of targets: core_bench BM_NetworkCalibration); its calibrations are stored
// in one transaction and published only after that committed: all or none.
#include <algorithm>
#include <chrono>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "bus/bus.hpp"
#include "calibration_service.hpp"
#include "calibration_service_parts.hpp"
#include "messages/messages.hpp"
#include "network_run.hpp"

namespace ldst::calibration {
namespace {

using Clock = std::chrono::steady_clock;

ldst_NetworkTargetResult TargetToIdl(const NetworkTargetEstimate& t) {
  ldst_NetworkTargetResult idl{};
  (void)bus::CopyToFixed(idl.target_id, t.target_id, "target_id");  // it came from an Id
  idl.epoch = t.epoch;
  idl.lat_deg = t.geodetic.lat_deg;
  idl.lon_deg = t.geodetic.lon_deg;
  idl.height_m = t.geodetic.height_m;
  idl.ecef_x_m = t.ecef_m.x();
  idl.ecef_y_m = t.ecef_m.y();
  idl.ecef_z_m = t.ecef_m.z();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) idl.cov_enu_m2[3 * r + c] = t.covariance_enu_m2(r, c);
  idl.sightings = static_cast<std::uint32_t>(std::max(0, t.sightings));
  idl.trackers = static_cast<std::uint32_t>(std::max(0, t.trackers));
  idl.constrains_trackers = t.constrains_trackers;
  return idl;
}

}  // namespace

using detail::Code;
using detail::NewCalibration;

std::size_t CalibrationService::NetworkRun::Fewest() const {
  std::size_t fewest = SIZE_MAX;
  for (const std::string& tracker : spec.network_trackers) {
    auto it = common_collected.find(tracker);
    fewest = std::min(fewest, it == common_collected.end() ? std::size_t{0} : it->second);
  }
  return fewest == SIZE_MAX ? 0 : fewest;
}

std::string CalibrationService::RunHolding(const std::string& tracker_id) const {
  if (auto it = runs_.find(tracker_id); it != runs_.end()) return it->second->spec.request_id;
  for (const auto& [id, run] : network_runs_) {
    const auto& trackers = run->spec.network_trackers;
    if (std::find(trackers.begin(), trackers.end(), tracker_id) != trackers.end()) return id;
  }
  return "";
}

void CalibrationService::StartNetworkRun(RunSpec spec) {
  for (const std::string& tracker : spec.network_trackers) {
    if (const std::string holder = RunHolding(tracker); !holder.empty()) {
      counters_.Increment("runs_failed");
      ReplyError(spec.request_id,
                 Status(StatusCode::kAborted,
                        fmt::format("a calibration run for tracker \"{}\" is in progress "
                                    "(request {})",
                                    tracker, holder)));
      return;
    }
  }
  logger_->Info("network_request",
                {{"request_id", spec.request_id},
                 {"trackers", fmt::format("{}", fmt::join(spec.network_trackers, ","))},
                 {"window", spec.window},
                 {"collect_count", spec.collect_count}});
  if (spec.window) {
    std::vector<Observation> sightings;
    for (const std::string& tracker : spec.network_trackers) {
      for (SightingKind kind : {SightingKind::kCommonTarget, SightingKind::kReference}) {
        Result<std::vector<StoredSighting>> stored = store_.Sightings(
            tracker, spec.window_start_ns, spec.window_end_ns, config_.max_window_sightings, kind);
        if (!stored.ok()) {
          NoteStoreError(stored.status());
          counters_.Increment("runs_failed");
          ReplyError(spec.request_id, stored.status());
          return;
        }
        for (StoredSighting& s : *stored) sightings.push_back(std::move(s.observation));
      }
    }
    FinishNetworkRun(spec, sightings);
    return;
  }
  auto run = std::make_unique<NetworkRun>();
  run->spec = std::move(spec);
  run->last_progress = Clock::now();
  run->deadline = run->last_progress + std::chrono::milliseconds(run->spec.timeout_ms);
  NetworkRun& active = *network_runs_.emplace(run->spec.request_id, std::move(run)).first->second;
  ReplyNetworkProgress(active);
}

void CalibrationService::FeedNetwork(const std::vector<StoredSighting>& common,
                                     const std::vector<StoredSighting>& references) {
  for (auto& [id, run] : network_runs_) {
    const auto& trackers = run->spec.network_trackers;
    auto listed = [&](const StoredSighting& s) {
      return std::find(trackers.begin(), trackers.end(), s.observation.tracker_id) !=
             trackers.end();
    };
    for (const StoredSighting& s : common) {
      if (!listed(s)) continue;
      std::size_t& n = run->common_collected[s.observation.tracker_id];
      if (n >= run->spec.collect_count) continue;
      ++n;
      run->collected.push_back(s.observation);
    }
    for (const StoredSighting& s : references)
      if (listed(s)) run->collected.push_back(s.observation);
  }
}

void CalibrationService::ReplyNetworkProgress(const NetworkRun& run) {
  ldst_CalibrationProgress progress{};
  progress.phase = ldst_CALIBRATION_PHASE_COLLECTING;
  progress.sightings_collected = static_cast<std::uint32_t>(run.Fewest());
  progress.sightings_needed = run.spec.collect_count;
  SendReply(run.spec.request_id,
            FinalReply{0,
                       fmt::format("collecting {}/{} common-target sightings per tracker",
                                   progress.sightings_collected, progress.sightings_needed),
                       "",
                       "",
                       {},
                       {}},
            &progress);
}

void CalibrationService::CheckNetworkRuns(bool stopping) {
  const auto now = Clock::now();
  for (auto it = network_runs_.begin(); it != network_runs_.end();) {
    NetworkRun& run = *it->second;
    const std::size_t fewest = run.Fewest();
    if (fewest >= run.spec.collect_count && !stopping) {
      std::unique_ptr<NetworkRun> done = std::move(it->second);
      it = network_runs_.erase(it);
      FinishNetworkRun(done->spec, done->collected);
      continue;
    }
    if (stopping || now >= run.deadline) {
      counters_.Increment("runs_failed");
      const std::string counts = fmt::format(
          "{} of {} common-target sightings from the tracker "
          "with fewest; no tracker was calibrated",
          fewest, run.spec.collect_count);
      ReplyError(run.spec.request_id,
                 stopping ? Status(StatusCode::kUnavailable,
                                   "the calibration service is stopping (" + counts + ")")
                          : FailedPrecondition(fmt::format("timed out after {} ms with {}",
                                                           run.spec.timeout_ms, counts)));
      it = network_runs_.erase(it);
      continue;
    }
    if (fewest != run.reported &&
        now - run.last_progress >= std::chrono::milliseconds(config_.progress_interval_ms)) {
      run.reported = fewest;
      run.last_progress = now;
      ReplyNetworkProgress(run);
    }
    ++it;
  }
}

void CalibrationService::FinishNetworkRun(const RunSpec& spec,
                                          const std::vector<Observation>& sightings) {
  const auto started = Clock::now();
  ldst_CalibrationProgress progress{};
  progress.phase = ldst_CALIBRATION_PHASE_ESTIMATING;
  progress.sightings_collected = static_cast<std::uint32_t>(sightings.size());
  SendReply(
      spec.request_id,
      FinalReply{0, fmt::format("estimating over {} sightings", sightings.size()), "", "", {}, {}},
      &progress);
  Result<NetworkOutcome> outcome = EstimateNetworkRun(spec, sightings, Catalog(), config_.lds);
  const double took_ms = std::chrono::duration<double, std::milli>(Clock::now() - started).count();
  if (!outcome.ok()) {
    counters_.Increment("runs_failed");
    logger_->Warn("network_run_failed", {{"request_id", spec.request_id},
                                         {"status", StatusCodeName(outcome.status().code())},
                                         {"took_ms", took_ms}});
    ReplyError(spec.request_id, outcome.status());
    return;
  }
  std::vector<StoredCalibration> calibrations;
  std::vector<io::JsonValue> reports;
  for (const NetworkTrackerOutcome& t : outcome->trackers) {
    calibrations.push_back(NewCalibration(t.calibration, t.summary, t.report,
                                          t.summary.sightings_used, "network", spec.request_id));
    reports.push_back(t.report);
  }
  Result<std::vector<std::int64_t>> versions =
      MakeCurrentTogether(std::move(calibrations), reports);
  if (!versions.ok()) {
    counters_.Increment("runs_failed");
    ReplyError(spec.request_id, versions.status());
    return;
  }
  FinalReply reply{Code(StatusCode::kOk),
                   "",
                   "",
                   io::WriteJson(NetworkResultJson(*outcome, *versions), 0),
                   {},
                   {}};
  for (std::size_t i = 0; i < outcome->trackers.size(); ++i) {
    ldst_NetworkCalibrationResult r{};
    const Calibration& c = outcome->trackers[i].calibration;
    (void)bus::CopyToFixed(r.tracker_id, c.tracker_id, "tracker_id");
    (void)bus::CopyToFixed(r.calibration_id, c.calibration_id, "calibration_id");
    r.version = (*versions)[i];
    reply.calibrations.push_back(r);
  }
  for (const NetworkTargetEstimate& t : outcome->targets) reply.targets.push_back(TargetToIdl(t));
  counters_.Increment("runs_ok");
  if (!outcome->association.empty()) {
    const AssociationStats& last = outcome->association.back().stats;
    counters_.Increment("network_sightings_associated",
                        static_cast<std::uint64_t>(last.associated));
    counters_.Increment("network_sightings_clutter", static_cast<std::uint64_t>(last.clutter));
    logger_->Info("network_association",
                  {{"request_id", spec.request_id},
                   {"rounds", static_cast<double>(outcome->association.size())},
                   {"pairs_gated", static_cast<double>(last.pairs_gated)},
                   {"associated", static_cast<double>(last.associated)},
                   {"clutter", static_cast<double>(last.clutter)},
                   {"targets", static_cast<double>(last.targets)}});
  }
  for (const std::string& w : outcome->warnings)
    logger_->Warn("network_run_warning", {{"request_id", spec.request_id}, {"warning", w}});
  logger_->Info("network_run_done", {{"request_id", spec.request_id},
                                     {"trackers", static_cast<double>(outcome->trackers.size())},
                                     {"targets", static_cast<double>(outcome->targets.size())},
                                     {"sightings", static_cast<double>(sightings.size())},
                                     {"took_ms", took_ms}});
  ReplyFinal(spec.request_id, std::move(reply));
}

Result<std::vector<std::int64_t>> CalibrationService::MakeCurrentTogether(
    std::vector<StoredCalibration> all, const std::vector<io::JsonValue>& reports) {
  std::vector<std::int64_t> versions;
  for (std::size_t i = 0; i < all.size(); ++i) {
    StoredCalibration& c = all[i];
    Result<std::int64_t> version = store_.NextVersion(c.published.calibration.tracker_id);
    if (!version.ok()) {
      NoteStoreError(version.status());
      return version.status();
    }
    c.published.version = *version;
    if (c.published.created_ns == 0) c.published.created_ns = msg::NowNs();
    io::JsonValue report = reports[i];
    report.Set("version", *version);
    c.report_json = io::WriteJson(report, 0);
    versions.push_back(*version);
  }
  // Stored together first: either every tracker's new set is current (and survives a restart)
  // or none is; only then are they published.
  if (Status s = store_.AddCurrentCalibrations(all); !s.ok()) {
    NoteStoreError(s);
    return s;
  }
  for (const StoredCalibration& c : all) health_.SetCalibration(c.published);
  for (const StoredCalibration& c : all) {
    bus::Owned<ldst_CalibrationParameters> sample;
    Status s = msg::CalibrationToIdl(c.published, &sample);
    if (s.ok()) s = bus_->calibrations.Write(sample);
    if (!s.ok()) {
      // Stored as current: RepublishCurrent sends it at the next start.
      logger_->Error(
          "calibration_publish_failed",
          {{"tracker_id", c.published.calibration.tracker_id}, {"reason", s.ToString()}});
      return s;
    }
    counters_.Increment("calibrations_published");
  }
  return versions;
}

}  // namespace ldst::calibration
