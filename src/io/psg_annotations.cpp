#include "g2n/io/psg_annotations.hpp"

#include <stdexcept>

#include "detail/json_util.hpp"
#include "g2n/io/image_io.hpp"

namespace g2n::io {

namespace fs = std::filesystem;
using detail::arrayMember;
using detail::intValue;
using detail::json;
using detail::member;

namespace {

// Index remap from the file's own name list onto the label space (identity when absent).
std::vector<std::int32_t> remapByName(const json& j, const char* key, const fs::path& file,
                                      bool predicates, const LabelSpace& labels) {
  std::vector<std::int32_t> map;
  if (!j.contains(key)) return map;
  const json& list = arrayMember(j, key, file, "");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string w = std::string(key) + "[" + std::to_string(i) + "]";
    if (!list[i].is_string()) detail::jsonFail(file, w, "must be a string");
    const std::string name = list[i].get<std::string>();
    const auto id = predicates ? labels.predicateId(name) : labels.classId(name);
    if (!id) {
      detail::jsonFail(file, w,
                       "'" + name + "' is not a " +
                           std::string(predicates ? "predicate" : "class") + " of the label space");
    }
    map.push_back(*id);
  }
  return map;
}

}  // namespace

PsgAnnotationFile readPsgAnnotations(const fs::path& file, const LabelSpace& labels) {
  const json j = detail::parseJson(file);
  PsgAnnotationFile out;
  out.path = file;
  std::vector<std::int32_t> class_map;
  if (j.contains("thing_classes") || j.contains("stuff_classes")) {
    class_map = remapByName(j, "thing_classes", file, false, labels);
    const auto stuff = remapByName(j, "stuff_classes", file, false, labels);
    class_map.insert(class_map.end(), stuff.begin(), stuff.end());
  }
  const std::vector<std::int32_t> pred_map =
      remapByName(j, "predicate_classes", file, true, labels);
  if (j.contains("test_image_ids")) {
    for (const auto& id : arrayMember(j, "test_image_ids", file, "")) {
      out.test_image_ids.push_back(detail::idString(id));
    }
  }
  const json& data = arrayMember(j, "data", file, "");
  for (std::size_t r = 0; r < data.size(); ++r) {
    const std::string w = "data[" + std::to_string(r) + "]";
    const json& d = data[r];
    PsgRecord rec;
    rec.image_id = detail::idString(member(d, "image_id", file, w));
    if (d.contains("file_name") && d["file_name"].is_string()) rec.file_name = d["file_name"];
    const json& pan = member(d, "pan_seg_file_name", file, w);
    if (!pan.is_string()) detail::jsonFail(file, w + ".pan_seg_file_name", "must be a string");
    rec.pan_seg_file_name = pan.get<std::string>();
    if (d.contains("width")) rec.width = static_cast<int>(intValue(d["width"], file, w + ".width"));
    if (d.contains("height")) {
      rec.height = static_cast<int>(intValue(d["height"], file, w + ".height"));
    }
    const json& segs = arrayMember(d, "segments_info", file, w);
    for (std::size_t s = 0; s < segs.size(); ++s) {
      const std::string ws = w + ".segments_info[" + std::to_string(s) + "]";
      Segment seg;
      const long long id = intValue(member(segs[s], "id", file, ws), file, ws + ".id");
      if (id <= 0 || id > 0xFFFFFF) detail::jsonFail(file, ws + ".id", "must be in [1, 2^24)");
      seg.id = static_cast<SegmentId>(id);
      long long c = intValue(member(segs[s], "category_id", file, ws), file, ws + ".category_id");
      if (!class_map.empty()) {
        if (c < 0 || static_cast<std::size_t>(c) >= class_map.size()) {
          detail::jsonFail(file, ws + ".category_id",
                           "is " + std::to_string(c) +
                               ", outside the file's class list (0-based, " +
                               std::to_string(class_map.size()) + " classes)");
        }
        c = class_map[static_cast<std::size_t>(c)];
      } else if (!labels.validClass(static_cast<ClassId>(c))) {
        detail::jsonFail(file, ws + ".category_id",
                         "is " + std::to_string(c) + ", not a 0-based class of the label space (" +
                             std::to_string(labels.numClasses()) + " classes)");
      }
      seg.class_id = static_cast<ClassId>(c);
      seg.is_thing = labels.isThing(seg.class_id);
      seg.score = 1.0f;
      rec.segments.push_back(seg);
      rec.areas.push_back(segs[s].contains("area") ? intValue(segs[s]["area"], file, ws + ".area")
                                                   : 0);
    }
    if (d.contains("relations")) {
      const json& rels = arrayMember(d, "relations", file, w);
      for (std::size_t k = 0; k < rels.size(); ++k) {
        const std::string wr = w + ".relations[" + std::to_string(k) + "]";
        if (!rels[k].is_array() || rels[k].size() < 3) {
          detail::jsonFail(file, wr, "must be [subject_idx, object_idx, predicate_idx]");
        }
        Relation2D rel;
        const long long s = intValue(rels[k][0], file, wr + "[0]");
        const long long o = intValue(rels[k][1], file, wr + "[1]");
        long long p = intValue(rels[k][2], file, wr + "[2]");
        const auto n = static_cast<long long>(rec.segments.size());
        if (s < 0 || s >= n || o < 0 || o >= n) {
          detail::jsonFail(file, wr,
                           "indexes segment " + std::to_string(s < 0 || s >= n ? s : o) +
                               " but segments_info has " + std::to_string(n) + " (0-based)");
        }
        if (!pred_map.empty()) {
          if (p < 0 || static_cast<std::size_t>(p) >= pred_map.size()) {
            detail::jsonFail(
                file, wr + "[2]",
                "predicate " + std::to_string(p) + " outside predicate_classes (0-based)");
          }
          p = pred_map[static_cast<std::size_t>(p)];
        } else if (!labels.validPredicate(static_cast<PredicateId>(p))) {
          detail::jsonFail(
              file, wr + "[2]",
              "predicate " + std::to_string(p) + " is not a 0-based predicate of the label space");
        }
        rel.subject = static_cast<std::size_t>(s);
        rel.object = static_cast<std::size_t>(o);
        rel.predicate = static_cast<PredicateId>(p);
        rel.score = rels[k].size() > 3
                        ? static_cast<float>(detail::numberValue(rels[k][3], file, wr + "[3]"))
                        : 1.0f;
        rec.relations.push_back(rel);
      }
    }
    out.records.push_back(std::move(rec));
  }
  return out;
}

PanopticGraph2D loadPsgRecordGraph(const PsgRecord& record, const fs::path& seg_root,
                                   const LabelSpace& labels, const fs::path& file) {
  const fs::path png = seg_root / record.pan_seg_file_name;
  PanopticGraph2D g;
  g.segment_ids = readPanopticPng(png);
  if (record.width > 0 && record.height > 0 &&
      !g.segment_ids.sameSize(record.width, record.height)) {
    throw std::runtime_error(png.string() + ": image is " + std::to_string(g.segment_ids.width()) +
                             "x" + std::to_string(g.segment_ids.height()) + ", record " +
                             record.image_id + " of " + file.string() + " says width x height " +
                             std::to_string(record.width) + "x" + std::to_string(record.height));
  }
  g.segments = record.segments;
  g.relations = record.relations;
  try {
    g.validate(labels, true);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(png.string() + " (record " + record.image_id + "): " + e.what());
  }
  return g;
}

}  // namespace g2n::io
