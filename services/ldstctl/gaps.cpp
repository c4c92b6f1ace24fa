// ldstctl gaps list: the gaps in the gateway's stored positions (ListPositionGaps).
#include "command.hpp"

namespace ldst::ctl {

void AddGapCommands(Commands& commands) {
  CLI::App* group =
      commands.Group("gaps", "gaps in the stored positions (published, never stored): list");
  AddTrackerListVerb<v1::ListPositionGapsRequest, v1::ListPositionGapsResponse>(
      commands, group, "list the gaps in a tracker's stored positions, oldest first",
      "Lists the gaps in the stored positions of a tracker (or of every tracker), oldest first:\n"
      "positions positioning published that the gateway never stored (it was down longer than\n"
      "the site's replay window, or its store queue overflowed).",
      &Stub::ListPositionGaps, [](const auto& r) -> const auto& { return r.position_gaps(); },
      PositionGapCells);
}

}  // namespace ldst::ctl
