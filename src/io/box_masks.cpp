#include "g2n/io/box_masks.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "detail/json_util.hpp"

namespace g2n::io {

namespace fs = std::filesystem;
using detail::json;

PanopticGraph2D rasterizeBoxes(const std::vector<Box2D>& boxes, int width, int height,
                               const LabelSpace& labels) {
  if (width <= 0 || height <= 0) {
    throw std::invalid_argument("rasterizeBoxes: image size must be positive, got " +
                                std::to_string(width) + "x" + std::to_string(height));
  }
  PanopticGraph2D g;
  g.segment_ids = SegmentIdImage(width, height, kVoidSegment);
  bool all_depth = !boxes.empty();
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const Box2D& b = boxes[i];
    const std::string w = "box " + std::to_string(i);
    if (!std::isfinite(b.x1) || !std::isfinite(b.y1) || !std::isfinite(b.x2) ||
        !std::isfinite(b.y2)) {
      throw std::invalid_argument(w + ": corner is not finite");
    }
    if (b.x2 < b.x1 || b.y2 < b.y1) throw std::invalid_argument(w + ": x2 < x1 or y2 < y1");
    if (!labels.validClass(b.class_id)) {
      throw std::invalid_argument(w + ": class " + std::to_string(b.class_id) +
                                  " is not in the label space");
    }
    if (!(b.score >= 0.0f && b.score <= 1.0f)) {
      throw std::invalid_argument(w + ": score must be in [0, 1]");
    }
    if (!b.depth_m || !std::isfinite(*b.depth_m)) all_depth = false;
    Segment s;
    s.id = static_cast<SegmentId>(i + 1);
    s.class_id = b.class_id;
    s.score = b.score;
    s.is_thing = labels.isThing(b.class_id);
    g.segments.push_back(s);
  }
  std::vector<std::size_t> order(boxes.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  auto area = [&](std::size_t i) {
    return (boxes[i].x2 - boxes[i].x1) * (boxes[i].y2 - boxes[i].y1);
  };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return all_depth ? *boxes[a].depth_m > *boxes[b].depth_m : area(a) > area(b);
  });
  for (std::size_t i : order) {
    const Box2D& b = boxes[i];
    const int u0 = std::max(0, static_cast<int>(std::lround(b.x1)));
    const int v0 = std::max(0, static_cast<int>(std::lround(b.y1)));
    const int u1 = std::min(width - 1, static_cast<int>(std::lround(b.x2)));
    const int v1 = std::min(height - 1, static_cast<int>(std::lround(b.y2)));
    for (int v = v0; v <= v1; ++v) {
      for (int u = u0; u <= u1; ++u) g.segment_ids(u, v) = static_cast<SegmentId>(i + 1);
    }
  }
  return g;
}

std::optional<std::string> kittiTypeClassName(const std::string& type) {
  if (type == "Car" || type == "Van") return "car";
  if (type == "Truck") return "truck";
  if (type == "Pedestrian" || type == "Person_sitting" || type == "Cyclist") return "person";
  if (type == "Tram") return "train";
  return std::nullopt;
}

std::vector<Box2D> kittiLabelBoxes(const std::vector<kitti::ObjectLabel>& objects,
                                   const LabelSpace& labels) {
  std::vector<Box2D> out;
  for (const auto& o : objects) {
    const auto name = kittiTypeClassName(o.type);
    if (!name) continue;
    Box2D b;
    b.x1 = o.x1, b.y1 = o.y1, b.x2 = o.x2, b.y2 = o.y2;
    b.class_id = labels.requireClass(*name);
    b.depth_m = o.centreRect().norm();
    out.push_back(b);
  }
  return out;
}

std::vector<Box2D> readDetectionsJson(const fs::path& file, const LabelSpace& labels) {
  const json j = detail::parseJson(file);
  const json& list = j.is_array() ? j : detail::arrayMember(j, "detections", file, "");
  std::vector<Box2D> out;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string w = "detections[" + std::to_string(i) + "]";
    const json& d = list[i];
    const json& bb = detail::member(d, "bbox", file, w);
    if (!bb.is_array() || bb.size() != 4) {
      detail::jsonFail(file, w + ".bbox", "must be [x1, y1, x2, y2]");
    }
    Box2D b;
    b.x1 = detail::numberValue(bb[0], file, w + ".bbox[0]");
    b.y1 = detail::numberValue(bb[1], file, w + ".bbox[1]");
    b.x2 = detail::numberValue(bb[2], file, w + ".bbox[2]");
    b.y2 = detail::numberValue(bb[3], file, w + ".bbox[3]");
    if (b.x2 < b.x1 || b.y2 < b.y1) detail::jsonFail(file, w + ".bbox", "has x2 < x1 or y2 < y1");
    if (d.contains("label")) {
      if (!d["label"].is_string()) detail::jsonFail(file, w + ".label", "must be a class name");
      const auto c = labels.classId(d["label"].get<std::string>());
      if (!c) {
        detail::jsonFail(
            file, w + ".label",
            "'" + d["label"].get<std::string>() + "' is not a class of the label space");
      }
      b.class_id = *c;
    } else {
      const long long c =
          detail::intValue(detail::member(d, "class_id", file, w), file, w + ".class_id");
      if (!labels.validClass(static_cast<ClassId>(c))) {
        detail::jsonFail(file, w + ".class_id",
                         "is " + std::to_string(c) + ", not a 0-based class of the label space");
      }
      b.class_id = static_cast<ClassId>(c);
    }
    if (d.contains("score")) {
      const double s = detail::numberValue(d["score"], file, w + ".score");
      if (s < 0.0 || s > 1.0) detail::jsonFail(file, w + ".score", "must be in [0, 1]");
      b.score = static_cast<float>(s);
    }
    if (d.contains("depth")) b.depth_m = detail::numberValue(d["depth"], file, w + ".depth");
    out.push_back(b);
  }
  return out;
}

}  // namespace g2n::io
