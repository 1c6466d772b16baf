#pragma once
// observations.jsonl, written by `graph2nav run` next to graph.json (io/run_output.hpp): what
// each keyframe's 2D panoptic graph said, tied to the 3D objects of the final graph. One JSON
// object per line:
//
//   {"keyframe": 12, "stamp": 6.0,
//    "segments": [{"segment": 3, "class_id": 56, "class_id_2d": 57, "object": 7,
//                  "centroid": [x, y, z], "points": 812}, ...],
//    "relations": [{"subject_object": 7, "object_object": 9, "predicate_id": 2, "score": 0.8},
//                  ...]}
//
// "object" / "subject_object" / "object_object" are graph.json object ids or null (a segment
// the pipeline did not associate). "class_id" is after the pipeline's label check,
// "class_id_2d" (optional; defaults to class_id) the 2D graph's own. "centroid" is the
// world-frame mean of that segment's labeled 3D points in that keyframe (final pose), or null
// when the segment had no points. These are the inputs of the single-image and 2D-graph
// baselines.

#include <filesystem>
#include <optional>
#include <vector>

#include "g2n/core/keyframe.hpp"
#include "g2n/core/label_space.hpp"
#include "g2n/graph/scene_graph.hpp"

namespace g2n::eval {

struct SegmentObservation {
  std::uint32_t segment = 0;
  ClassId class_id = kNoClass;     // after the label check
  ClassId class_id_2d = kNoClass;  // the 2D graph's
  std::optional<ObjectId> object;
  std::optional<Vec3> centroid;  // world frame; nullopt without labeled points
  std::size_t points = 0;
};

struct RelationObservation {
  std::optional<ObjectId> subject_object;
  std::optional<ObjectId> object_object;
  PredicateId predicate = 0;
  double score = 0.0;
};

struct KeyframeObservations {
  KeyframeId keyframe = 0;
  double stamp = 0.0;
  std::vector<SegmentObservation> segments;
  std::vector<RelationObservation> relations;
};

// Parses the file. Throws std::runtime_error naming the file, line and field for a missing file,
// malformed JSON, missing or mistyped fields, non-finite centroids, unknown class or predicate
// ids.
std::vector<KeyframeObservations> readObservations(const std::filesystem::path& file,
                                                   const LabelSpace& labels = LabelSpace::psg());
// The same from text (`source_name` stands in for the file name in messages).
std::vector<KeyframeObservations> parseObservations(const std::string& text,
                                                    const std::string& source_name,
                                                    const LabelSpace& labels = LabelSpace::psg());
// One line per keyframe, the format above.
std::string formatObservations(const std::vector<KeyframeObservations>& observations);

// Throws std::runtime_error naming `source_name`, the keyframe and the field when an observation
// names an object id the graph lacks.
void checkObservationsAgainstGraph(const std::vector<KeyframeObservations>& observations,
                                   const SceneGraph& graph, const std::string& source_name);

}  // namespace g2n::eval
