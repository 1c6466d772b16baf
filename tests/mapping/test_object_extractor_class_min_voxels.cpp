// ObjectExtractorConfig::min_voxels_by_class: per-class exceptions to min_voxels (small things
// such as cups are a few voxels of a coarse map), in full and incremental passes; bad values.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "g2n/mapping/object_extractor.hpp"
#include "mapping/map_test_support.hpp"

namespace g2n {
namespace {

using ::testing::HasSubstr;

std::size_t countClass(const ObjectExtractor& e, ClassId c) {
  std::size_t n = 0;
  for (const auto& [id, o] : e.objects()) n += o.class_id == c ? 1 : 0;
  return n;
}

TEST(ObjectExtractorClassMinVoxels, SmallClassesFormObjectsFromFewerVoxels) {
  const LabelSpace& labels = LabelSpace::psg();
  const ClassId chair = labels.requireClass("chair");
  const ClassId cup = labels.requireClass("cup");
  SemanticVoxelMapConfig mcfg;
  mcfg.scale_by_score = false;
  mcfg.voxel_size_m = 0.1;
  SemanticVoxelMap map(mcfg, labels);
  LabeledCloud cloud;
  auto add = [&](LabeledCloud& c, int x, int y, int z, ClassId cls) {
    c.points.push_back(
        LabeledPoint{Vec3f((x + 0.5f) * 0.1f, (y + 0.5f) * 0.1f, (z + 0.5f) * 0.1f), 1, cls, 1});
  };
  for (int x = 0; x < 3; ++x) add(cloud, x, 0, 0, chair);   // 3 chair voxels
  for (int x = 10; x < 13; ++x) add(cloud, x, 10, 0, cup);  // 3 cup voxels
  map.integrate(1, Isometry3::Identity(), cloud);

  ObjectExtractorConfig cfg;
  cfg.min_voxels = 8;
  ObjectExtractor plain(cfg, labels);
  plain.rebuild(map);
  EXPECT_EQ(plain.objects().size(), 0u);

  cfg.min_voxels_by_class = {{"cup", 2}};
  ObjectExtractor small(cfg, labels);
  small.rebuild(map);
  EXPECT_EQ(countClass(small, cup), 1u);
  EXPECT_EQ(countClass(small, chair), 0u);  // other classes keep min_voxels

  // Incrementally: a second, 1-voxel cup stays a fragment until it grows to 2 voxels.
  map.clearDirty();
  LabeledCloud speck;
  add(speck, 20, 20, 0, cup);
  map.integrate(2, Isometry3::Identity(), speck);
  small.update(map);
  EXPECT_EQ(countClass(small, cup), 1u);
  LabeledCloud grow;
  add(grow, 20, 20, 1, cup);
  map.integrate(3, Isometry3::Identity(), grow);
  const ObjectUpdate upd = small.update(map);
  EXPECT_EQ(upd.added.size(), 1u);
  EXPECT_EQ(countClass(small, cup), 2u);
  // The incremental result equals a full pass over the same map.
  ObjectExtractor fresh(cfg, labels);
  fresh.rebuild(map);
  EXPECT_EQ(fresh.objects().size(), small.objects().size());
  EXPECT_EQ(countClass(fresh, cup), 2u);
}

TEST(ObjectExtractorClassMinVoxels, BadEntriesNameTheField) {
  const LabelSpace& labels = LabelSpace::psg();
  ObjectExtractorConfig cfg;
  cfg.min_voxels_by_class = {{"cup", 0}};
  EXPECT_THAT([&] { ObjectExtractor e(cfg, labels); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("min_voxels_by_class")));
  cfg.min_voxels_by_class = {{"no-such-class", 2}};
  EXPECT_THAT([&] { ObjectExtractor e(cfg, labels); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("no-such-class")));
}

}  // namespace
}  // namespace g2n
