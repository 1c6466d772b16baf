#include "g2n/planning/prompt_builder.hpp"

#include <cstdio>

namespace g2n::planning {

namespace {
std::string pt(const Vec2& p) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "(%.2f, %.2f)", p.x(), p.y());
  return buf;
}
}  // namespace

std::string searchSystemPrompt(const PromptOptions& o) {
  std::string s =
      "Assume you are provided with a text-based description of a room in a house or an office "
      "with objects and their 2D coordinates (x, y) in metres";
  s += o.include_relations ? ", and with the spatial relations between the objects.\n" : ".\n";
  s += "Task: write a plan for a robot to find a small object. The robot can only do these "
       "actions:\n"
       "(navigate, (x, y)): move to the 2D coordinate (x, y)\n"
       "(look, objects): look around for the given objects at the current position\n"
       "Rules:\n"
       "1. Look for the objects around other objects (e.g. tables, chairs), not in the middle of "
       "the room.\n"
       "2. Visit first the places where the object is most likely to be, and prefer short paths.\n";
  if (o.include_relations) {
    s += "3. The Relations section says which objects are beside each other. From one stop the "
         "robot sees the objects beside the one it stands at, so visit a group of related objects "
         "only once.\n";
  }
  if (o.json_output) {
    s += "Answer with JSON only, parsable by a JSON parser, in this form:\n"
         "{\"plan\": [{\"action\": \"navigate\", \"target\": [x, y], \"comment\": \"...\"}, "
         "{\"action\": \"look\", \"objects\": [\"...\"], \"comment\": \"...\"}]}\n";
  } else {
    s += "Write the plan in a csv format: one action per line, each line starting with '-', no "
         "numbers at the start of lines, fields separated by ';': action; argument; comment.\n";
  }
  s += "\nExample 1\nRoom description\nRegion: kitchen (room 1)\nObjects:\n"
       "dining_table_1 (3.40, 2.60)\nrefrigerator_2 (0.50, 4.00)\nchair_3 (3.60, 1.90)\n";
  if (o.include_relations) s += "Relations:\nchair_3 beside dining_table_1\n";
  s += "\nGoal: Find a bottle\nRobot position: (1.00, 1.00)\n\nPlan:\n";
  if (o.json_output) {
    s += "{\"plan\": [{\"action\": \"navigate\", \"target\": [3.4, 2.6], \"comment\": \"Go to "
         "dining_table_1\"}, {\"action\": \"look\", \"objects\": [\"bottle\"], \"comment\": "
         "\"Look for the bottle on dining_table_1";
    s += o.include_relations
             ? " and beside chair_3\"}"
             : "\"}, {\"action\": \"navigate\", "
               "\"target\": [3.6, 1.9], \"comment\": \"Go to chair_3\"}, {\"action\": \"look\", "
               "\"objects\": [\"bottle\"], \"comment\": \"Look for the bottle near chair_3\"}";
    s += ", {\"action\": \"navigate\", \"target\": [0.5, 4.0], \"comment\": \"Go to "
         "refrigerator_2\"}, {\"action\": \"look\", \"objects\": [\"bottle\"], \"comment\": "
         "\"Look for the bottle near refrigerator_2\"}]}\n";
  } else {
    s += "- navigate; (3.40, 2.60); Go to dining_table_1\n";
    if (o.include_relations) {
      s += "- look; (bottle); Look for the bottle on dining_table_1 and beside chair_3\n";
    } else {
      s += "- look; (bottle); Look for the bottle on dining_table_1\n"
           "- navigate; (3.60, 1.90); Go to chair_3\n"
           "- look; (bottle); Look for the bottle near chair_3\n";
    }
    s += "- navigate; (0.50, 4.00); Go to refrigerator_2\n"
         "- look; (bottle); Look for the bottle near refrigerator_2\n";
  }
  s += "\nExample 2\nRoom description\nRegion: bedroom (room 2)\nObjects:\nbed_1 (2.00, 3.00)\n"
       "couch_2 (5.00, 1.00)\n\nGoal: Find a backpack\nRobot position: (4.00, 1.00)\n\nPlan:\n";
  if (o.json_output) {
    s += "{\"plan\": [{\"action\": \"navigate\", \"target\": [5.0, 1.0], \"comment\": \"Go to "
         "couch_2\"}, {\"action\": \"look\", \"objects\": [\"backpack\"]}, {\"action\": "
         "\"navigate\", \"target\": [2.0, 3.0], \"comment\": \"Go to bed_1\"}, {\"action\": "
         "\"look\", \"objects\": [\"backpack\"]}]}\n";
  } else {
    s += "- navigate; (5.00, 1.00); Go to couch_2\n- look; (backpack); Look for the backpack on "
         "couch_2\n- navigate; (2.00, 3.00); Go to bed_1\n- look; (backpack); Look for the "
         "backpack on bed_1\n";
  }
  return s;
}

std::string searchUserPrompt(const SceneGraph& graph, const SearchState& state,
                             const PromptOptions& o) {
  SceneGraphTextOptions text;
  text.include_relations = o.include_relations;
  text.include_small_objects = o.include_small_objects;
  std::string s = "Room description\n";
  const std::string desc = describeSceneGraph(graph, text);
  s += desc.empty() ? "(nothing seen yet)\n" : desc;
  if (o.mention_inspected && !state.inspected.empty()) {
    s += "\nAlready searched near: ";
    bool first = true;
    for (const ObjectId id : state.inspected) {
      if (const ObjectNode* n = graph.findObject(id)) {
        s += (first ? "" : ", ") + n->name;
        first = false;
      }
    }
    s += "\n";
  }
  s += "\nGoal: Find a " + state.target_class + "\n";
  s += "Robot position: " + pt(state.robot_xy) + "\n";
  return s;
}

std::vector<ChatMessage> buildSearchPrompt(const SceneGraph& graph, const SearchState& state,
                                           const PromptOptions& options) {
  return {{"system", searchSystemPrompt(options)},
          {"user", searchUserPrompt(graph, state, options)}};
}

std::string reaskMessage(const std::string& parse_error, const PromptOptions& options) {
  std::string s = "Your answer could not be used (" + parse_error + "). ";
  s += options.json_output
           ? "Answer again with JSON only: {\"plan\": [{\"action\": \"navigate\", \"target\": [x, "
             "y]}, {\"action\": \"look\", \"objects\": [\"...\"]}]}"
           : "Answer again with plan lines only, like:\n- navigate; (x, y); comment\n- look; "
             "(object); comment";
  return s;
}

}  // namespace g2n::planning
