// The TorchScript backend against tiny models that the tests script themselves with LibTorch (no
// weights from outside): outputs, normalisation, thresholds, tuple and dict outputs, and models
// whose outputs break the contract.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "g2n/perception/torchscript_psg_model.hpp"
#include "support/test_support.hpp"

#ifdef G2N_HAVE_TORCH
#include <torch/script.h>
#pragma GCC diagnostic ignored "-Wnull-dereference"  // LibTorch's inlined IValue code, GCC 12
#endif

namespace {

using namespace g2n;
using ::testing::HasSubstr;

using ::g2n::test::errorOf;

#ifdef G2N_HAVE_TORCH

// TorchScript source of a model obeying the contract: segment 1 where the normalised red channel
// is <= 0, segment 2 where it is > 0; classes, scores and one relation given as literals.
std::string modelSource(const std::string& outputs) {
  const auto& L = LabelSpace::psg();
  return R"JIT(
def forward(self, x):
    pan = (x[0, 0] > 0.0).long() + 1
    classes = torch.tensor([)JIT" +
         std::to_string(L.requireClass("person")) + ", " + std::to_string(L.requireClass("chair")) +
         R"JIT(])
    scores = torch.tensor([0.9, self.second_score])
    rels = torch.tensor([[0, 1, )JIT" +
         std::to_string(L.requirePredicate("beside")) + R"JIT(]])
    rel_scores = torch.tensor([0.7])
)JIT" + outputs;
}

std::filesystem::path saveModel(const test::TempDir& tmp, const std::string& name,
                                const std::string& source, double second_score = 0.8) {
  torch::jit::Module m("TinyPsg");
  m.register_attribute("second_score", c10::FloatType::get(), second_score);
  m.define(source);
  const auto path = tmp / name;
  m.save(path.string());
  return path;
}

Keyframe halfRedKeyframe(int w, int h) {
  Keyframe kf;
  kf.id = 7;
  kf.rgb = RgbImage(w, h, Rgb8{0, 0, 0});
  for (int v = 0; v < h; ++v) {
    for (int u = w / 2; u < w; ++u) kf.rgb(u, v) = Rgb8{255, 0, 0};
  }
  return kf;
}

TEST(TorchScriptPsgModel, RunsATinyScriptedModel) {
  test::TempDir tmp;
  perception::TorchScriptPsgConfig cfg;
  cfg.model_path =
      saveModel(tmp, "tiny.pt", modelSource("    return pan, classes, scores, rels, rel_scores\n"));
  auto model = perception::makeTorchScriptPsgModel(cfg);
  EXPECT_THAT(model->name(), HasSubstr("tiny.pt"));
  const Keyframe kf = halfRedKeyframe(16, 12);
  const PanopticGraph2D g = model->infer(kf);
  ASSERT_EQ(g.segments.size(), 2u);
  EXPECT_EQ(g.segments[0].class_id, LabelSpace::psg().requireClass("person"));
  EXPECT_EQ(g.segments[1].class_id, LabelSpace::psg().requireClass("chair"));
  EXPECT_TRUE(g.segments[1].is_thing);
  EXPECT_FLOAT_EQ(g.segments[0].score, 0.9f);
  // Normalisation: black (0 - 123.675) / 58.395 < 0 -> segment 1; red > mean -> segment 2. The
  // channel order is RGB: a blue image would be segment 1 everywhere.
  EXPECT_EQ(g.segment_ids(0, 0), 1u);
  EXPECT_EQ(g.segment_ids(15, 11), 2u);
  ASSERT_EQ(g.relations.size(), 1u);
  EXPECT_EQ(g.relations[0].subject, 0u);
  EXPECT_EQ(g.relations[0].object, 1u);
  EXPECT_EQ(g.relations[0].predicate, LabelSpace::psg().requirePredicate("beside"));
  EXPECT_NO_THROW(g.validate(LabelSpace::psg()));
  // Runs again on another size (the model is size-agnostic).
  EXPECT_EQ(model->infer(halfRedKeyframe(9, 5)).segment_ids.width(), 9);
}

TEST(TorchScriptPsgModel, DictOutputsAndThresholds) {
  test::TempDir tmp;
  perception::TorchScriptPsgConfig cfg;
  cfg.model_path = saveModel(
      tmp, "dict.pt",
      modelSource("    return {'panoptic': pan, 'segment_classes': classes, 'segment_scores': "
                  "scores, 'relations': rels, 'relation_scores': rel_scores}\n"),
      0.2);
  cfg.segment_score_threshold = 0.3f;  // drops the chair (0.2) and with it the relation
  auto model = perception::makeTorchScriptPsgModel(cfg);
  const PanopticGraph2D g = model->infer(halfRedKeyframe(16, 12));
  ASSERT_EQ(g.segments.size(), 1u);
  EXPECT_EQ(g.segment_ids(15, 11), kVoidSegment);
  EXPECT_TRUE(g.relations.empty());
}

TEST(TorchScriptPsgModel, OutputsOfTheWrongShapeNameTheField) {
  test::TempDir tmp;
  perception::TorchScriptPsgConfig cfg;
  const Keyframe kf = halfRedKeyframe(16, 12);
  struct Case {
    std::string ret, field;
  };
  const std::vector<Case> cases = {
      {"    return pan, classes, scores, rels[:, :2], rel_scores\n",
       "'relations' must have shape [M,3], got [1,2]"},
      {"    return pan.unsqueeze(0), classes, scores, rels, rel_scores\n",
       "'panoptic' must have shape [H,W] = [12,16]"},
      {"    return pan, classes, scores[:1], rels, rel_scores\n",
       "'segment_scores' must have shape [N] with N = 2"},
      {"    return pan.float(), classes, scores, rels, rel_scores\n",
       "'panoptic' must be an integer tensor"},
      {"    return pan, classes + 500, scores, rels, rel_scores\n",
       "'segment_classes' entry 0 is class 500"},
      {"    return pan + 5, classes, scores, rels, rel_scores\n",
       "'panoptic' pixel (0, 0) holds 6"},
      {"    return pan, classes, scores, rels\n", "output tuple has 4 elements"},
      {"    return {'panoptic': pan}\n", "output dict has no key 'segment_classes'"},
  };
  int i = 0;
  for (const auto& c : cases) {
    cfg.model_path = saveModel(tmp, "bad" + std::to_string(i++) + ".pt", modelSource(c.ret));
    auto model = perception::makeTorchScriptPsgModel(cfg);
    const std::string e = errorOf([&] { model->infer(kf); });
    EXPECT_THAT(e, HasSubstr(c.field)) << c.ret;
    EXPECT_THAT(e, HasSubstr(cfg.model_path.filename().string()));
  }
}

TEST(TorchScriptPsgModel, UnloadableFilesNameTheFile) {
  test::TempDir tmp;
  perception::TorchScriptPsgConfig cfg;
  cfg.model_path = tmp / "missing.pt";
  EXPECT_THAT(errorOf([&] { perception::makeTorchScriptPsgModel(cfg); }),
              HasSubstr("missing.pt: cannot load TorchScript model"));
  test::writeText(tmp / "garbage.pt", "this is not a zip archive");
  cfg.model_path = tmp / "garbage.pt";
  EXPECT_THAT(errorOf([&] { perception::makeTorchScriptPsgModel(cfg); }),
              HasSubstr("garbage.pt: cannot load TorchScript model"));
  cfg.stddev = {0.0f, 1.0f, 1.0f};
  EXPECT_THAT(errorOf([&] { perception::makeTorchScriptPsgModel(cfg); }),
              HasSubstr("psg_model.std"));
}

TEST(TorchScriptPsgModel, KeyframeWithoutImage) {
  test::TempDir tmp;
  perception::TorchScriptPsgConfig cfg;
  cfg.model_path =
      saveModel(tmp, "tiny.pt", modelSource("    return pan, classes, scores, rels, rel_scores\n"));
  auto model = perception::makeTorchScriptPsgModel(cfg);
  EXPECT_THAT(errorOf([&] { model->infer(Keyframe{}); }), HasSubstr("no colour image"));
}

#else

TEST(TorchScriptPsgModel, SaysPlainlyWhenBuiltWithoutLibTorch) {
  EXPECT_FALSE(perception::torchScriptBackendAvailable());
  perception::TorchScriptPsgConfig cfg;
  cfg.model_path = "model.pt";
  EXPECT_THAT(errorOf([&] { perception::makeTorchScriptPsgModel(cfg); }),
              HasSubstr("built without LibTorch"));
}

#endif

}  // namespace
