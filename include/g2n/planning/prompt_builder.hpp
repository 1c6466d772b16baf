#pragma once
// The SayNav search prompt from a scene graph: a system message with the rules and two examples,
// then "Room description / Goal / Robot position" as the user message. The room description is
// graph/scene_graph_text (per region object lines with 2D positions, doors, and — switchable —
// the relations section).

#include <string>
#include <vector>

#include "g2n/graph/scene_graph.hpp"
#include "g2n/graph/scene_graph_text.hpp"
#include "g2n/planning/heuristic_planner.hpp"
#include "g2n/planning/llm_client.hpp"

namespace g2n::planning {

struct PromptOptions {
  bool include_relations = true;       // the Relations section and the rule that uses it
  bool json_output = false;            // ask for the JSON plan variant instead of SayNav lines
  bool include_small_objects = false;  // SayNav lists large objects (small ones are targets)
  bool mention_inspected = true;       // list already inspected objects so they are not revisited
};

// The system prompt (rules + few-shot examples) for these options.
std::string searchSystemPrompt(const PromptOptions& options);
// "Room description\n…\n\nGoal: Find a bottle\nRobot position: (1.00, 2.00)\n…"
std::string searchUserPrompt(const SceneGraph& graph, const SearchState& state,
                             const PromptOptions& options);
std::vector<ChatMessage> buildSearchPrompt(const SceneGraph& graph, const SearchState& state,
                                           const PromptOptions& options);
// The follow-up after an answer that could not be parsed.
std::string reaskMessage(const std::string& parse_error, const PromptOptions& options);

}  // namespace g2n::planning
