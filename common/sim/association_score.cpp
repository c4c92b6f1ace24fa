#include "sim/association_score.hpp"

#include <map>
#include <set>

namespace ldst::sim {
namespace {

bool IsClutter(const TruthRow& t) { return t.target_id.rfind("clutter-", 0) == 0; }

}  // namespace

AssociationScore& AssociationScore::operator+=(const AssociationScore& o) {
  target_sightings += o.target_sightings;
  clutter_sightings += o.clutter_sightings;
  associated += o.associated;
  correct += o.correct;
  clutter_rejected += o.clutter_rejected;
  split_targets += o.split_targets;
  return *this;
}

AssociationScore ScoreAssociation(const SimulatedRun& run,
                                  const std::vector<std::string>& target_of) {
  AssociationScore score;
  std::map<std::string, std::map<std::string, int>> truths_of;  // target -> truth -> count
  std::map<std::string, std::set<std::string>> targets_of_truth;
  for (std::size_t i = 0; i < run.observations.size() && i < target_of.size(); ++i) {
    const Observation& o = run.observations[i];
    if (o.reference_id || (o.target_id && !o.target_id->empty())) continue;
    const TruthRow& t = run.truth[i];
    const bool clutter = IsClutter(t);
    ++(clutter ? score.clutter_sightings : score.target_sightings);
    if (target_of[i].empty()) {
      if (clutter) ++score.clutter_rejected;
      continue;
    }
    ++score.associated;
    ++truths_of[target_of[i]][t.target_id];
    if (!clutter) targets_of_truth[t.target_id].insert(target_of[i]);
  }
  for (const auto& [target, truths] : truths_of) {
    std::string majority;
    int most = 0;
    for (const auto& [truth, count] : truths)
      if (count > most) most = count, majority = truth;
    if (majority.rfind("clutter-", 0) != 0) score.correct += most;
  }
  for (const auto& [truth, targets] : targets_of_truth)
    if (targets.size() > 1) ++score.split_targets;
  return score;
}

}  // namespace ldst::sim
