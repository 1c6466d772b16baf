#include "g2n/io/run_output.hpp"

#include <nlohmann/json.hpp>

#include "g2n/io/atomic_file.hpp"

namespace g2n::io {

using nlohmann::json;

std::string observationsJsonl(const GraphBuilder& builder) {
  const SceneGraph& graph = builder.graph();
  std::string out;
  for (const auto& [id, r] : builder.keyframes()) {
    auto objectOf = [&](const SegmentRecord& s) -> json {
      if (s.object && graph.findObject(*s.object)) return *s.object;
      return nullptr;
    };
    json segments = json::array();
    for (const auto& s : r.segments) {
      json centroid = nullptr;
      if (s.points > 0) {
        const Vec3 c = r.T_world_sensor * s.centroid_S;
        centroid = {c.x(), c.y(), c.z()};
      }
      segments.push_back({{"segment", s.segment},
                          {"class_id", s.class_id},
                          {"class_id_2d", s.class_2d},
                          {"object", objectOf(s)},
                          {"centroid", centroid},
                          {"points", s.points}});
    }
    json relations = json::array();
    for (const auto& rel : r.relations) {
      relations.push_back({{"subject_object", objectOf(r.segments[rel.subject])},
                           {"object_object", objectOf(r.segments[rel.object])},
                           {"predicate_id", rel.predicate},
                           {"score", rel.score}});
    }
    json line = {
        {"keyframe", id}, {"stamp", r.stamp}, {"segments", segments}, {"relations", relations}};
    out += line.dump();
    out += '\n';
  }
  return out;
}

void writeObservationsJsonl(const std::filesystem::path& file, const GraphBuilder& builder) {
  writeFileAtomic(file, observationsJsonl(builder));
}

}  // namespace g2n::io
