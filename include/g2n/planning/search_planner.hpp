#pragma once
// Search planners behind one interface: the offline heuristic, and the SayNav LLM planner that
// prompts an LlmClient, parses the answer (one re-ask on a malformed answer), checks it against
// the graph, and falls back to the heuristic when the LLM fails. Never throws on model output.

#include <memory>
#include <string>
#include <vector>

#include "g2n/planning/heuristic_planner.hpp"
#include "g2n/planning/llm_client.hpp"
#include "g2n/planning/plan.hpp"
#include "g2n/planning/prompt_builder.hpp"

namespace g2n::planning {

struct PlanOutcome {
  Plan plan;
  std::string source;  // "heuristic" | "llm" | "llm-reask" | "fallback-heuristic"
  int llm_calls = 0;
  double llm_latency_s = 0.0;  // summed over this plan's calls
  int prompt_tokens = 0;
  int completion_tokens = 0;
  std::vector<std::string> notes;  // parse warnings, errors that led to the fallback
  std::string prompt;              // user message sent (LLM planner)
  std::string answer;              // last raw answer (LLM planner)
};

class SearchPlanner {
 public:
  virtual ~SearchPlanner() = default;
  virtual PlanOutcome plan(const SceneGraph& graph, const SearchState& state) = 0;
  virtual std::string name() const = 0;
};

class HeuristicSearchPlanner final : public SearchPlanner {
 public:
  explicit HeuristicSearchPlanner(HeuristicPlanner planner) : planner_(std::move(planner)) {}
  PlanOutcome plan(const SceneGraph& graph, const SearchState& state) override;
  std::string name() const override { return "heuristic"; }
  const HeuristicPlanner& heuristic() const { return planner_; }

 private:
  HeuristicPlanner planner_;
};

struct LlmPlannerConfig {
  PromptOptions prompt;
  int max_reasks = 1;  // re-asks after a malformed answer before falling back
  void validate() const;
};

class LlmSearchPlanner final : public SearchPlanner {
 public:
  // `client` must outlive the planner.
  LlmSearchPlanner(LlmClient& client, HeuristicPlanner fallback, LlmPlannerConfig config);
  PlanOutcome plan(const SceneGraph& graph, const SearchState& state) override;
  std::string name() const override { return "llm"; }

 private:
  LlmClient& client_;
  HeuristicPlanner fallback_;
  LlmPlannerConfig config_;
};

// Resolves names (navigate targets given by object name) against the graph and drops steps that
// cannot be executed (non-finite or far-off coordinates). Returns the notes of what was dropped.
std::vector<std::string> resolvePlan(Plan& plan, const SceneGraph& graph);

}  // namespace g2n::planning
