// ldstctl network-runs create|get|list: network calibration runs (networkCalibrationRuns/{run},
// several trackers calibrated together from common targets).
#include <chrono>
#include <thread>

#include "command.hpp"
#include "interrupt.hpp"
#include "run_flags.hpp"

namespace ldst::ctl {
namespace {

struct NetworkCreateFlags {
  std::vector<std::string> trackers;
  std::string model, params;
  SightingFlags sightings;
  bool wait = false;
};

bool IsTerminal(const v1::NetworkCalibrationRun& run) {
  return run.state() == v1::CalibrationRun::SUCCEEDED || run.state() == v1::CalibrationRun::FAILED;
}

std::string NetworkRunName(const std::string& text) {
  constexpr std::string_view kPrefix = "networkCalibrationRuns/";
  return text.rfind(kPrefix, 0) == 0 ? text : std::string(kPrefix) + text;
}

// Prints the run; FAILED becomes "ERROR <CODE>: message" and its exit code.
int FinishNetworkRun(Session& s, const v1::NetworkCalibrationRun& run) {
  PrintOne(s, run, NetworkRunCells, RenderNetworkRunDetail);
  if (run.state() != v1::CalibrationRun::FAILED) return kExitOk;
  const int code =
      run.error_code() == 0 ? static_cast<int>(grpc::StatusCode::UNKNOWN) : run.error_code();
  return ReportGrpcError(
      s.env.err, code,
      run.error_message().empty() ? "network calibration run failed" : run.error_message());
}

// Polls GetNetworkCalibrationRun every 500 ms until a terminal state (or --stream-deadline).
int WaitForNetworkRun(Session& s, v1::NetworkCalibrationRun* run) {
  const bool bounded = s.stream_deadline.has_value();
  const auto give_up = std::chrono::steady_clock::now() + s.stream_deadline.value_or(Nanos(0));
  const std::string name = run->name();
  while (!IsTerminal(*run)) {
    if (Interrupted()) return kExitInterrupted;
    if (bounded && std::chrono::steady_clock::now() > give_up)
      return ReportGrpcError(
          s.env.err, static_cast<int>(grpc::StatusCode::DEADLINE_EXCEEDED),
          "run " + name + " still " + v1::CalibrationRun::State_Name(run->state()));
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    v1::GetNetworkCalibrationRunRequest request;
    request.set_name(name);
    if (int code = Call(s, &Stub::GetNetworkCalibrationRun, request, run); code != kExitOk)
      return code;
  }
  return kExitOk;
}

Result<v1::CreateNetworkCalibrationRunRequest> CreateRequest(const Session& s,
                                                             const NetworkCreateFlags& f) {
  if (f.trackers.empty()) return InvalidArgument("give --tracker once per tracker");
  v1::CreateNetworkCalibrationRunRequest request;
  v1::NetworkCalibrationRun& run = *request.mutable_network_calibration_run();
  for (const std::string& t : f.trackers) run.add_trackers(TrackerName(t));
  if (Status st = FillRunSpec(s, f.model, f.params, f.sightings, &run); !st.ok()) return st;
  return request;
}

int NetworkRunsCreate(Session& s, const NetworkCreateFlags& f) {
  Result<v1::CreateNetworkCalibrationRunRequest> request = CreateRequest(s, f);
  if (!request.ok()) return UsageError(s, request.status());
  v1::NetworkCalibrationRun run;
  if (int code = Call(s, &Stub::CreateNetworkCalibrationRun, *request, &run); code != kExitOk)
    return code;
  if (f.wait) {
    if (int code = WaitForNetworkRun(s, &run); code != kExitOk) return code;
  }
  return FinishNetworkRun(s, run);
}

void AddCreate(Commands& commands, CLI::App* group) {
  auto f = std::make_shared<NetworkCreateFlags>();
  CLI::App* create = commands.Verb(
      group, "create", "start a network calibration run (--wait: until it ends)",
      "Starts a network calibration run: the listed trackers (--tracker, once each) are\n"
      "calibrated together from the common targets they sighted (LDS tag tgt=ID), with any\n"
      "surveyed reference points. The next N common-target sightings of every tracker\n"
      "(--collect N) or those stored in a time window (--window-start/--window-end).\n"
      "On success every tracker has one new current calibration (all or none). With --wait,\n"
      "polls until the run ends and prints it (per tracker and the targets); a FAILED run\n"
      "exits with its error code.",
      [f](Session& s) { return NetworkRunsCreate(s, *f); });
  create->add_option("--tracker", f->trackers, "tracker id or name; repeat for each (required)");
  create->add_option("--model", f->model,
                     "attitude-error model: paper, tilt or euler (default: the server's, tilt)");
  create->add_option("--params", f->params,
                     "parameter set: a list (psi_e_rad,alpha_rad) or +/- changes (+range_bias_m)");
  AddSightingFlags(create, &f->sightings,
                   "collect this many new common-target sightings from every tracker (>= 1)");
  create->add_flag("--wait", f->wait, "wait for the run to finish");
  create->footer(
      "example:\n  ldstctl network-runs create --tracker A --tracker B --tracker C --collect 60 "
      "--model tilt --wait");
}

}  // namespace

void AddNetworkRunCommands(Commands& commands) {
  CLI::App* group = commands.Group(
      "network-runs", "network calibration runs (several trackers): create, get, list");
  AddCreate(commands, group);

  auto run = std::make_shared<std::string>();
  commands
      .Verb(group, "get", "show a network calibration run",
            "Shows one network calibration run: per tracker its new calibration, the targets\n"
            "and the network report.",
            [run](Session& s) {
              return GetAndPrint<v1::GetNetworkCalibrationRunRequest, v1::NetworkCalibrationRun>(
                  s, NetworkRunName(*run), &Stub::GetNetworkCalibrationRun, NetworkRunCells,
                  RenderNetworkRunDetail);
            })
      ->add_option("RUN", *run, "run name (networkCalibrationRuns/R) or its id")
      ->required();

  auto paging = std::make_shared<Paging>();
  CLI::App* list =
      commands.Verb(group, "list", "list network calibration runs",
                    "Lists network calibration runs, newest first.", [paging](Session& s) {
                      v1::ListNetworkCalibrationRunsRequest request;
                      return ListAndPrint<v1::ListNetworkCalibrationRunsResponse>(
                          s, request, *paging, &Stub::ListNetworkCalibrationRuns,
                          [](const auto& r) -> const auto& { return r.network_calibration_runs(); },
                          NetworkRunCells);
                    });
  AddPagingFlags(*list, paging.get());
}

}  // namespace ldst::ctl
