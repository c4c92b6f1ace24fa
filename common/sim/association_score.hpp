#pragma once
// How right an association of simulated untagged sightings is (docs/model.md section 12.5),
// from the simulator's truth: which target (or clutter) each sighting really was of.

#include <string>
#include <vector>

#include "sim/simulator.hpp"

namespace ldst::sim {

struct AssociationScore {
  int target_sightings = 0;   ///< untagged sightings of real targets (truth), not clutter
  int clutter_sightings = 0;  ///< untagged clutter sightings (truth target_id "clutter-N")
  int associated = 0;         ///< sightings given a target
  /// Associated sightings whose true target is the one most of their target's sightings are
  /// of (and not clutter): right.
  int correct = 0;
  int clutter_rejected = 0;  ///< clutter sightings left out
  int split_targets = 0;     ///< true targets whose sightings went to more than one target
  /// correct / associated (1 when nothing was associated).
  double Precision() const { return associated > 0 ? double(correct) / associated : 1.0; }
  /// correct / target_sightings: the share of real targets' sightings rightly associated.
  double Recall() const { return target_sightings > 0 ? double(correct) / target_sightings : 1.0; }
  double ClutterRejection() const {
    return clutter_sightings > 0 ? double(clutter_rejected) / clutter_sightings : 1.0;
  }
  AssociationScore& operator+=(const AssociationScore& o);
};

/// Scores target_of (per observation of `run`: the associated target, empty for none) against
/// run.truth. Tagged sightings (reference_id or target_id set) are passed over.
AssociationScore ScoreAssociation(const SimulatedRun& run,
                                  const std::vector<std::string>& target_of);

}  // namespace ldst::sim
