#pragma once
// PsgModel backends over 2D scene graph files made beforehand. Files are matched to keyframes by
// number: the trailing digits of the panoptic PNG's (or box file's) name are the keyframe id
// (000042.png ↔ keyframe 42; dataset readers number keyframes by their own frame numbers).
//
//   coco:     COCO panoptic JSON + PNG folder (sparse COCO category ids, no relations)
//   psg:      PSG annotation JSON (psg.json style) + PNG folder (0-based labels, relations)
//   openpsg:  OpenPSG prediction folder: relation.json + panseg/*.png (1-based labels)
//   boxes:    folder of per-frame boxes, NNNNNN.txt (KITTI label_2) or NNNNNN.json (detector
//             JSON, see io/box_masks.hpp), rasterised to masks at the keyframe's image size

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "g2n/core/label_space.hpp"
#include "g2n/perception/psg_model.hpp"

namespace g2n::perception {

class PrecomputedPsgModel : public PsgModel {
 public:
  using Loader = std::function<PanopticGraph2D(const Keyframe&)>;
  struct Entry {
    std::filesystem::path file;  // named in errors
    Loader load;
  };
  PrecomputedPsgModel(std::string name, std::map<KeyframeId, Entry> entries);

  std::string name() const override { return name_; }
  // Throws when no file belongs to kf.id, or the file's image size differs from kf.rgb's.
  PanopticGraph2D infer(const Keyframe& kf) override;
  bool has(KeyframeId id) const { return entries_.count(id) > 0; }
  std::size_t size() const { return entries_.size(); }

 private:
  std::string name_;
  std::map<KeyframeId, Entry> entries_;
};

std::unique_ptr<PrecomputedPsgModel> openCocoPanopticFiles(
    const std::filesystem::path& json, const std::filesystem::path& png_dir,
    const LabelSpace& labels = LabelSpace::psg(),
    const std::optional<std::filesystem::path>& categories_json = std::nullopt);
std::unique_ptr<PrecomputedPsgModel> openPsgAnnotationFiles(
    const std::filesystem::path& psg_json, const std::filesystem::path& seg_root,
    const LabelSpace& labels = LabelSpace::psg());
std::unique_ptr<PrecomputedPsgModel> openOpenPsgPredictions(
    const std::filesystem::path& dir, const LabelSpace& labels = LabelSpace::psg(),
    std::size_t max_relations = 0);
std::unique_ptr<PrecomputedPsgModel> openBoxFiles(const std::filesystem::path& dir,
                                                  const LabelSpace& labels = LabelSpace::psg());

// Picks the kind from what `path` is: a folder with relation.json (openpsg), a folder of
// NNNNNN.txt / NNNNNN.json box files (boxes), a JSON with "annotations" + "categories" (coco; PNGs
// in the folder named like the JSON without extension, or beside it) or with "data" (psg; PNGs
// relative to the JSON's folder). `kind` may also name one of coco|psg|openpsg|boxes directly.
std::unique_ptr<PrecomputedPsgModel> openPsgFiles(const std::filesystem::path& path,
                                                  const std::string& kind = "auto",
                                                  const LabelSpace& labels = LabelSpace::psg());

}  // namespace g2n::perception
