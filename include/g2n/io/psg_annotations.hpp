#pragma once
// PSG annotation files (OpenPSG psg.json, shared/reference/psg_format.md §2): top-level
// thing_classes, stuff_classes, predicate_classes and data[] records with segments_info
// [{id, category_id (0-based class), iscrowd, isthing, area}] and relations [[subject_idx,
// object_idx, predicate_idx]] (0-based indices into segments_info and predicate_classes).
// When the file carries its class / predicate lists, indices are mapped by name onto `labels`.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "g2n/core/label_space.hpp"
#include "g2n/core/panoptic_graph.hpp"

namespace g2n::io {

struct PsgRecord {
  std::string image_id;
  std::string file_name;          // the image, relative to the image root
  std::string pan_seg_file_name;  // the panoptic PNG, relative to the segmentation root
  int width = 0;
  int height = 0;
  std::vector<Segment> segments;      // classes already in `labels`
  std::vector<std::int64_t> areas;    // per segment, as stated in the file (0 when absent)
  std::vector<Relation2D> relations;  // predicates already in `labels`
};

struct PsgAnnotationFile {
  std::filesystem::path path;
  std::vector<PsgRecord> records;
  std::vector<std::string> test_image_ids;
};

PsgAnnotationFile readPsgAnnotations(const std::filesystem::path& file, const LabelSpace& labels);

// The record's graph with its panoptic PNG (seg_root / pan_seg_file_name) decoded and checked.
PanopticGraph2D loadPsgRecordGraph(const PsgRecord& record, const std::filesystem::path& seg_root,
                                   const LabelSpace& labels,
                                   const std::filesystem::path& file = {});

}  // namespace g2n::io
