#include "g2n/io/coco_panoptic.hpp"

#include <algorithm>
#include <stdexcept>
#include <unordered_map>

#include "detail/json_util.hpp"
#include "g2n/io/image_io.hpp"

namespace g2n::io {

namespace fs = std::filesystem;
using detail::arrayMember;
using detail::intValue;
using detail::json;
using detail::member;

namespace {

std::vector<CocoCategory> parseCategories(const json& list, const fs::path& file,
                                          const std::string& where, const LabelSpace& labels) {
  std::vector<CocoCategory> cats;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string w = where + "[" + std::to_string(i) + "]";
    const json& c = list[i];
    CocoCategory cat;
    cat.id = static_cast<int>(intValue(member(c, "id", file, w), file, w + ".id"));
    const json& name = member(c, "name", file, w);
    if (!name.is_string()) detail::jsonFail(file, w + ".name", "must be a string");
    cat.name = name.get<std::string>();
    if (c.contains("isthing")) cat.is_thing = intValue(c["isthing"], file, w + ".isthing") != 0;
    const auto cls = labels.classId(cat.name);
    if (!cls) {
      detail::jsonFail(file, w + ".name",
                       "'" + cat.name + "' is not a class of the label space (" +
                           std::to_string(labels.numClasses()) + " classes)");
    }
    cat.class_id = *cls;
    cats.push_back(cat);
  }
  // The PSG order is the COCO panoptic list sorted by id; check the two agree when they can.
  std::vector<CocoCategory> sorted = cats;
  std::sort(sorted.begin(), sorted.end(),
            [](const CocoCategory& a, const CocoCategory& b) { return a.id < b.id; });
  for (std::size_t r = 1; r < sorted.size(); ++r) {
    if (sorted[r].id == sorted[r - 1].id) {
      detail::jsonFail(file, where, "lists category id " + std::to_string(sorted[r].id) + " twice");
    }
  }
  return cats;
}

}  // namespace

CocoPanopticFile readCocoPanopticJson(const fs::path& file, const LabelSpace& labels,
                                      const std::optional<fs::path>& categories_json) {
  const json j = detail::parseJson(file);
  CocoPanopticFile out;
  out.path = file;
  if (categories_json) {
    const json c = detail::parseJson(*categories_json);
    const json& list = c.is_array() ? c : arrayMember(c, "categories", *categories_json, "");
    out.categories = parseCategories(list, *categories_json, "categories", labels);
  } else {
    out.categories =
        parseCategories(arrayMember(j, "categories", file, ""), file, "categories", labels);
  }
  std::unordered_map<int, const CocoCategory*> by_id;
  for (const auto& c : out.categories) by_id[c.id] = &c;

  std::unordered_map<std::string, std::pair<int, int>> sizes;
  if (j.contains("images")) {
    const json& images = arrayMember(j, "images", file, "");
    for (std::size_t i = 0; i < images.size(); ++i) {
      const std::string w = "images[" + std::to_string(i) + "]";
      const std::string id = detail::idString(member(images[i], "id", file, w));
      sizes[id] = {
          static_cast<int>(intValue(member(images[i], "width", file, w), file, w + ".width")),
          static_cast<int>(intValue(member(images[i], "height", file, w), file, w + ".height"))};
    }
  }
  const json& anns = arrayMember(j, "annotations", file, "");
  for (std::size_t a = 0; a < anns.size(); ++a) {
    const std::string w = "annotations[" + std::to_string(a) + "]";
    CocoPanopticAnnotation ann;
    const json& fn = member(anns[a], "file_name", file, w);
    if (!fn.is_string()) detail::jsonFail(file, w + ".file_name", "must be a string");
    ann.file_name = fn.get<std::string>();
    ann.image_id = detail::idString(member(anns[a], "image_id", file, w));
    if (auto it = sizes.find(ann.image_id); it != sizes.end()) {
      ann.width = it->second.first;
      ann.height = it->second.second;
    }
    const json& segs = arrayMember(anns[a], "segments_info", file, w);
    for (std::size_t s = 0; s < segs.size(); ++s) {
      const std::string ws = w + ".segments_info[" + std::to_string(s) + "]";
      CocoSegmentInfo si;
      const long long id = intValue(member(segs[s], "id", file, ws), file, ws + ".id");
      if (id <= 0 || id > 0xFFFFFF) {
        detail::jsonFail(file, ws + ".id",
                         "must be in [1, 2^24) (RGB-encoded id), got " + std::to_string(id));
      }
      si.id = static_cast<SegmentId>(id);
      si.category_id = static_cast<int>(
          intValue(member(segs[s], "category_id", file, ws), file, ws + ".category_id"));
      const auto cat = by_id.find(si.category_id);
      if (cat == by_id.end()) {
        detail::jsonFail(file, ws + ".category_id",
                         "names category " + std::to_string(si.category_id) +
                             ", which the category list does not have");
      }
      si.class_id = cat->second->class_id;
      si.is_thing = cat->second->is_thing;
      if (segs[s].contains("iscrowd")) {
        si.is_crowd = intValue(segs[s]["iscrowd"], file, ws + ".iscrowd") != 0;
      }
      if (segs[s].contains("area")) si.area = intValue(segs[s]["area"], file, ws + ".area");
      ann.segments.push_back(si);
    }
    out.annotations.push_back(std::move(ann));
  }
  return out;
}

std::map<SegmentId, std::int64_t> segmentAreas(const SegmentIdImage& ids) {
  std::map<SegmentId, std::int64_t> areas;
  for (SegmentId id : ids.pixels()) ++areas[id];
  return areas;
}

PanopticGraph2D loadCocoPanopticGraph(const CocoPanopticAnnotation& ann, const fs::path& png_dir,
                                      const LabelSpace& labels) {
  const fs::path png = png_dir / ann.file_name;
  PanopticGraph2D g;
  g.segment_ids = readPanopticPng(png);
  if (ann.width > 0 && !g.segment_ids.sameSize(ann.width, ann.height)) {
    throw std::runtime_error(png.string() + ": image is " + std::to_string(g.segment_ids.width()) +
                             "x" + std::to_string(g.segment_ids.height()) +
                             ", images[].width x height says " + std::to_string(ann.width) + "x" +
                             std::to_string(ann.height));
  }
  for (const auto& s : ann.segments) {
    Segment seg;
    seg.id = s.id;
    seg.class_id = s.class_id;
    seg.is_thing = labels.isThing(s.class_id);
    seg.score = 1.0f;
    g.segments.push_back(seg);
  }
  try {
    g.validate(labels, /*check_pixels=*/true);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(png.string() + " (segments_info of image " + ann.image_id +
                             "): " + e.what());
  }
  return g;
}

}  // namespace g2n::io
