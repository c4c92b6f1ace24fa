#include "model/parameters.hpp"

#include <cmath>

namespace ldst {
namespace {

constexpr std::array<std::string_view, kParamCount> kNames = {
    "psi_e_rad",      "psi_n_rad", "psi_u_rad",    "delta_heading_rad", "delta_pitch_rad",
    "delta_roll_rad", "alpha_rad", "beta_rad",     "gamma_rad",         "lever_x_m",
    "lever_y_m",      "lever_z_m", "range_bias_m", "range_scale"};

}  // namespace

std::string_view ParamName(Param p) { return kNames[static_cast<std::size_t>(Index(p))]; }

std::optional<Param> ParamFromName(std::string_view name) {
  for (int i = 0; i < kParamCount; ++i) {
    if (kNames[static_cast<std::size_t>(i)] == name) return static_cast<Param>(i);
  }
  return std::nullopt;
}

const std::array<Param, kParamCount>& AllParams() {
  static const std::array<Param, kParamCount> all = [] {
    std::array<Param, kParamCount> params{};
    for (int i = 0; i < kParamCount; ++i)
      params[static_cast<std::size_t>(i)] = static_cast<Param>(i);
    return params;
  }();
  return all;
}

bool IsAngle(Param p) { return Index(p) <= Index(Param::kGamma); }

ParamMask MaskOf(const std::vector<Param>& params) {
  ParamMask mask = 0;
  for (Param p : params) mask |= ParamMask{1} << Index(p);
  return mask;
}

std::vector<Param> ParamsOf(ParamMask mask) {
  std::vector<Param> params;
  for (Param p : AllParams()) {
    if (mask & (ParamMask{1} << Index(p))) params.push_back(p);
  }
  return params;
}

std::string_view AttitudeModelName(AttitudeModel model) {
  switch (model) {
    case AttitudeModel::kPaper:
      return "paper";
    case AttitudeModel::kTilt:
      return "tilt";
    case AttitudeModel::kEuler:
      return "euler";
  }
  return "unknown";
}

std::optional<AttitudeModel> AttitudeModelFromName(std::string_view name) {
  if (name == "paper") return AttitudeModel::kPaper;
  if (name == "tilt") return AttitudeModel::kTilt;
  if (name == "euler") return AttitudeModel::kEuler;
  return std::nullopt;
}

std::vector<Param> DefaultParams(AttitudeModel model) {
  switch (model) {
    case AttitudeModel::kPaper:
      return {Param::kPsiE, Param::kPsiU, Param::kAlpha};
    case AttitudeModel::kTilt:
      return {Param::kPsiE, Param::kPsiN, Param::kPsiU, Param::kAlpha, Param::kGamma};
    case AttitudeModel::kEuler:
      return {Param::kDeltaHeading, Param::kDeltaPitch, Param::kDeltaRoll, Param::kAlpha,
              Param::kGamma};
  }
  return {};
}

ParamVector DefaultPriorSigma() {
  ParamVector sigma;
  const double one_degree_rad = M_PI / 180.0;
  for (Param p : AllParams()) sigma(Index(p)) = IsAngle(p) ? one_degree_rad : 1.0;
  sigma(Index(Param::kRangeScale)) = 0.01;
  return sigma;
}

ParamMatrix UncalibratedCovariance(const UncalibratedPrior& prior) {
  ParamMatrix covariance = ParamMatrix::Zero();
  for (Param p : {Param::kPsiE, Param::kPsiN, Param::kPsiU})
    covariance(Index(p), Index(p)) = prior.attitude_sigma_rad * prior.attitude_sigma_rad;
  for (Param p : {Param::kAlpha, Param::kBeta, Param::kGamma})
    covariance(Index(p), Index(p)) = prior.installation_sigma_rad * prior.installation_sigma_rad;
  return covariance;
}

}  // namespace ldst
