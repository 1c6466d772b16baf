#include "g2n/planning/search_planner.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "g2n/planning/plan_parser.hpp"

namespace g2n::planning {

PlanOutcome HeuristicSearchPlanner::plan(const SceneGraph& graph, const SearchState& state) {
  PlanOutcome out;
  out.plan = planner_.plan(graph, state);
  out.source = "heuristic";
  return out;
}

void LlmPlannerConfig::validate() const {
  if (max_reasks < 0 || max_reasks > 5) {
    throw std::invalid_argument("LlmPlannerConfig.max_reasks: must be in [0, 5]");
  }
}

LlmSearchPlanner::LlmSearchPlanner(LlmClient& client, HeuristicPlanner fallback,
                                   LlmPlannerConfig config)
    : client_(client), fallback_(std::move(fallback)), config_(std::move(config)) {
  config_.validate();
}

std::vector<std::string> resolvePlan(Plan& plan, const SceneGraph& graph) {
  std::vector<std::string> notes;
  // Coordinates farther than this from everything known are not a place in this map.
  double lo_x = 0, lo_y = 0, hi_x = 0, hi_y = 0;
  bool any = false;
  for (const auto& [id, o] : graph.objects()) {
    const double x = o.centroid.x(), y = o.centroid.y();
    if (!any) {
      lo_x = hi_x = x;
      lo_y = hi_y = y;
      any = true;
    }
    lo_x = std::min(lo_x, x), hi_x = std::max(hi_x, x);
    lo_y = std::min(lo_y, y), hi_y = std::max(hi_y, y);
  }
  constexpr double kMargin = 10.0;
  std::vector<PlanStep> kept;
  for (auto& s : plan.steps) {
    if (s.action == PlanAction::kNavigate) {
      if (!s.target) {
        const ObjectNode* found = nullptr;
        for (const auto& [id, o] : graph.objects()) {
          if (o.name == s.target_name) found = &o;
        }
        if (!found) {
          notes.push_back("navigate to unknown object '" + s.target_name + "' dropped");
          continue;
        }
        s.target = found->centroid.head<2>();
        if (s.comment.empty()) s.comment = "Go to " + found->name;
      }
      const Vec2 p = *s.target;
      if (!p.allFinite() || (any && (p.x() < lo_x - kMargin || p.x() > hi_x + kMargin ||
                                     p.y() < lo_y - kMargin || p.y() > hi_y + kMargin))) {
        notes.push_back("navigate to a point far outside the known map dropped");
        continue;
      }
    }
    kept.push_back(std::move(s));
  }
  plan.steps = std::move(kept);
  return notes;
}

PlanOutcome LlmSearchPlanner::plan(const SceneGraph& graph, const SearchState& state) {
  PlanOutcome out;
  std::vector<ChatMessage> messages = buildSearchPrompt(graph, state, config_.prompt);
  out.prompt = messages.back().content;
  for (int attempt = 0; attempt <= config_.max_reasks; ++attempt) {
    ChatRequest req;
    req.messages = messages;
    ChatResponse resp;
    try {
      resp = client_.complete(req);
    } catch (const LlmError& e) {
      out.notes.push_back(std::string("LLM ") + std::string(toString(e.kind())) + ": " + e.what());
      break;  // the client already retried transport errors; re-asking would not help
    }
    ++out.llm_calls;
    out.llm_latency_s += resp.latency_s;
    out.prompt_tokens += resp.prompt_tokens;
    out.completion_tokens += resp.completion_tokens;
    out.answer = resp.content;
    auto parsed = parsePlan(resp.content);
    for (auto& w : parsed.warnings) out.notes.push_back("parse: " + w);
    std::string problem = parsed.error;
    if (parsed.ok()) {
      for (auto& n : resolvePlan(parsed.plan, graph)) out.notes.push_back(n);
      bool has_nav = false;
      for (const auto& s : parsed.plan.steps)
        has_nav = has_nav || s.action == PlanAction::kNavigate;
      const bool any_large = [&] {
        for (const auto& [id, o] : graph.objects())
          if (o.is_large && !state.inspected.count(id)) return true;
        return false;
      }();
      if (parsed.plan.steps.empty()) {
        problem = "no executable step";
      } else if (!has_nav && any_large) {
        problem = "the plan never moves the robot";
      } else {
        out.plan = std::move(parsed.plan);
        out.source = attempt == 0 ? "llm" : "llm-reask";
        return out;
      }
    }
    out.notes.push_back("malformed answer: " + problem);
    messages.push_back({"assistant", resp.content});
    messages.push_back({"user", reaskMessage(problem, config_.prompt)});
  }
  out.plan = fallback_.plan(graph, state);
  out.source = "fallback-heuristic";
  return out;
}

}  // namespace g2n::planning
