#pragma once
// What `ldstctl runs create` and `ldstctl network-runs create` share: the model and params
// flags' parsing, and which sightings a run uses (--collect N [--collect-timeout D] or
// --window-start T --window-end T).

#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "base/result.hpp"
#include "command.hpp"
#include "ldst/v1/ldst.pb.h"

namespace ldst::ctl {

struct SightingFlags {
  long long collect = 0;
  std::string collect_timeout, window_start, window_end;
};

/// --model: "" or "unspecified" (the server's default), paper, tilt, euler.
Result<v1::AttitudeModel> ModelFromName(const std::string& text);
/// --params "a,b,+c" -> {"a", "b", "+c"}; "" -> {}.
std::vector<std::string> SplitParams(const std::string& text);
/// Adds --collect (described by `collect_help`), --collect-timeout, --window-start/-end.
void AddSightingFlags(CLI::App* verb, SightingFlags* f, const std::string& collect_help);
/// Which sightings the run uses: sets exactly one of *collect_out (--collect) or *window_out
/// (--window-start/--window-end); InvalidArgument naming the flags otherwise.
Status ReadSightings(const Session& s, const SightingFlags& f,
                     std::optional<v1::CollectSightings>* collect_out,
                     std::optional<v1::TimeWindow>* window_out);

/// Sets a run's model, params and sightings from the shared flags: RunMessage is
/// v1::CalibrationRun or v1::NetworkCalibrationRun (both have model, params and the
/// collect/window oneof).
template <typename RunMessage>
Status FillRunSpec(const Session& s, const std::string& model_name, const std::string& params,
                   const SightingFlags& sightings, RunMessage* run) {
  Result<v1::AttitudeModel> model = ModelFromName(model_name);
  if (!model.ok()) return model.status();
  run->set_model(*model);
  for (const std::string& p : SplitParams(params)) run->add_params(p);
  std::optional<v1::CollectSightings> collect;
  std::optional<v1::TimeWindow> window;
  if (Status st = ReadSightings(s, sightings, &collect, &window); !st.ok()) return st;
  if (collect)
    *run->mutable_collect() = *collect;
  else
    *run->mutable_window() = *window;
  return Status::Ok();
}

}  // namespace ldst::ctl
