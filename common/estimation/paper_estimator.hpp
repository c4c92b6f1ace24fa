#pragma once
// The paper's estimator (Cheng et al. 2015, eq. 24-29), from the physics rather than its
// printed rows (docs/model.md sections 4.1 and 5).
//
// Unknowns x = [dphi, dH_gamma, alpha] (rad): the pitch (tilt about east) error, the combined
// heading error of the beam, and the installation tip. In this library's parameters
// (parameters.hpp): psi_e = dphi, psi_u = -dH_gamma, alpha = alpha; psi_n and gamma are held at
// zero (gamma is inseparable from the heading error near level, so dH_gamma carries both).
//
// Each reference sighting i gives Z_i = C_i x, where Z_i (m, observer ENU) is the uncorrected
// position of the reference minus its survey position (the paper's C_e^t * dX_R) and C_i is the
// first-order response of that residual to x at the sighting's readings. Two or more sightings
// at headings whose cosines differ are stacked and solved by least squares,
// x = (C^T C)^-1 C^T Z (eq. 27 with its transpose restored). The estimate is linear, so it is
// exact to second order in the errors.

#include <vector>

#include <Eigen/Core>

#include "estimation/sighting.hpp"
#include "estimation/summary.hpp"

namespace ldst {

/// The paper's observation matrix C_i (3x3, m/rad) of one sighting: columns d Z / d(dphi),
/// d Z / d(dH_gamma), d Z / d(alpha).
Eigen::Matrix3d PaperObservationMatrix(const Observation& observation);

/// Stacked least squares over the sightings. Fewer than two sightings, or a stack whose
/// observability rank (observability.hpp: singular values >= 10 of the whitened Jacobian, in
/// units of a 1 deg prior) is below 3, e.g. all on one heading, give FailedPrecondition with
/// the observability report filled in.
EstimationSummary EstimatePaper(const std::vector<ReferenceSighting>& sightings);

/// The paper's compensation (eq. 24, 29): the uncorrected target ECEF minus the predicted
/// deviation C_e^n * C_T * x. x = [dphi, dH_gamma, alpha] (rad).
Eigen::Vector3d PaperCompensatedEcef(const Observation& observation,
                                     const Eigen::Vector3d& paper_estimate_rad);

/// x = [dphi, dH_gamma, alpha] = [psi_e, -psi_u + gamma, alpha] of any estimate or truth
/// (parameters.hpp mapping).
Eigen::Vector3d PaperUnknownsOf(const ParamVector& estimate);

}  // namespace ldst
