#pragma once
// A trained 2D panoptic scene graph network as a TorchScript file, run on the CPU with LibTorch.
// The I/O contract is docs/psg_torchscript.md:
//   input   float32 [1, 3, H, W], RGB, normalised (pixel - mean) / std with pixel in 0..255
//   output  a tuple (panoptic, segment_classes, segment_scores, relations, relation_scores) or a
//           dict with those keys:
//             panoptic         integer [H, W]: 0 = void, k >= 1 = segment k-1
//             segment_classes  integer [N], 0-based classes of the label space
//             segment_scores   float [N] in [0, 1]
//             relations        integer [M, 3]: subject segment, object segment (0-based),
//                              predicate (0-based)
//             relation_scores  float [M] in [0, 1]
// Segments under the score threshold become void (with their relations); relations under theirs
// are dropped; at most max_relations are kept, best first.
//
// Built only when CMake finds LibTorch (G2N_HAVE_TORCH); otherwise makeTorchScriptPsgModel throws
// "graph2nav was built without LibTorch".

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "g2n/core/label_space.hpp"
#include "g2n/perception/psg_model.hpp"

namespace g2n::perception {

struct TorchScriptPsgConfig {
  std::filesystem::path model_path;
  // Per-channel normalisation in 0..255 pixel units (the mmdet / OpenPSG defaults).
  std::array<float, 3> mean = {123.675f, 116.28f, 103.53f};
  std::array<float, 3> stddev = {58.395f, 57.12f, 57.375f};
  float segment_score_threshold = 0.3f;
  float relation_score_threshold = 0.1f;
  std::size_t max_relations = 100;
  int num_threads = 0;  // intra-op threads; 0 = LibTorch's default

  void validate() const;  // throws std::invalid_argument naming the field
};

// The network's outputs as plain arrays (what the backend reads out of the tensors).
struct PsgNetworkOutputs {
  int width = 0;
  int height = 0;
  std::vector<std::int64_t> panoptic;  // H*W, row-major
  std::vector<std::int64_t> segment_classes;
  std::vector<float> segment_scores;
  std::vector<std::array<std::int64_t, 3>> relations;
  std::vector<float> relation_scores;
};

// Applies the contract's checks and the thresholds. Throws std::runtime_error starting with
// `source` and naming the output field that is wrong (sizes that disagree, classes / predicates
// outside the label space, pixel ids without a segment, NaN scores).
PanopticGraph2D decodePsgOutputs(const PsgNetworkOutputs& out, const TorchScriptPsgConfig& config,
                                 const LabelSpace& labels, const std::string& source);

// True when this build has the LibTorch backend.
bool torchScriptBackendAvailable();

// Loads config.model_path. Throws std::runtime_error naming the file when it cannot be loaded,
// or saying that graph2nav was built without LibTorch.
std::unique_ptr<PsgModel> makeTorchScriptPsgModel(const TorchScriptPsgConfig& config,
                                                  const LabelSpace& labels = LabelSpace::psg());

}  // namespace g2n::perception
