#pragma once
// The 2D panoptic scene graph network seen by the pipeline (DESIGN.md §1): one keyframe in, one
// PanopticGraph2D (segment image, segments, relations; PSG conventions) out. Backends: files
// made beforehand (precomputed_psg_model.hpp) and a TorchScript network
// (torchscript_psg_model.hpp).

#include <string>

#include "g2n/core/keyframe.hpp"
#include "g2n/core/panoptic_graph.hpp"

namespace g2n::perception {

class PsgModel {
 public:
  virtual ~PsgModel() = default;
  // What produced the graphs, for logs and run summaries ("torchscript:model.pt").
  virtual std::string name() const = 0;
  // The 2D graph of `kf` (its segment image has the keyframe image's size). Throws
  // std::runtime_error naming the model / file when it cannot produce one.
  virtual PanopticGraph2D infer(const Keyframe& kf) = 0;
};

}  // namespace g2n::perception
