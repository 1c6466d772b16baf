// The TorchScript backend. Compiled against LibTorch only when CMake found it (G2N_HAVE_TORCH);
// otherwise the factory says so.
#include "g2n/perception/torchscript_psg_model.hpp"

#include <stdexcept>

#ifdef G2N_HAVE_TORCH
#include <torch/script.h>
#include <torch/torch.h>
// GCC 12 flags LibTorch's own inlined IValue code (ivalue_inl.h) with -Wnull-dereference.
#pragma GCC diagnostic ignored "-Wnull-dereference"
#endif

namespace g2n::perception {

#ifdef G2N_HAVE_TORCH

namespace {

std::string shapeOf(const at::Tensor& t) {
  std::string s = "[";
  for (std::int64_t d = 0; d < t.dim(); ++d) {
    if (d > 0) s += ",";
    s += std::to_string(t.size(d));
  }
  return s + "]";
}

class TorchScriptPsgModel : public PsgModel {
 public:
  TorchScriptPsgModel(const TorchScriptPsgConfig& config, const LabelSpace& labels)
      : config_(config), labels_(labels), source_(config.model_path.string()) {
    config_.validate();
    if (config_.num_threads > 0) torch::set_num_threads(config_.num_threads);
    try {
      module_ = torch::jit::load(config_.model_path.string(), torch::kCPU);
    } catch (const c10::Error& e) {
      throw std::runtime_error(source_ +
                               ": cannot load TorchScript model: " + e.what_without_backtrace());
    } catch (const std::exception& e) {
      throw std::runtime_error(source_ + ": cannot load TorchScript model: " + e.what());
    }
    module_.eval();
  }

  std::string name() const override { return "torchscript:" + source_; }

  PanopticGraph2D infer(const Keyframe& kf) override {
    if (kf.rgb.empty()) {
      throw std::runtime_error(source_ + ": keyframe " + std::to_string(kf.id) +
                               " has no colour image to run the network on");
    }
    const int W = kf.rgb.width(), H = kf.rgb.height();
    at::Tensor input = torch::empty({1, 3, H, W}, torch::kFloat32);
    float* data = input.data_ptr<float>();
    const std::size_t plane = static_cast<std::size_t>(W) * static_cast<std::size_t>(H);
    const Rgb8* px = kf.rgb.data();
    float scale[3], shift[3];
    for (int c = 0; c < 3; ++c) {
      scale[c] = 1.0f / config_.stddev[static_cast<std::size_t>(c)];
      shift[c] = -config_.mean[static_cast<std::size_t>(c)] * scale[c];
    }
    for (std::size_t i = 0; i < plane; ++i) {
      data[i] = px[i].r * scale[0] + shift[0];
      data[plane + i] = px[i].g * scale[1] + shift[1];
      data[2 * plane + i] = px[i].b * scale[2] + shift[2];
    }
    c10::IValue result;
    {
      torch::NoGradGuard no_grad;
      try {
        result = module_.forward({input});
      } catch (const c10::Error& e) {
        throw std::runtime_error(source_ + ": forward() failed: " + e.what_without_backtrace());
      }
    }
    return decodePsgOutputs(read(result, H, W), config_, labels_, source_);
  }

 private:
  at::Tensor field(const c10::IValue& result, std::size_t index, const char* key) const {
    c10::IValue v;
    if (result.isTuple()) {
      const auto& elems = result.toTupleRef().elements();
      if (elems.size() != 5) {
        throw std::runtime_error(source_ + ": output tuple has " + std::to_string(elems.size()) +
                                 " elements, the contract has 5 (panoptic, segment_classes, "
                                 "segment_scores, relations, relation_scores)");
      }
      v = elems[index];
    } else if (result.isGenericDict()) {
      const auto dict = result.toGenericDict();
      const auto it = dict.find(c10::IValue(std::string(key)));
      if (it == dict.end()) {
        throw std::runtime_error(source_ + ": output dict has no key '" + key + "'");
      }
      v = it->value();
    } else {
      throw std::runtime_error(source_ + ": output must be a tuple of 5 tensors or a dict, got " +
                               result.tagKind());
    }
    if (!v.isTensor()) {
      throw std::runtime_error(source_ + ": output '" + key + "' is not a tensor (" + v.tagKind() +
                               ")");
    }
    return v.toTensor().to(torch::kCPU).contiguous();
  }

