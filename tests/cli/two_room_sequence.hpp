// The synthetic two-room scene (tests/pipeline/synthetic_scene.hpp) written as a g2n-seq/1
// sequence: the input of the `graph2nav run` CLI tests.
#pragma once

#include <algorithm>
#include <filesystem>
#include <limits>
#include <vector>

#include "g2n/io/sequence.hpp"
#include "pipeline/synthetic_scene.hpp"

namespace g2n::test {

// Writes the scene's first `max_frames` frames (width x height, stamps 0.5 s apart) to `seq`;
// returns the poses written to poses.txt.
inline std::vector<io::StampedPose> writeTwoRoomSequence(
    const std::filesystem::path& seq, int width, int height,
    std::size_t max_frames = std::numeric_limits<std::size_t>::max()) {
  const auto scene = makeTwoRoomScene(width, height);
  const auto& labels = LabelSpace::psg();
  const std::size_t n = std::min(max_frames, scene.poses.size());
  io::SequenceInfo info;
  info.rig.camera = scene.intrinsics;
  info.num_frames = n;
  info.world = "two_rooms";
  io::writeSequenceInfo(seq, info);
  std::vector<io::StampedPose> poses;
  for (std::size_t k = 0; k < n; ++k) {
    const auto f = renderFrame(scene, k, labels);
    io::writeDepth(seq, k, f.depth, scene.intrinsics.depth_scale);
    io::writePsgFrame(seq, k, f.psg, labels);
    poses.push_back({k, 0.5 * static_cast<double>(k), scene.poses[k]});
  }
  io::writePoses(seq / "poses.txt", poses);
  return poses;
}

}  // namespace g2n::test
