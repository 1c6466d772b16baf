#pragma once
// Parsing LLM answers into plans. Two grammars:
//  * SayNav text: lines starting with "-" (also "*", "•", "1." …) split on ';' into action,
//  argument
//    and an optional comment: "- navigate; (3.4, 2.6); Go to table" / "- look; (apple, bowl)".
//    Lines starting with "If" and any other prose are skipped; code fences are ignored.
//  * JSON: {"plan": [{"action": "navigate", "target": [x, y], "comment": …},
//                    {"action": "look", "objects": ["bottle"]}]} or the bare array; also inside a
//    ```json fence or surrounded by prose.
// Nothing here throws on model output: problems come back as warnings or an error message.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "g2n/planning/plan.hpp"

namespace g2n::planning {

struct PlanParseResult {
  Plan plan;
  std::vector<std::string> warnings;  // skipped steps, with the line number and why
  std::string error;                  // set when no usable step was found
  bool ok() const { return error.empty() && !plan.steps.empty(); }
};

// Picks the grammar: JSON when the text holds a JSON object/array with a plan, SayNav otherwise.
PlanParseResult parsePlan(std::string_view text);
PlanParseResult parseSayNavPlan(std::string_view text);
PlanParseResult parseJsonPlan(std::string_view text);

// "(3.4, 2.6)", "[3.4,2.6]", "x=3.4, y=2.6", "3,4 ; 2" is rejected (ambiguous); unicode minus and
// full-width brackets are accepted. nullopt when the text does not hold exactly two finite numbers.
std::optional<Vec2> parsePoint(std::string_view text);

}  // namespace g2n::planning
