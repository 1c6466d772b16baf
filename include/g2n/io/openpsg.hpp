#pragma once
// OpenPSG prediction files (tools/grade.py save_results, shared/reference/psg_format.md §4.4):
//   <dir>/relation.json   list, one entry per image: {relations: [[sub_idx, obj_idx, predicate]],
//                         segments_info: [{id, category_id}], pan_seg_file_name: "<idx>.png"}
//   <dir>/panseg/<idx>.png  RGB panoptic PNG, id = R + 256 G + 256^2 B
// Model labels are 1-BASED: category_id 1 = class 0, predicate 1 = predicate 0 (0 is "no
// relation"). Segment indices are 0-based into segments_info. The file holds no scores: every
// segment and relation gets score 1 (relations come in descending-score order).

#include <filesystem>
#include <string>
#include <vector>

#include "g2n/core/label_space.hpp"
#include "g2n/core/panoptic_graph.hpp"

namespace g2n::io {

struct OpenPsgPrediction {
  std::string pan_seg_file_name;      // relative to <dir>/panseg
  std::vector<Segment> segments;      // 0-based classes of `labels`
  std::vector<Relation2D> relations;  // 0-based predicates
};

// `max_relations` > 0 keeps the first n relations (grade.py keeps 20).
std::vector<OpenPsgPrediction> readOpenPsgPredictions(const std::filesystem::path& relation_json,
                                                      const LabelSpace& labels,
                                                      std::size_t max_relations = 0);

PanopticGraph2D loadOpenPsgGraph(const OpenPsgPrediction& p,
                                 const std::filesystem::path& panseg_dir, const LabelSpace& labels);

}  // namespace g2n::io
