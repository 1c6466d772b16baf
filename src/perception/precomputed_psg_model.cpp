#include "g2n/perception/precomputed_psg_model.hpp"

#include <cctype>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "g2n/io/atomic_file.hpp"
#include "g2n/io/box_masks.hpp"
#include "g2n/io/coco_panoptic.hpp"
#include "g2n/io/kitti.hpp"
#include "g2n/io/openpsg.hpp"
#include "g2n/io/psg_annotations.hpp"

namespace g2n::perception {

namespace fs = std::filesystem;

namespace {

std::optional<KeyframeId> frameNumber(const fs::path& file) {
  const std::string stem = file.stem().string();
  std::size_t b = stem.size();
  while (b > 0 && std::isdigit(static_cast<unsigned char>(stem[b - 1]))) --b;
  if (b == stem.size() || stem.size() - b > 18) return std::nullopt;
  return static_cast<KeyframeId>(std::stoull(stem.substr(b)));
}

KeyframeId requireFrameNumber(const fs::path& file, const fs::path& listed_in) {
  const auto n = frameNumber(file);
  if (!n) {
    throw std::runtime_error(listed_in.string() + ": '" + file.string() +
                             "' has no frame number in its name (files are matched to keyframes "
                             "by the trailing digits: 000042.png is keyframe 42)");
  }
  return *n;
}

void addEntry(std::map<KeyframeId, PrecomputedPsgModel::Entry>& entries, KeyframeId id,
              PrecomputedPsgModel::Entry e, const fs::path& listed_in) {
  if (entries.count(id) > 0) {
    throw std::runtime_error(listed_in.string() + ": two graphs for keyframe " +
                             std::to_string(id) + ": " + entries[id].file.string() + " and " +
                             e.file.string());
  }
  entries.emplace(id, std::move(e));
}

}  // namespace

PrecomputedPsgModel::PrecomputedPsgModel(std::string name, std::map<KeyframeId, Entry> entries)
    : name_(std::move(name)), entries_(std::move(entries)) {}

PanopticGraph2D PrecomputedPsgModel::infer(const Keyframe& kf) {
  const auto it = entries_.find(kf.id);
  if (it == entries_.end()) {
    throw std::runtime_error(name_ + ": no 2D scene graph for keyframe " + std::to_string(kf.id) +
                             " (" + std::to_string(entries_.size()) +
                             " graphs; files are matched by the number in their name)");
  }
  PanopticGraph2D g = it->second.load(kf);
  if (!kf.rgb.empty() && !g.segment_ids.sameSize(kf.rgb)) {
    throw std::runtime_error(
        it->second.file.string() + ": panoptic image is " + std::to_string(g.segment_ids.width()) +
        "x" + std::to_string(g.segment_ids.height()) + ", keyframe " + std::to_string(kf.id) +
        "'s image is " + std::to_string(kf.rgb.width()) + "x" + std::to_string(kf.rgb.height()));
  }
  return g;
}

std::unique_ptr<PrecomputedPsgModel> openCocoPanopticFiles(
    const fs::path& json, const fs::path& png_dir, const LabelSpace& labels,
    const std::optional<fs::path>& categories_json) {
  auto file = std::make_shared<io::CocoPanopticFile>(
      io::readCocoPanopticJson(json, labels, categories_json));
  std::map<KeyframeId, PrecomputedPsgModel::Entry> entries;
  for (std::size_t i = 0; i < file->annotations.size(); ++i) {
    const auto& ann = file->annotations[i];
    const fs::path png = png_dir / ann.file_name;
    addEntry(entries, requireFrameNumber(ann.file_name, json),
             {png,
              [file, i, png_dir, &labels](const Keyframe&) {
                return io::loadCocoPanopticGraph(file->annotations[i], png_dir, labels);
              }},
             json);
  }
  return std::make_unique<PrecomputedPsgModel>("coco-panoptic:" + json.string(),
                                               std::move(entries));
}

std::unique_ptr<PrecomputedPsgModel> openPsgAnnotationFiles(const fs::path& psg_json,
                                                            const fs::path& seg_root,
                                                            const LabelSpace& labels) {
  auto file = std::make_shared<io::PsgAnnotationFile>(io::readPsgAnnotations(psg_json, labels));
  std::map<KeyframeId, PrecomputedPsgModel::Entry> entries;
  for (std::size_t i = 0; i < file->records.size(); ++i) {
    const auto& rec = file->records[i];
    addEntry(entries, requireFrameNumber(rec.pan_seg_file_name, psg_json),
             {seg_root / rec.pan_seg_file_name,
              [file, i, seg_root, psg_json, &labels](const Keyframe&) {
                return io::loadPsgRecordGraph(file->records[i], seg_root, labels, psg_json);
              }},
             psg_json);
  }
  return std::make_unique<PrecomputedPsgModel>("psg:" + psg_json.string(), std::move(entries));
}

std::unique_ptr<PrecomputedPsgModel> openOpenPsgPredictions(const fs::path& dir,
                                                            const LabelSpace& labels,
                                                            std::size_t max_relations) {
  const fs::path rel = dir / "relation.json";
  if (!fs::exists(rel))
    throw std::runtime_error(rel.string() + ": file not found (OpenPSG layout)");
  auto preds = std::make_shared<std::vector<io::OpenPsgPrediction>>(
      io::readOpenPsgPredictions(rel, labels, max_relations));
  std::map<KeyframeId, PrecomputedPsgModel::Entry> entries;
  for (std::size_t i = 0; i < preds->size(); ++i) {
    const auto& p = (*preds)[i];
    addEntry(entries, requireFrameNumber(p.pan_seg_file_name, rel),
             {dir / "panseg" / p.pan_seg_file_name,
              [preds, i, dir, &labels](const Keyframe&) {
                return io::loadOpenPsgGraph((*preds)[i], dir / "panseg", labels);
              }},
             rel);
  }
  return std::make_unique<PrecomputedPsgModel>("openpsg:" + dir.string(), std::move(entries));
}

std::unique_ptr<PrecomputedPsgModel> openBoxFiles(const fs::path& dir, const LabelSpace& labels) {
  if (!fs::is_directory(dir))
    throw std::runtime_error(dir.string() + ": not a folder of box files");
  std::map<KeyframeId, PrecomputedPsgModel::Entry> entries;
  for (const auto& e : fs::directory_iterator(dir)) {
    const fs::path f = e.path();
    const std::string ext = f.extension().string();
    if (!e.is_regular_file() || (ext != ".txt" && ext != ".json")) continue;
    const bool kitti = ext == ".txt";
    addEntry(entries, requireFrameNumber(f.filename(), dir),
             {f,
              [f, kitti, &labels](const Keyframe& kf) {
                if (kf.rgb.empty()) {
                  throw std::runtime_error(f.string() +
                                           ": boxes need the keyframe's image size, but the "
                                           "keyframe has no image");
                }
                const auto boxes = kitti ? io::kittiLabelBoxes(io::kitti::readLabels(f), labels)
                                         : io::readDetectionsJson(f, labels);
                try {
                  return io::rasterizeBoxes(boxes, kf.rgb.width(), kf.rgb.height(), labels);
                } catch (const std::invalid_argument& err) {
                  throw std::runtime_error(f.string() + ": " + err.what());
                }
              }},
             dir);
  }
  if (entries.empty()) {
    throw std::runtime_error(dir.string() +
                             ": no NNNNNN.txt (KITTI label_2) or NNNNNN.json box files");
  }
  return std::make_unique<PrecomputedPsgModel>("boxes:" + dir.string(), std::move(entries));
}

std::unique_ptr<PrecomputedPsgModel> openPsgFiles(const fs::path& path, const std::string& kind,
                                                  const LabelSpace& labels) {
  if (!fs::exists(path)) throw std::runtime_error(path.string() + ": not found");
  std::string k = kind;
  if (k == "auto") {
    if (fs::is_directory(path)) {
      k = fs::exists(path / "relation.json") ? "openpsg" : "boxes";
    } else {
      nlohmann::json j;
      try {
        j = nlohmann::json::parse(io::readFile(path));
      } catch (const nlohmann::json::parse_error& e) {
        throw std::runtime_error(path.string() + ": malformed JSON: " + e.what());
      }
      if (j.is_object() && j.contains("annotations") && j.contains("categories")) {
        k = "coco";
      } else if (j.is_object() && j.contains("data")) {
        k = "psg";
      } else {
        throw std::runtime_error(path.string() +
                                 ": not a COCO panoptic JSON (annotations + categories) nor a PSG "
                                 "JSON (data); say which with the kind");
      }
    }
  }
  if (k == "openpsg") return openOpenPsgPredictions(path, labels);
  if (k == "boxes") return openBoxFiles(path, labels);
  if (k == "coco") {
    fs::path png_dir = path.parent_path() / path.stem();
    if (!fs::is_directory(png_dir)) png_dir = path.parent_path();
    return openCocoPanopticFiles(path, png_dir, labels);
  }
  if (k == "psg") return openPsgAnnotationFiles(path, path.parent_path(), labels);
  throw std::invalid_argument("unknown 2D graph file kind '" + kind +
                              "' (known: auto, coco, psg, openpsg, boxes)");
}

}  // namespace g2n::perception
