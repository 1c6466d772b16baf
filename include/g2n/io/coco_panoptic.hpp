#pragma once
// COCO panoptic files (https://cocodataset.org/#format-data, panopticapi): a JSON with images,
// annotations[{file_name, image_id, segments_info[{id, category_id, iscrowd, bbox, area}]}] and
// categories, plus one PNG per image (id = R + 256 G + 256^2 B, 0 = void). COCO category ids are
// sparse (1..200); they map onto the label space through the category list: each category's name
// is looked up in the LabelSpace (for PSG this equals the rank in the sorted id list).

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "g2n/core/label_space.hpp"
#include "g2n/core/panoptic_graph.hpp"

namespace g2n::io {

struct CocoCategory {
  int id = 0;  // sparse COCO id
  std::string name;
  bool is_thing = true;
  ClassId class_id = kNoClass;  // in the label space
};

struct CocoSegmentInfo {
  SegmentId id = kVoidSegment;
  int category_id = 0;  // COCO id as in the file
  ClassId class_id = kNoClass;
  bool is_thing = true;
  bool is_crowd = false;
  std::int64_t area = 0;  // pixels, as stated in the file
};

struct CocoPanopticAnnotation {
  std::string file_name;  // the PNG, relative to the PNG folder
  std::string image_id;   // as text (COCO: integer, PSG: string)
  int width = 0;          // from images[], 0 when the file has no images entry for it
  int height = 0;
  std::vector<CocoSegmentInfo> segments;
};

struct CocoPanopticFile {
  std::filesystem::path path;
  std::vector<CocoCategory> categories;
  std::vector<CocoPanopticAnnotation> annotations;
};

// Reads a COCO panoptic JSON. Categories come from its "categories" or, when given, from
// `categories_json` (a bare list like panopticapi's panoptic_coco_categories.json). Throws naming
// the file and field: unknown category id, category name not in `labels`, malformed fields.
CocoPanopticFile readCocoPanopticJson(
    const std::filesystem::path& file, const LabelSpace& labels,
    const std::optional<std::filesystem::path>& categories_json = std::nullopt);

// The annotation's PNG (png_dir / file_name) decoded into a 2D graph without relations. Throws
// naming the PNG when it is missing / corrupt, its size disagrees with images[], or it holds ids
// that segments_info does not list.
PanopticGraph2D loadCocoPanopticGraph(const CocoPanopticAnnotation& ann,
                                      const std::filesystem::path& png_dir,
                                      const LabelSpace& labels);

// Pixel count per segment id of a panoptic image (void included under id 0).
std::map<SegmentId, std::int64_t> segmentAreas(const SegmentIdImage& ids);

}  // namespace g2n::io
