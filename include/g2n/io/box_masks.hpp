#pragma once
// Boxes → masks: 2D detection boxes rasterised into a panoptic id image, so a detector without
// masks (or KITTI's label_2 boxes) can drive the pipeline. Coarser than real masks: a box also
// covers background, which the 3D side has to reject (ObjectExtractor keeps the dominant
// connected component); see docs/datasets.md.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "g2n/core/label_space.hpp"
#include "g2n/core/panoptic_graph.hpp"
#include "g2n/io/kitti.hpp"

namespace g2n::io {

struct Box2D {
  double x1 = 0, y1 = 0, x2 = 0, y2 = 0;  // pixels, inclusive corners
  ClassId class_id = kNoClass;
  float score = 1.0f;
  std::optional<double> depth_m;  // distance, when known: nearer boxes are drawn over farther
};

// One segment per box (ids 1..n in input order). Boxes are painted far to near when every box has
// a depth, else largest first, so smaller / nearer boxes stay visible. Boxes are clipped to the
// image; a box that misses it keeps its segment with no pixels. Throws std::invalid_argument
// naming the box index for unknown classes, NaN corners or x2 < x1.
PanopticGraph2D rasterizeBoxes(const std::vector<Box2D>& boxes, int width, int height,
                               const LabelSpace& labels);

// KITTI object type → label space class name: Car/Van → car, Truck → truck, Pedestrian /
// Person_sitting / Cyclist → person, Tram → train; nullopt for Misc and DontCare.
std::optional<std::string> kittiTypeClassName(const std::string& type);
// label_2 objects as boxes (DontCare / Misc dropped), depth = distance of the 3D box centre.
std::vector<Box2D> kittiLabelBoxes(const std::vector<kitti::ObjectLabel>& objects,
                                   const LabelSpace& labels);

// A detector's boxes as JSON: a list (or {"detections": [...]}) of {"bbox": [x1, y1, x2, y2],
// "label": "car" (class name) or "class_id": 0-based index, optional "score", "depth"}.
std::vector<Box2D> readDetectionsJson(const std::filesystem::path& file, const LabelSpace& labels);

}  // namespace g2n::io
