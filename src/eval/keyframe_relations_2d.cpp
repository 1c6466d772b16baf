#include "g2n/eval/keyframe_relations_2d.hpp"

#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "g2n/io/atomic_file.hpp"
#include "g2n/io/json_lines.hpp"
#include "g2n/io/sequence.hpp"

namespace g2n::eval {

namespace {

using json = nlohmann::json;

std::uint64_t asInstance(const json& v, const std::string& where) {
  if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<std::int64_t>() >= 0)) {
    throw std::runtime_error(where + ": expected a non-negative integer, got " + v.dump());
  }
  return v.get<std::uint64_t>();
}

const json& requireArray(const json& j, const char* key, const std::string& where) {
  const auto it = j.find(key);
  if (it == j.end()) throw std::runtime_error(where + key + ": missing");
  if (!it->is_array()) throw std::runtime_error(where + key + ": expected an array");
  return *it;
}

}  // namespace

std::vector<FrameTruth> parseFrameTruth(const std::string& text, const std::string& source_name) {
  std::vector<FrameTruth> out;
  io::forEachJsonLine(text, source_name, [&](const json& j, std::size_t line_no) {
    const std::string where = source_name + ":" + std::to_string(line_no) + ": ";
    if (!j.is_object()) throw std::runtime_error(where + "expected a JSON object");
    FrameTruth f;
    const auto it = j.find("frame");
    if (it == j.end()) throw std::runtime_error(where + "frame: missing");
    f.frame = static_cast<KeyframeId>(asInstance(*it, where + "frame"));
    const json& visible = requireArray(j, "visible", where);
    std::vector<std::uint64_t> visible_order;
    for (std::size_t i = 0; i < visible.size(); ++i) {
      visible_order.push_back(asInstance(visible[i], where + "visible[" + std::to_string(i) + "]"));
      f.visible.insert(visible_order.back());
    }
    if (j.contains("pixels")) {
      const json& pixels = requireArray(j, "pixels", where);
      if (pixels.size() != visible_order.size()) {
        throw std::runtime_error(where + "pixels: has " + std::to_string(pixels.size()) +
                                 " entries but visible has " +
                                 std::to_string(visible_order.size()));
      }
      for (std::size_t i = 0; i < pixels.size(); ++i) {
        const std::uint64_t n = asInstance(pixels[i], where + "pixels[" + std::to_string(i) + "]");
        if (n > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) {
          throw std::runtime_error(where + "pixels[" + std::to_string(i) + "]: too large");
        }
        f.pixels[visible_order[i]] = static_cast<int>(n);
      }
    }
    const json& segments = requireArray(j, "segments", where);
    for (std::size_t i = 0; i < segments.size(); ++i) {
      f.segment_instances.push_back(
          asInstance(segments[i], where + "segments[" + std::to_string(i) + "]"));
    }
    out.push_back(std::move(f));
  });
  return out;
}

std::vector<FrameTruth> readFrameTruth(const std::filesystem::path& file) {
  return parseFrameTruth(io::readFile(file), file.string());
}

KeyframeRelations2D relationsOnInstances(const FrameTruth& truth, const PanopticGraph2D& graph,
                                         const std::string& source_name) {
  if (graph.segments.size() != truth.segment_instances.size()) {
    throw std::runtime_error(source_name + ": frame " + std::to_string(truth.frame) + " has " +
                             std::to_string(graph.segments.size()) +
                             " segments but gt/frames.jsonl lists " +
                             std::to_string(truth.segment_instances.size()));
  }
  KeyframeRelations2D k;
  k.frame = truth.frame;
  k.visible = truth.visible;
  k.pixels = truth.pixels;
  for (const Relation2D& r : graph.relations) {
    k.relations.push_back(InstanceRelation2D{truth.segment_instances.at(r.subject),
                                             truth.segment_instances.at(r.object), r.predicate,
                                             static_cast<double>(r.score)});
  }
  return k;
}

std::optional<std::vector<KeyframeRelations2D>> loadKeyframeRelations2D(
    const std::filesystem::path& sequence_dir, const LabelSpace& labels) {
  const std::filesystem::path file = sequence_dir / "gt" / "frames.jsonl";
  if (!std::filesystem::exists(file)) return std::nullopt;
  std::vector<KeyframeRelations2D> out;
  for (const FrameTruth& f : readFrameTruth(file)) {
    const PanopticGraph2D g = io::readPsgFrame(sequence_dir, f.frame, labels);
    out.push_back(relationsOnInstances(
        f, g, (sequence_dir / "psg" / io::frameFileName(f.frame, "json")).string()));
  }
  return out;
}

}  // namespace g2n::eval
