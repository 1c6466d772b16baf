#include "g2n/io/openpsg.hpp"

#include <stdexcept>

#include "detail/json_util.hpp"
#include "g2n/io/image_io.hpp"

namespace g2n::io {

namespace fs = std::filesystem;
using detail::arrayMember;
using detail::intValue;
using detail::json;
using detail::member;

std::vector<OpenPsgPrediction> readOpenPsgPredictions(const fs::path& file,
                                                      const LabelSpace& labels,
                                                      std::size_t max_relations) {
  const json j = detail::parseJson(file);
  if (!j.is_array()) detail::jsonFail(file, "(top level)", "must be a list, one entry per image");
  std::vector<OpenPsgPrediction> out;
  for (std::size_t i = 0; i < j.size(); ++i) {
    // (built by append: GCC 12 warns falsely on "literal" + std::string here, -Wrestrict)
    std::string w = "[";
    w += std::to_string(i) + "]";
    OpenPsgPrediction p;
    const json& pan = member(j[i], "pan_seg_file_name", file, w);
    if (!pan.is_string()) detail::jsonFail(file, w + ".pan_seg_file_name", "must be a string");
    p.pan_seg_file_name = pan.get<std::string>();
    const json& segs = arrayMember(j[i], "segments_info", file, w);
    for (std::size_t s = 0; s < segs.size(); ++s) {
      const std::string ws = w + ".segments_info[" + std::to_string(s) + "]";
      Segment seg;
      const long long id = intValue(member(segs[s], "id", file, ws), file, ws + ".id");
      if (id <= 0 || id > 0xFFFFFF) detail::jsonFail(file, ws + ".id", "must be in [1, 2^24)");
      seg.id = static_cast<SegmentId>(id);
      const long long c1 =
          intValue(member(segs[s], "category_id", file, ws), file, ws + ".category_id");
      if (c1 < 1 || c1 > static_cast<long long>(labels.numClasses())) {
        detail::jsonFail(file, ws + ".category_id",
                         "is " + std::to_string(c1) + "; OpenPSG labels are 1-based, expected 1.." +
                             std::to_string(labels.numClasses()));
      }
      seg.class_id = static_cast<ClassId>(c1 - 1);
      seg.is_thing = labels.isThing(seg.class_id);
      seg.score = 1.0f;
      p.segments.push_back(seg);
    }
    const json& rels = arrayMember(j[i], "relations", file, w);
    for (std::size_t k = 0; k < rels.size(); ++k) {
      if (max_relations > 0 && p.relations.size() >= max_relations) break;
      const std::string wr = w + ".relations[" + std::to_string(k) + "]";
      if (!rels[k].is_array() || rels[k].size() != 3) {
        detail::jsonFail(file, wr, "must be [subject_idx, object_idx, predicate]");
      }
      const long long s = intValue(rels[k][0], file, wr + "[0]");
      const long long o = intValue(rels[k][1], file, wr + "[1]");
      const long long p1 = intValue(rels[k][2], file, wr + "[2]");
      const auto n = static_cast<long long>(p.segments.size());
      if (s < 0 || s >= n || o < 0 || o >= n) {
        detail::jsonFail(file, wr,
                         "indexes a segment outside segments_info (" + std::to_string(n) +
                             " segments, 0-based)");
      }
      if (p1 < 1 || p1 > static_cast<long long>(labels.numPredicates())) {
        detail::jsonFail(file, wr + "[2]",
                         "predicate " + std::to_string(p1) +
                             "; OpenPSG predicates are 1-based "
                             "(0 = no relation), expected 1.." +
                             std::to_string(labels.numPredicates()));
      }
      Relation2D r;
      r.subject = static_cast<std::size_t>(s);
      r.object = static_cast<std::size_t>(o);
      r.predicate = static_cast<PredicateId>(p1 - 1);
      r.score = 1.0f;
      p.relations.push_back(r);
    }
    out.push_back(std::move(p));
  }
  return out;
}

PanopticGraph2D loadOpenPsgGraph(const OpenPsgPrediction& p, const fs::path& panseg_dir,
                                 const LabelSpace& labels) {
  const fs::path png = panseg_dir / p.pan_seg_file_name;
  PanopticGraph2D g;
  g.segment_ids = readPanopticPng(png);
  g.segments = p.segments;
  g.relations = p.relations;
  try {
    g.validate(labels, true);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(png.string() + ": " + e.what());
  }
  return g;
}

}  // namespace g2n::io
