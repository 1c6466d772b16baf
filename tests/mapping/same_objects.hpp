#pragma once
// Objects compared without their ids, for the extractor's and the pipeline's tests (kept apart
// from map_test_support.hpp, whose scene helpers clash with the pipeline tests' own).

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "g2n/mapping/object3d.hpp"

namespace g2n::test {

// Objects compared without their ids (an incremental run and a fresh one number differently).
inline void expectSameObjects(const std::map<ObjectId, Object3D>& a,
                              const std::map<ObjectId, Object3D>& b, double centroid_tol = 0.0) {
  auto sorted = [](const std::map<ObjectId, Object3D>& m) {
    std::vector<const Object3D*> v;
    for (const auto& [id, o] : m) v.push_back(&o);
    std::sort(v.begin(), v.end(),
              [](const Object3D* x, const Object3D* y) { return x->voxels < y->voxels; });
    return v;
  };
  const auto va = sorted(a), vb = sorted(b);
  ASSERT_EQ(va.size(), vb.size());
  for (std::size_t i = 0; i < va.size(); ++i) {
    SCOPED_TRACE("object " + std::to_string(i));
    EXPECT_EQ(va[i]->class_id, vb[i]->class_id);
    EXPECT_EQ(va[i]->voxels, vb[i]->voxels);
    EXPECT_LE((va[i]->centroid - vb[i]->centroid).norm(), centroid_tol);
    EXPECT_NEAR(va[i]->confidence, vb[i]->confidence, 1e-12);
    EXPECT_EQ(va[i]->aabb.min, vb[i]->aabb.min);
    EXPECT_EQ(va[i]->aabb.max, vb[i]->aabb.max);
    EXPECT_EQ(va[i]->keyframes, vb[i]->keyframes);
    EXPECT_EQ(va[i]->observation_count, vb[i]->observation_count);
    EXPECT_EQ(va[i]->first_seen, vb[i]->first_seen);
    EXPECT_EQ(va[i]->last_seen, vb[i]->last_seen);
  }
}

}  // namespace g2n::test
