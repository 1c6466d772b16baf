#pragma once
// Per-keyframe observation records of a run (`observations.jsonl`), for baselines that need the
// single-keyframe view (eval: "single image" centroids, "single 2D graph" relations).
//
// One JSON object per line, one line per keyframe in id order:
//   {"keyframe": k, "stamp": s,
//    "segments": [{"segment": id, "class_id": c, "class_id_2d": c2d, "object": o | null,
//                  "centroid": [x, y, z] | null, "points": n}],
//    "relations": [{"subject_object": o | null, "object_object": o | null,
//                   "predicate_id": p, "score": s}]}
// class_id is after the label check (class_id_2d is the 2D graph's). centroid is the mean of the
// segment's labeled points in the world frame with the keyframe's final pose (null without
// points). Object ids are those of the final graph: associations are re-derived against the final
// objects when the run finishes (GraphBuilder::finalize), so ids that merged or split away never
// appear; a segment whose object is not in the final graph gets null.

#include <filesystem>
#include <string>

#include "g2n/graph/graph_builder.hpp"

namespace g2n::io {

std::string observationsJsonl(const GraphBuilder& builder);
void writeObservationsJsonl(const std::filesystem::path& file, const GraphBuilder& builder);

}  // namespace g2n::io
