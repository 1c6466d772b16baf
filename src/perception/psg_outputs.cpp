// Contract checks and thresholds for PSG network outputs (no LibTorch needed).
#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "g2n/perception/torchscript_psg_model.hpp"

namespace g2n::perception {

void TorchScriptPsgConfig::validate() const {
  for (int c = 0; c < 3; ++c) {
    if (!std::isfinite(mean[static_cast<std::size_t>(c)])) {
      throw std::invalid_argument("psg_model.mean must be finite");
    }
    if (!(stddev[static_cast<std::size_t>(c)] > 0.0f) ||
        !std::isfinite(stddev[static_cast<std::size_t>(c)])) {
      throw std::invalid_argument("psg_model.std must be finite and > 0");
    }
  }
  if (!(segment_score_threshold >= 0.0f && segment_score_threshold <= 1.0f)) {
    throw std::invalid_argument("psg_model.segment_score_threshold must be in [0, 1]");
  }
  if (!(relation_score_threshold >= 0.0f && relation_score_threshold <= 1.0f)) {
    throw std::invalid_argument("psg_model.relation_score_threshold must be in [0, 1]");
  }
  if (num_threads < 0) throw std::invalid_argument("psg_model.num_threads must be >= 0");
}

namespace {

[[noreturn]] void bad(const std::string& source, const std::string& field,
                      const std::string& what) {
  throw std::runtime_error(source + ": output '" + field + "' " + what);
}

void checkScore(float s, const std::string& source, const std::string& field, std::size_t i) {
  if (!std::isfinite(s) || s < 0.0f || s > 1.0f) {
    bad(source, field,
        "entry " + std::to_string(i) + " is " + std::to_string(s) + ", scores must be in [0, 1]");
  }
}

}  // namespace

PanopticGraph2D decodePsgOutputs(const PsgNetworkOutputs& out, const TorchScriptPsgConfig& config,
                                 const LabelSpace& labels, const std::string& source) {
  const std::size_t n = out.segment_classes.size();
  if (out.width <= 0 || out.height <= 0 ||
      out.panoptic.size() !=
          static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height)) {
    bad(source, "panoptic",
        "must hold H x W = " + std::to_string(out.height) + " x " + std::to_string(out.width) +
            " ids, got " + std::to_string(out.panoptic.size()));
  }
  if (out.segment_scores.size() != n) {
    bad(source, "segment_scores",
        "has " + std::to_string(out.segment_scores.size()) + " entries, segment_classes has " +
            std::to_string(n));
  }
  if (out.relation_scores.size() != out.relations.size()) {
    bad(source, "relation_scores",
        "has " + std::to_string(out.relation_scores.size()) + " entries, relations has " +
            std::to_string(out.relations.size()));
  }
  std::vector<bool> keep(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t c = out.segment_classes[i];
    if (c < 0 || c >= static_cast<std::int64_t>(labels.numClasses())) {
      bad(source, "segment_classes",
          "entry " + std::to_string(i) + " is class " + std::to_string(c) +
              ", outside the label space (0.." + std::to_string(labels.numClasses() - 1) + ")");
    }
    checkScore(out.segment_scores[i], source, "segment_scores", i);
    keep[i] = out.segment_scores[i] >= config.segment_score_threshold;
  }

  PanopticGraph2D g;
  g.segment_ids = SegmentIdImage(out.width, out.height, kVoidSegment);
  auto& px = g.segment_ids.pixels();
  for (std::size_t p = 0; p < out.panoptic.size(); ++p) {
    const std::int64_t id = out.panoptic[p];
    if (id < 0 || id > static_cast<std::int64_t>(n)) {
      bad(source, "panoptic",
          "pixel (" + std::to_string(p % static_cast<std::size_t>(out.width)) + ", " +
              std::to_string(p / static_cast<std::size_t>(out.width)) + ") holds " +
              std::to_string(id) + ", but ids are 0 (void) or 1.." + std::to_string(n) +
              " (segment index + 1)");
    }
    if (id > 0 && keep[static_cast<std::size_t>(id - 1)]) px[p] = static_cast<SegmentId>(id);
  }
  std::vector<std::size_t> new_index(n, SIZE_MAX);
  for (std::size_t i = 0; i < n; ++i) {
    if (!keep[i]) continue;
    new_index[i] = g.segments.size();
    Segment s;
    s.id = static_cast<SegmentId>(i + 1);
    s.class_id = static_cast<ClassId>(out.segment_classes[i]);
    s.score = out.segment_scores[i];
    s.is_thing = labels.isThing(s.class_id);
    g.segments.push_back(s);
  }

  std::vector<std::size_t> order;
  for (std::size_t r = 0; r < out.relations.size(); ++r) {
    const auto& rel = out.relations[r];
    for (int k = 0; k < 2; ++k) {
      if (rel[static_cast<std::size_t>(k)] < 0 ||
          rel[static_cast<std::size_t>(k)] >= static_cast<std::int64_t>(n)) {
        bad(source, "relations",
            "row " + std::to_string(r) + " names segment " +
                std::to_string(rel[static_cast<std::size_t>(k)]) + ", but there are " +
                std::to_string(n) + " (0-based)");
      }
    }
    if (rel[2] < 0 || rel[2] >= static_cast<std::int64_t>(labels.numPredicates())) {
      bad(source, "relations",
          "row " + std::to_string(r) + " has predicate " + std::to_string(rel[2]) +
              ", outside the label space (0.." + std::to_string(labels.numPredicates() - 1) + ")");
    }
    checkScore(out.relation_scores[r], source, "relation_scores", r);
    const auto s = static_cast<std::size_t>(rel[0]);
    const auto o = static_cast<std::size_t>(rel[1]);
    if (s == o || !keep[s] || !keep[o]) continue;  // self-relations carry nothing
    if (out.relation_scores[r] < config.relation_score_threshold) continue;
    order.push_back(r);
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return out.relation_scores[a] > out.relation_scores[b];
  });
  if (config.max_relations > 0 && order.size() > config.max_relations) {
    order.resize(config.max_relations);
  }
  for (std::size_t r : order) {
    const auto& rel = out.relations[r];
    Relation2D x;
    x.subject = new_index[static_cast<std::size_t>(rel[0])];
    x.object = new_index[static_cast<std::size_t>(rel[1])];
    x.predicate = static_cast<PredicateId>(rel[2]);
    x.score = out.relation_scores[r];
    g.relations.push_back(x);
  }
  return g;
}

}  // namespace g2n::perception
