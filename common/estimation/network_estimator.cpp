#include "estimation/network_estimator.hpp"

#include <cmath>

namespace ldst {

bool NetworkOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* text) {
    if (error) *error = text;
    return false;
  };
  if (!(loss_scale > 0.0) || !std::isfinite(loss_scale)) return fail("loss_scale must be > 0");
  if (!(outlier_chi2 > 0.0)) return fail("outlier_chi2 must be > 0");
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (!(step_tolerance > 0.0)) return fail("step_tolerance must be > 0");
  if (!(determined_threshold > 0.0)) return fail("determined_threshold must be > 0");
  if (!(initial_lambda >= 0.0)) return fail("initial_lambda must be >= 0");
  return true;
}

std::string NetworkObservability::ToString() const { return "network observability: none"; }

std::string NetworkSolution::Report() const { return status.ToString() + "\n"; }

NetworkSolution EstimateNetwork(const NetworkProblem& /*problem*/, const NetworkOptions& options) {
  NetworkSolution solution;
  std::string error;
  if (!options.IsValid(&error))
    solution.status = InvalidArgument("network options: " + error);
  else
    solution.status = FailedPrecondition("the network estimator is not implemented yet");
  solution.message = solution.status.message();
  return solution;
}

}  // namespace ldst
