// The plan file (`imhap plan --plan-out`, docs/planner.md): the path, the stretches and why each
// motion was chosen, the motions in order with their parameters, frames and places, and the
// collision check. Human-readable JSON; deterministic (no timings).
#pragma once

#include <string>

#include "imhap/plan/planner.h"

namespace imhap {

// `scene_source` names the scene file in the output.
std::string PlanToJson(const Plan& plan, const std::string& scene_source);

}  // namespace imhap
