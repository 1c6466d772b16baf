#include "g2n/eval/relation_metrics.hpp"

#include <algorithm>
#include <tuple>

namespace g2n::eval {

bool isSymmetricPredicate(const std::string& predicate_name) { return predicate_name == "beside"; }

namespace {

using Pair = std::pair<std::uint64_t, std::uint64_t>;
Pair unordered(std::uint64_t a, std::uint64_t b) { return {std::min(a, b), std::max(a, b)}; }

double ratio(std::size_t num, std::size_t den) {
  return den == 0 ? 0.0 : static_cast<double>(num) / static_cast<double>(den);
}

// Does graph edge `e` between graph objects say the true relation `r` whose ends map to (a, b)?
bool saysRelation(const RelationEdge& e, const io::GtRelation& r, ObjectId a, ObjectId b) {
  if (e.predicate != r.predicate) return false;
  if (e.subject == a && e.object == b) return true;
  return e.subject == b && e.object == a && isSymmetricPredicate(r.predicate_name);
}

}  // namespace

RelationMetrics evaluateRelations(const io::GroundTruth& gt, const SceneGraph& graph,
                                  const ObjectMetrics& objects,
                                  const std::set<std::uint64_t>& evaluated_gt,
                                  const std::set<ObjectId>& evaluated_estimates) {
  RelationMetrics m;
  std::map<Pair, std::size_t> gt_per_pair;  // number of true relations per unordered pair
  std::vector<const io::GtRelation*> evaluated;
  for (const auto& r : gt.relations) {
    if (!evaluated_gt.count(r.subject) || !evaluated_gt.count(r.object)) continue;
    evaluated.push_back(&r);
    ++gt_per_pair[unordered(r.subject, r.object)];
  }

  std::map<Pair, std::vector<const RelationEdge*>> edges_per_pair;
  for (const auto& e : graph.relations())
    edges_per_pair[unordered(e.subject, e.object)].push_back(&e);
  for (auto& [pair, edges] : edges_per_pair) {
    std::sort(edges.begin(), edges.end(), [](const RelationEdge* x, const RelationEdge* y) {
      return std::tuple(-x->confidence, -static_cast<long>(x->support), x->predicate, x->subject) <
             std::tuple(-y->confidence, -static_cast<long>(y->support), y->predicate, y->subject);
    });
  }

  m.gt_relations = evaluated.size();
  for (const auto* r : evaluated) {
    RelationOutcome out;
    out.gt = *r;
    out.subject = objects.estimateOf(r->subject);
    out.object = objects.estimateOf(r->object);
    auto& pred = m.per_predicate[r->predicate_name];
    ++pred.gt;
    if (out.subject && out.object) {
      ++m.gt_pairs_matched;
      const auto it = edges_per_pair.find(unordered(*out.subject, *out.object));
      if (it != edges_per_pair.end() && !it->second.empty()) {
        const auto& edges = it->second;
        const RelationEdge& top = *edges.front();
        out.label = top.predicate_name + (top.subject == *out.subject ? "" : " (reversed)");
        const std::size_t k = std::min(edges.size(), gt_per_pair[unordered(r->subject, r->object)]);
        for (std::size_t i = 0; i < edges.size(); ++i) {
          if (!saysRelation(*edges[i], *r, *out.subject, *out.object)) continue;
          out.found = true;
          if (i < k) out.correct = true;
        }
      }
    }
    if (out.correct) {
      ++m.correct;
      ++pred.correct;
    }
    if (out.found) ++m.found;
    m.outcomes.push_back(std::move(out));
  }
  m.accuracy = ratio(m.correct, m.gt_relations);
  m.recall = ratio(m.found, m.gt_relations);

  m.reported = graph.relations().size();
  for (const auto& e : graph.relations()) {
    if (!evaluated_estimates.count(e.subject) || !evaluated_estimates.count(e.object)) {
      ++m.reported_unjudged;
      continue;
    }
    ++m.reported_judged;
    auto& pred = m.per_predicate[e.predicate_name];
    ++pred.reported;
    const auto gs = objects.gtOf(e.subject);
    const auto go = objects.gtOf(e.object);
    if (!gs || !go) continue;  // a false object: the relation cannot be right
    const bool right = std::any_of(gt.relations.begin(), gt.relations.end(), [&](const auto& r) {
      const bool ends =
          (r.subject == *gs && r.object == *go) ||
          (r.subject == *go && r.object == *gs && isSymmetricPredicate(r.predicate_name));
      return ends && r.predicate == e.predicate;
    });
    if (right) {
      ++m.reported_correct;
      ++pred.reported_correct;
    }
  }
  m.precision = ratio(m.reported_correct, m.reported_judged);
  return m;
}

}  // namespace g2n::eval
