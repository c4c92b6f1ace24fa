#pragma once
// Association of untagged sightings (targets of opportunity, docs/model.md section 12): which
// sightings of several trackers are of one target, when nobody tagged them (no target_id, no
// reference_id). Pure logic: no bus, no files.
//
// 1. Locate: each untagged sighting is located with its tracker's current calibration (values)
//    and two ECEF covariances: its sensor noise, and the calibration's share (Jacobian x
//    calibration covariance x Jacobian^T), fully correlated over that tracker's sightings.
// 2. Tracks within a tracker: epoch e = floor((stamp_s - t_0) / epoch_s), t_0 = the first
//    untagged sighting's stamp - epoch_s / 100 (epoch_s: the scan period; a tracker sights a
//    target at most once per epoch; a second sighting of it in one epoch starts a track). At each
//    epoch the tracker's live tracks (continued within max_gap_epochs) are predicted to each
//    sighting's stamp (straight-line least-squares fit of their sightings; a track without a
//    velocity yet gets speed_sigma_mps per axis of motion allowance) and matched to that epoch's
//    sightings by a linear assignment (assignment.hpp) over the pairs inside link_gate_chi2 (sensor
//    noise only: the calibration bias is common to one tracker's sightings); an unmatched sighting
//    starts a track.
// 3. Tracks across trackers (sequential 2-D assignment, a greedy equivalent of S-D assignment):
//    the first tracker's tracks (trackers in tracker_id order) seed the clusters; each further
//    tracker's tracks are matched to all clusters so far by one linear assignment; an unmatched
//    track seeds a cluster of its own. A track-cluster cost is the mean over the cluster's
//    tracks of the pair's chi2 divided by its gate; the pair is forbidden unless every member
//    pair is inside its gate. A pair of tracks is a candidate when their time spans come within
//    epoch_s of each other; its chi2 compares the two fits at the middle of the common span:
//    position (3 degrees of freedom, gate pair_gate_chi2_3; covariance: both fits' noise, both
//    trackers' calibration share) and, when both tracks have a velocity, velocity too (6, gate
//    pair_gate_chi2_6). Pairing two tracks is worth it when chi2/gate < 1 (each side's price of
//    staying unmatched is 0.5).
// 4. A cluster whose tracks come from two or more trackers is a target (target_id = prefix +
//    number, numbered in the order of their first sighting); its sightings are associated. A
//    cluster of one tracker's track is clutter: its sightings are left out. A target is
//    constant-velocity when its longest track's fitted velocity has chi2 (against zero, noise
//    covariance) above moving_chi2.
// A squared-distance cost summed over an assignment does not change when every sighting of one
// tracker is shifted by the same vector (sum_i |p_i + b - q_pi(i)|^2 differs from the unshifted
// sum by a term independent of the permutation pi), so a common calibration bias larger than
// the targets' spacing moves the gate, not the choice (for the pairs inside the gates).

#include <map>
#include <set>
#include <string>
#include <vector>

#include "model/observation.hpp"
#include "model/parameters.hpp"

namespace ldst {

struct AssociationOptions {
  double epoch_s = 4.0;    ///< scan length: a tracker sights one target at most once per epoch
  int max_gap_epochs = 2;  ///< a track not continued for this many epochs is closed
  double link_gate_chi2 = 21.11;     ///< within a tracker, 3 degrees of freedom (1e-4)
  double pair_gate_chi2_3 = 21.11;   ///< across trackers, position (3 dof, 1e-4)
  double pair_gate_chi2_6 = 27.86;   ///< across trackers, position and velocity (6 dof, 1e-4)
  double speed_sigma_mps = 5.0;      ///< per axis: the motion a track without a velocity may have
  double manoeuvre_sigma_mps = 0.5;  ///< per axis: velocity change a fitted track may have
  double moving_chi2 = 16.27;        ///< velocity chi2 (3 dof, 1e-3) above which a target moves
  std::string id_prefix = "assoc-";  ///< target_id = prefix + 3-digit number
  /// Gates before the first network solve: a tracker without a calibration is taken as
  /// uncalibrated (values 0, UncalibratedCovariance of this).
  UncalibratedPrior uncalibrated;

  /// false with a message naming the bad option.
  bool IsValid(std::string* error) const;
};

/// A tracker's calibration as the associator uses it: the values sightings are located with and
/// the covariance their gates carry (for a network solution: its held directions removed, since
/// they move every tracker's sightings alike).
struct AssociationCalibration {
  ParamVector values = ParamVector::Zero();
  ParamMatrix covariance = ParamMatrix::Zero();
};

/// What one association did (per run; the "report per run" of issue 24).
struct AssociationStats {
  int untagged = 0;         ///< sightings with no target_id and no reference_id
  int invalid = 0;          ///< of those, not locatable (ValidateObservation failed): left out
  int tracks = 0;           ///< within-tracker tracks
  int candidate_pairs = 0;  ///< cross-tracker track pairs close enough in time
  int pairs_gated = 0;      ///< of those, inside the gate
  int targets = 0;          ///< associated targets (two or more trackers)
  int moving_targets = 0;   ///< of those, constant-velocity
  int associated = 0;       ///< sightings given a target
  int clutter = 0;          ///< sightings left out: no other tracker sees their track
  std::string ToString() const;
};

struct AssociationResult {
  /// Per input sighting: the target it was associated with; empty for a tagged sighting, a
  /// clutter one or an invalid one.
  std::vector<std::string> target_of;
  std::set<std::string> constant_velocity_targets;
  AssociationStats stats;
};

/// Whether a sighting is untagged (no reference_id, no or an empty target_id).
bool IsUntagged(const Observation& o);

/// Associates the untagged sightings among `sightings` (the others are passed over) with the
/// trackers' calibrations (a tracker not in the map: uncalibrated). Options must be valid
/// (asserted by the caller through IsValid).
AssociationResult AssociateSightings(
    const std::vector<Observation>& sightings,
    const std::map<std::string, AssociationCalibration>& by_tracker,
    const AssociationOptions& options);

}  // namespace ldst
