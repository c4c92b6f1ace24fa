// ldstctl runs create|get|list|watch: calibration runs, their progress bar and final state.
#include <thread>

#include <google/protobuf/util/time_util.h>

#include "command.hpp"
#include "interrupt.hpp"
#include "options.hpp"
#include "progress.hpp"
#include "run_flags.hpp"

namespace ldst::ctl {
namespace {

using google::protobuf::util::TimeUtil;

struct CreateFlags {
  std::string tracker, model, params;
  SightingFlags sightings;
  bool wait = false, quiet = false;
};

struct RunFlags {
  std::string run, tracker = "";
  bool quiet = false;
};

bool IsTerminal(const v1::CalibrationRun& run) {
  return run.state() == v1::CalibrationRun::SUCCEEDED || run.state() == v1::CalibrationRun::FAILED;
}

// Prints the final run; FAILED becomes "ERROR <CODE>: message" and its exit code.
int FinishRun(Session& s, const v1::CalibrationRun& run) {
  PrintOne(s, run, CalibrationRunCells, RenderCalibrationRunDetail);
  if (run.state() == v1::CalibrationRun::FAILED) {
    const int code =
        run.error_code() == 0 ? static_cast<int>(grpc::StatusCode::UNKNOWN) : run.error_code();
    return ReportGrpcError(
        s.env.err, code,
        run.error_message().empty() ? "calibration run failed" : run.error_message());
  }
  return kExitOk;
}

// Polls GetCalibrationRun until a terminal state (for a server without Watch).
int PollRun(Session& s, const std::string& name, ProgressBar* bar, v1::CalibrationRun* run) {
  const bool bounded = s.stream_deadline.has_value();
  const auto give_up = std::chrono::steady_clock::now() + s.stream_deadline.value_or(Nanos(0));
  for (;;) {
    v1::GetCalibrationRunRequest request;
    request.set_name(name);
    if (int code = Call(s, &Stub::GetCalibrationRun, request, run); code != kExitOk) return code;
    if (bar) bar->Update(*run);
    if (IsTerminal(*run)) return kExitOk;
    if (Interrupted()) return kExitInterrupted;
    if (bounded && std::chrono::steady_clock::now() > give_up)
      return ReportGrpcError(
          s.env.err, static_cast<int>(grpc::StatusCode::DEADLINE_EXCEEDED),
          "run " + name + " still " + v1::CalibrationRun::State_Name(run->state()));
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
}

// Watches a run to its terminal state, drawing the progress bar; returns an exit code and the
// final run in *run.
int WaitForRun(Session& s, const std::string& name, bool quiet, v1::CalibrationRun* run) {
  std::unique_ptr<ProgressBar> bar;
  if (!quiet) bar = std::make_unique<ProgressBar>(s.env.err, s.env.err_is_terminal);
  grpc::ClientContext context;
  PrepareCall(context, s, s.stream_deadline);
  CancelOnInterrupt cancel_on_interrupt(context);
  v1::WatchCalibrationRunRequest request;
  request.set_name(name);
  std::unique_ptr<grpc::ClientReader<v1::CalibrationRun>> reader =
      s.stub->WatchCalibrationRun(&context, request);
  bool terminal = false;
  v1::CalibrationRun update;
  while (reader->Read(&update)) {
    *run = update;
    if (bar) bar->Update(update);
    if (IsTerminal(update)) {
      terminal = true;
      context.TryCancel();  // the server ends the stream anyway; do not wait for it
      break;
    }
  }
  const grpc::Status status = reader->Finish();
  if (Interrupted()) return kExitInterrupted;
  if (terminal) return kExitOk;
  if (status.error_code() == grpc::StatusCode::UNIMPLEMENTED)
    return PollRun(s, name, bar.get(), run);
  if (!status.ok()) return ReportGrpcError(s.env.err, status);
  // The stream ended without a terminal state: ask once more.
  return PollRun(s, name, bar.get(), run);
}

// The CreateCalibrationRun request the flags describe.
Result<v1::CreateCalibrationRunRequest> CreateRequest(const Session& s, const CreateFlags& f) {
  if (!s.Given("--tracker")) return InvalidArgument("missing flag --tracker");
  v1::CreateCalibrationRunRequest request;
  request.set_parent(TrackerName(f.tracker));
  v1::CalibrationRun& run = *request.mutable_calibration_run();
  if (Status st = FillRunSpec(s, f.model, f.params, f.sightings, &run); !st.ok()) return st;
  return request;
}

int RunsCreate(Session& s, const CreateFlags& f) {
  Result<v1::CreateCalibrationRunRequest> request = CreateRequest(s, f);
  if (!request.ok()) return UsageError(s, request.status());
  v1::CalibrationRun created;
  if (int code = Call(s, &Stub::CreateCalibrationRun, *request, &created); code != kExitOk)
    return code;
  if (!f.wait || IsTerminal(created)) return FinishRun(s, created);
  v1::CalibrationRun final_run = created;
  if (int code = WaitForRun(s, created.name(), f.quiet, &final_run); code != kExitOk) return code;
  return FinishRun(s, final_run);
}

int RunsGet(Session& s, const RunFlags& f) {
  Result<std::string> name = ChildName(f.run, f.tracker, "calibrationRuns");
  if (!name.ok()) return UsageError(s, name.status());
  return GetAndPrint<v1::GetCalibrationRunRequest, v1::CalibrationRun>(
      s, *name, &Stub::GetCalibrationRun, CalibrationRunCells, RenderCalibrationRunDetail);
}

int RunsWatch(Session& s, const RunFlags& f) {
  Result<std::string> name = ChildName(f.run, f.tracker, "calibrationRuns");
  if (!name.ok()) return UsageError(s, name.status());
  v1::CalibrationRun run;
  if (int code = WaitForRun(s, *name, f.quiet, &run); code != kExitOk) return code;
  return FinishRun(s, run);
}

void AddCreate(Commands& commands, CLI::App* group) {
  auto f = std::make_shared<CreateFlags>();
  CLI::App* create = commands.Verb(
      group, "create", "start a calibration run (--wait: until it ends)",
      "Starts a calibration run on a tracker's reference sightings: the next N sightings\n"
      "(--collect N) or those stored in a time window (--window-start/--window-end).\n"
      "With --wait, waits for the result with a progress bar on stderr and prints the\n"
      "final run; a FAILED run exits with its error code.",
      [f](Session& s) { return RunsCreate(s, *f); });
  create->add_option("--tracker", f->tracker, "tracker id or name (required)");
  create->add_option("--model", f->model,
                     "attitude-error model: paper, tilt or euler (default: the server's, tilt)");
  create->add_option("--params", f->params,
                     "parameter set: a list (psi_e_rad,alpha_rad) or +/- changes (+range_bias_m)");
  AddSightingFlags(create, &f->sightings, "collect this many new reference sightings (>= 2)");
  create->add_flag("--wait", f->wait, "wait for the run to finish (progress on stderr)");
  create->add_flag("--quiet", f->quiet, "no progress bar");
  create->footer(
      "example:\n  ldstctl runs create --tracker tracker-1 --model paper --collect 40 --wait");
}

// RUN and --tracker (get, watch).
void AddRunFlags(CLI::App* verb, RunFlags* f) {
  verb->add_option("RUN", f->run,
                   "run name (trackers/T/calibrationRuns/R), or its id with --tracker")
      ->required();
  verb->add_option("--tracker", f->tracker, "tracker id, when RUN is a bare id");
}

}  // namespace

void AddRunCommands(Commands& commands) {
  CLI::App* group = commands.Group("runs", "calibration runs: create, get, list, watch");
  AddCreate(commands, group);

  auto get = std::make_shared<RunFlags>();
  AddRunFlags(commands.Verb(group, "get", "show a calibration run", "Shows one calibration run.",
                            [get](Session& s) { return RunsGet(s, *get); }),
              get.get());

  AddTrackerListVerb<v1::ListCalibrationRunsRequest, v1::ListCalibrationRunsResponse>(
      commands, group, "list calibration runs",
      "Lists calibration runs of a tracker (or of every tracker).", &Stub::ListCalibrationRuns,
      [](const auto& r) -> const auto& { return r.calibration_runs(); }, CalibrationRunCells);

  auto watch = std::make_shared<RunFlags>();
  CLI::App* watch_verb =
      commands.Verb(group, "watch", "follow a calibration run to its end",
                    "Follows a calibration run to its end (progress on stderr), then prints it;\n"
                    "a FAILED run exits with its error code.",
                    [watch](Session& s) { return RunsWatch(s, *watch); });
  AddRunFlags(watch_verb, watch.get());
  watch_verb->add_flag("--quiet", watch->quiet, "no progress bar");
}

}  // namespace ldst::ctl