  void requireShape(const at::Tensor& t, const char* key, std::vector<std::int64_t> shape,
                    const std::string& want) const {
    bool ok = t.dim() == static_cast<std::int64_t>(shape.size());
    for (std::size_t d = 0; ok && d < shape.size(); ++d) {
      if (shape[d] >= 0 && t.size(static_cast<std::int64_t>(d)) != shape[d]) ok = false;
    }
    if (!ok) {
      throw std::runtime_error(source_ + ": output '" + key + "' must have shape " + want +
                               ", got " + shapeOf(t));
    }
  }

  void requireIntegral(const at::Tensor& t, const char* key) const {
    if (at::isFloatingType(t.scalar_type()) || t.scalar_type() == at::kBool) {
      throw std::runtime_error(source_ + ": output '" + key + "' must be an integer tensor, got " +
                               std::string(c10::toString(t.scalar_type())));
    }
  }

  PsgNetworkOutputs read(const c10::IValue& result, int H, int W) const {
    const at::Tensor pan = field(result, 0, "panoptic");
    const at::Tensor cls = field(result, 1, "segment_classes");
    const at::Tensor scr = field(result, 2, "segment_scores");
    const at::Tensor rel = field(result, 3, "relations");
    const at::Tensor rsc = field(result, 4, "relation_scores");
    requireShape(
        pan, "panoptic", {H, W},
        "[H,W] = [" + std::to_string(H) + "," + std::to_string(W) + "] (the input's size)");
    requireIntegral(pan, "panoptic");
    requireShape(cls, "segment_classes", {-1}, "[N]");
    requireIntegral(cls, "segment_classes");
    requireShape(scr, "segment_scores", {cls.size(0)},
                 "[N] with N = " + std::to_string(cls.size(0)));
    requireShape(rel, "relations", {-1, 3}, "[M,3]");
    requireIntegral(rel, "relations");
    requireShape(rsc, "relation_scores", {rel.size(0)},
                 "[M] with M = " + std::to_string(rel.size(0)));
    PsgNetworkOutputs out;
    out.width = W;
    out.height = H;
    const at::Tensor pan64 = pan.to(torch::kInt64).contiguous();
    out.panoptic.assign(pan64.data_ptr<std::int64_t>(),
                        pan64.data_ptr<std::int64_t>() + pan64.numel());
    const at::Tensor cls64 = cls.to(torch::kInt64).contiguous();
    out.segment_classes.assign(cls64.data_ptr<std::int64_t>(),
                               cls64.data_ptr<std::int64_t>() + cls64.numel());
    const at::Tensor scr32 = scr.to(torch::kFloat32).contiguous();
    out.segment_scores.assign(scr32.data_ptr<float>(), scr32.data_ptr<float>() + scr32.numel());
    const at::Tensor rel64 = rel.to(torch::kInt64).contiguous();
    const std::int64_t* r = rel64.data_ptr<std::int64_t>();
    for (std::int64_t m = 0; m < rel64.size(0); ++m)
      out.relations.push_back({r[3 * m], r[3 * m + 1], r[3 * m + 2]});
    const at::Tensor rsc32 = rsc.to(torch::kFloat32).contiguous();
    out.relation_scores.assign(rsc32.data_ptr<float>(), rsc32.data_ptr<float>() + rsc32.numel());
    return out;
  }

  TorchScriptPsgConfig config_;
  const LabelSpace& labels_;
  std::string source_;
  torch::jit::script::Module module_;
};

}  // namespace

bool torchScriptBackendAvailable() { return true; }

std::unique_ptr<PsgModel> makeTorchScriptPsgModel(const TorchScriptPsgConfig& config,
                                                  const LabelSpace& labels) {
  return std::make_unique<TorchScriptPsgModel>(config, labels);
}

#else  // !G2N_HAVE_TORCH

bool torchScriptBackendAvailable() { return false; }

std::unique_ptr<PsgModel> makeTorchScriptPsgModel(const TorchScriptPsgConfig& config,
                                                  const LabelSpace&) {
  throw std::runtime_error(config.model_path.string() +
                           ": graph2nav was built without LibTorch, so it cannot run TorchScript "
                           "models (install libtorch-dev and rebuild; CMake reports 'LibTorch "
                           "found' when it is used)");
}

#endif

}  // namespace g2n::perception
