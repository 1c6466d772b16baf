#include "g2n/eval/observations.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "g2n/io/atomic_file.hpp"
#include "g2n/io/json_lines.hpp"

namespace g2n::eval {

namespace {

using json = nlohmann::json;

struct Where {
  const std::string& source;
  std::size_t line;
  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw std::runtime_error(source + ":" + std::to_string(line) + ": " + field + ": " + what);
  }
};

const json& require(const json& j, const char* key, const std::string& prefix, const Where& w) {
  if (!j.is_object()) w.fail(prefix.empty() ? "line" : prefix, "expected a JSON object");
  const auto it = j.find(key);
  if (it == j.end()) w.fail(prefix + key, "missing");
  return *it;
}

std::uint64_t asUnsigned(const json& v, const std::string& field, const Where& w) {
  if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<std::int64_t>() >= 0)) {
    w.fail(field, "expected a non-negative integer, got " + v.dump());
  }
  return v.get<std::uint64_t>();
}

double asNumber(const json& v, const std::string& field, const Where& w) {
  if (!v.is_number()) w.fail(field, "expected a number, got " + v.dump());
  const double d = v.get<double>();
  if (!std::isfinite(d)) w.fail(field, "not finite");
  return d;
}

std::optional<ObjectId> asObjectRef(const json& v, const std::string& field, const Where& w) {
  if (v.is_null()) return std::nullopt;
  return asUnsigned(v, field, w);
}

}  // namespace

std::vector<KeyframeObservations> parseObservations(const std::string& text,
                                                    const std::string& source_name,
                                                    const LabelSpace& labels) {
  std::vector<KeyframeObservations> out;
  io::forEachJsonLine(text, source_name, [&](const json& j, std::size_t line_no) {
    const Where w{source_name, line_no};
    KeyframeObservations kf;
    kf.keyframe = asUnsigned(require(j, "keyframe", "", w), "keyframe", w);
    if (j.contains("stamp")) kf.stamp = asNumber(j["stamp"], "stamp", w);
    const json& segments = require(j, "segments", "", w);
    if (!segments.is_array()) w.fail("segments", "expected an array");
    for (std::size_t i = 0; i < segments.size(); ++i) {
      const json& s = segments[i];
      const std::string p = "segments[" + std::to_string(i) + "].";
      SegmentObservation seg;
      seg.segment =
          static_cast<std::uint32_t>(asUnsigned(require(s, "segment", p, w), p + "segment", w));
      auto classField = [&](const json& cls, const std::string& field) {
        if (!cls.is_number_integer() || !labels.validClass(cls.get<ClassId>())) {
          w.fail(field, "unknown class id " + cls.dump());
        }
        return cls.get<ClassId>();
      };
      seg.class_id = classField(require(s, "class_id", p, w), p + "class_id");
      seg.class_id_2d = s.contains("class_id_2d") ? classField(s["class_id_2d"], p + "class_id_2d")
                                                  : seg.class_id;
      seg.object = asObjectRef(require(s, "object", p, w), p + "object", w);
      const json& c = require(s, "centroid", p, w);
      if (!c.is_null()) {
        if (!c.is_array() || c.size() != 3) w.fail(p + "centroid", "expected [x, y, z] or null");
        Vec3 centroid;
        for (int k = 0; k < 3; ++k) {
          centroid[k] = asNumber(c[static_cast<std::size_t>(k)], p + "centroid", w);
        }
        seg.centroid = centroid;
      }
      if (s.contains("points")) seg.points = asUnsigned(s["points"], p + "points", w);
      kf.segments.push_back(seg);
    }
    if (j.contains("relations")) {
      const json& rels = j["relations"];
      if (!rels.is_array()) w.fail("relations", "expected an array");
      for (std::size_t i = 0; i < rels.size(); ++i) {
        const json& r = rels[i];
        const std::string p = "relations[" + std::to_string(i) + "].";
        RelationObservation rel;
        rel.subject_object =
            asObjectRef(require(r, "subject_object", p, w), p + "subject_object", w);
        rel.object_object = asObjectRef(require(r, "object_object", p, w), p + "object_object", w);
        const json& pred = require(r, "predicate_id", p, w);
        if (!pred.is_number_integer() || !labels.validPredicate(pred.get<PredicateId>())) {
          w.fail(p + "predicate_id", "unknown predicate id " + pred.dump());
        }
        rel.predicate = pred.get<PredicateId>();
        if (r.contains("score")) rel.score = asNumber(r["score"], p + "score", w);
        kf.relations.push_back(rel);
      }
    }
    out.push_back(std::move(kf));
  });
  return out;
}

std::vector<KeyframeObservations> readObservations(const std::filesystem::path& file,
                                                   const LabelSpace& labels) {
  if (!std::filesystem::exists(file)) {
    throw std::runtime_error(file.string() + ": file not found");
  }
  return parseObservations(io::readFile(file), file.string(), labels);
}

std::string formatObservations(const std::vector<KeyframeObservations>& observations) {
  std::string out;
  auto ref = [](const std::optional<ObjectId>& id) { return id ? json(*id) : json(nullptr); };
  for (const auto& kf : observations) {
    json j;
    j["keyframe"] = kf.keyframe;
    j["stamp"] = kf.stamp;
    j["segments"] = json::array();
    for (const auto& s : kf.segments) {
      j["segments"].push_back(
          {{"segment", s.segment},
           {"class_id", s.class_id},
           {"class_id_2d", s.class_id_2d},
           {"object", ref(s.object)},
           {"centroid",
            s.centroid ? json{s.centroid->x(), s.centroid->y(), s.centroid->z()} : json(nullptr)},
           {"points", s.points}});
    }
    j["relations"] = json::array();
    for (const auto& r : kf.relations) {
      j["relations"].push_back({{"subject_object", ref(r.subject_object)},
                                {"object_object", ref(r.object_object)},
                                {"predicate_id", r.predicate},
                                {"score", r.score}});
    }
    out += j.dump() + "\n";
  }
  return out;
}

void checkObservationsAgainstGraph(const std::vector<KeyframeObservations>& observations,
                                   const SceneGraph& graph, const std::string& source_name) {
  auto check = [&](const std::optional<ObjectId>& id, KeyframeId kf, const std::string& field) {
    if (id && !graph.findObject(*id)) {
      throw std::runtime_error(source_name + ": keyframe " + std::to_string(kf) + ": " + field +
                               ": object " + std::to_string(*id) + " is not in graph.json");
    }
  };
  for (const auto& kf : observations) {
    for (std::size_t i = 0; i < kf.segments.size(); ++i) {
      check(kf.segments[i].object, kf.keyframe, "segments[" + std::to_string(i) + "].object");
    }
    for (std::size_t i = 0; i < kf.relations.size(); ++i) {
      const std::string p = "relations[" + std::to_string(i) + "].";
      check(kf.relations[i].subject_object, kf.keyframe, p + "subject_object");
      check(kf.relations[i].object_object, kf.keyframe, p + "object_object");
    }
  }
}

}  // namespace g2n::eval
