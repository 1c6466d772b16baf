#pragma once
// A search plan: the SayNav action list (shared/reference/saynav_sayplan.md §1).
//
//   - navigate; (3.4, 2.6); Go to dining_table_1
//   - look; (bottle); Look for the bottle near dining_table_1 and chair_3

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "g2n/core/transform.hpp"

namespace g2n::planning {

enum class PlanAction { kNavigate, kLook };
std::string_view toString(PlanAction a);  // "navigate" | "look"

struct PlanStep {
  PlanAction action = PlanAction::kNavigate;
  // navigate: the 2D goal (world x, y). When the plan named an object instead of coordinates,
  // `target` is empty and `target_name` holds the name (resolved against the graph by the caller).
  std::optional<Vec2> target;
  std::string target_name;
  // look: what to look for / at ("bottle", "chair_3").
  std::vector<std::string> objects;
  std::string comment;
};

struct Plan {
  std::vector<PlanStep> steps;
  bool empty() const { return steps.empty(); }
};

// SayNav text form, one "- action; (args); comment" line per step (2 decimals).
std::string formatSayNav(const Plan& plan);

}  // namespace g2n::planning
