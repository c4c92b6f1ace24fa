#pragma once
// Internal to the gateway: what a CalibrationReply does to its run's row (PROGRESS: counts and
// COLLECTING / RUNNING; FINAL: SUCCEEDED with the result, or FAILED with the error).

#include "bus/topics.hpp"
#include "gateway/store.hpp"

namespace ldst::gateway {

/// Applies `reply` to `row` (a terminal run is left alone); true when something changed.
bool ApplyReply(const ldst_CalibrationReply& reply, RunRow* row);

}  // namespace ldst::gateway
