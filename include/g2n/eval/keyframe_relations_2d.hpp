#pragma once
// What one keyframe's 2D graph says about the true objects, for the 2D-graph baseline
// (Table II): the sequence's psg/NNNNNN.json relations, with each segment replaced by the true
// instance it came from, and the true instances that appear in the keyframe. Both come from the
// simulator's gt/frames.jsonl (written by sim::simulate, format in sim/psg_emulator.hpp):
//
//   {"frame": 12, "visible": [3, 7, 9], "pixels": [4100, 77, 1520], "segments": [7, 0, 3]}
//
// "visible": true instances with at least the noise profile's visible_min_pixels pixels in the
// frame (the PSG emulator's "visible"); "pixels" (optional; written since session 4): their true
// pixel counts, in the order of "visible"; "segments": the true instance of each psg segment, in
// segments_info order (0 = a hallucinated segment).

#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "g2n/core/keyframe.hpp"
#include "g2n/core/label_space.hpp"
#include "g2n/core/panoptic_graph.hpp"

namespace g2n::eval {

struct FrameTruth {
  KeyframeId frame = 0;
  std::set<std::uint64_t> visible;
  std::vector<std::uint64_t> segment_instances;  // per psg segment index; 0 = none
  std::map<std::uint64_t, int> pixels;  // true pixels per visible instance; empty = unknown
};

// gt/frames.jsonl. Throws std::runtime_error naming `source_name`, the line and the field.
std::vector<FrameTruth> parseFrameTruth(const std::string& text, const std::string& source_name);
std::vector<FrameTruth> readFrameTruth(const std::filesystem::path& file);

struct InstanceRelation2D {
  std::uint64_t subject = 0;  // true instances (0 = a hallucinated segment)
  std::uint64_t object = 0;
  PredicateId predicate = 0;
  double score = 0.0;
};

struct KeyframeRelations2D {
  KeyframeId frame = 0;
  std::set<std::uint64_t> visible;
  std::vector<InstanceRelation2D> relations;
  std::map<std::uint64_t, int> pixels;  // as FrameTruth::pixels (empty = unknown)
};

// Re-expresses one keyframe's 2D graph on true instances. Throws std::runtime_error naming
// `source_name` when the graph has more segments than the truth lists (they must agree).
KeyframeRelations2D relationsOnInstances(const FrameTruth& truth, const PanopticGraph2D& graph,
                                         const std::string& source_name);

// SEQ_DIR/gt/frames.jsonl and SEQ_DIR/psg/*.json; nullopt when gt/frames.jsonl is absent (not a
// simulated sequence, or one written before the file existed). Errors name the file.
std::optional<std::vector<KeyframeRelations2D>> loadKeyframeRelations2D(
    const std::filesystem::path& sequence_dir, const LabelSpace& labels = LabelSpace::psg());

}  // namespace g2n::eval
