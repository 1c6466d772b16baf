#pragma once
// The g2n-seq/1 sequence directory (DESIGN.md §3): what `graph2nav sim` writes and
// `graph2nav run` reads.
//
//   sequence.json          format tag, sensor kind, intrinsics, T_camera_lidar, label space,
//                          frame count
//   poses.txt              SLAM estimate per frame, TUM format: stamp tx ty tz qx qy qz qw
//   rgb/NNNNNN.png         8-bit RGB
//   depth/NNNNNN.png       uint16, metres = value / depth_scale (RGB-D)
//   cloud/NNNNNN.bin       float32 x y z per point, LiDAR frame (LiDAR-camera)
//   psg/NNNNNN.png/.json   2D panoptic scene graph (PSG conventions, 0-based labels)
//   pose_updates.jsonl     loop closures: {"after_frame": k, "poses": [{"frame": i, "pose":
//                          [tx,ty,tz,qx,qy,qz,qw]}, ...]}
//   gt/                    ground truth (simulator): poses.txt, objects.json, relations.json,
//                          regions.json, and search targets where an episode defines them
//
// Frame index NNNNNN is the keyframe id. Every reader throws std::runtime_error whose message
// names the file (and line or field) that is wrong.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "g2n/core/keyframe.hpp"
#include "g2n/core/label_space.hpp"
#include "g2n/core/panoptic_graph.hpp"
#include "g2n/mapping/object3d.hpp"

namespace g2n::io {

inline constexpr const char* kSequenceFormat = "g2n-seq/1";

struct SequenceInfo {
  std::string format = kSequenceFormat;
  SensorRig rig;
  std::string label_space = "psg";
  std::size_t num_frames = 0;
  std::string world;        // simulator: world name; free text otherwise
  std::uint64_t seed = 0;   // simulator seed
  std::string noise_profile;
};

struct StampedPose {
  KeyframeId frame = 0;
  double stamp = 0.0;
  Isometry3 T_world_sensor = Isometry3::Identity();
};

struct PoseUpdateBatch {
  KeyframeId after_frame = 0;            // applied once this frame has been processed
  std::vector<StampedPose> poses;        // corrected poses (stamp unused)
};

// ---- ground truth (gt/) ----
struct GtObject {
  std::uint64_t instance = 0;  // unique per sequence
  ClassId class_id = kNoClass;
  std::string class_name;
  Vec3 centroid = Vec3::Zero();
  Aabb aabb;
  std::optional<std::uint64_t> region;
  bool is_large = false;
};

struct GtRelation {
  std::uint64_t subject = 0;  // GtObject::instance
  PredicateId predicate = 0;
  std::string predicate_name;
  std::uint64_t object = 0;
};

struct GtDoor {
  std::uint64_t instance = 0;  // the door's GtObject instance, 0 when it is an opening
  std::uint64_t region_a = 0;
  std::uint64_t region_b = 0;
  Vec3 position = Vec3::Zero();
};

struct GtRegion {
  std::uint64_t id = 0;
  std::string kind = "room";  // room | area
  std::string name;
  std::vector<Vec2> polygon;
};

struct GroundTruth {
  std::vector<GtObject> objects;
  std::vector<GtRelation> relations;
  std::vector<GtRegion> regions;
  std::vector<GtDoor> doors;  // connections between regions (doors indoors, roads outdoors)
  std::vector<StampedPose> poses;
};

// ---- writing (atomic per file) ----
void writeSequenceInfo(const std::filesystem::path& dir, const SequenceInfo& info);
void writePoses(const std::filesystem::path& file, const std::vector<StampedPose>& poses);
void writeRgb(const std::filesystem::path& dir, KeyframeId frame, const RgbImage& rgb);
void writeDepth(const std::filesystem::path& dir, KeyframeId frame, const DepthImage& depth_m,
                double depth_scale);
void writeCloud(const std::filesystem::path& dir, KeyframeId frame,
                const std::vector<Vec3f>& points_L);
void writePsgFrame(const std::filesystem::path& dir, KeyframeId frame, const PanopticGraph2D& g,
                   const LabelSpace& labels);
void writePoseUpdates(const std::filesystem::path& file, const std::vector<PoseUpdateBatch>& b);
void writeGroundTruth(const std::filesystem::path& gt_dir, const GroundTruth& gt);

// ---- reading ----
SequenceInfo readSequenceInfo(const std::filesystem::path& dir);
std::vector<StampedPose> readPoses(const std::filesystem::path& file);
RgbImage readRgb(const std::filesystem::path& dir, KeyframeId frame);
DepthImage readDepth(const std::filesystem::path& dir, KeyframeId frame, double depth_scale);
std::vector<Vec3f> readCloud(const std::filesystem::path& dir, KeyframeId frame);
PanopticGraph2D readPsgFrame(const std::filesystem::path& dir, KeyframeId frame,
                             const LabelSpace& labels);
std::vector<PoseUpdateBatch> readPoseUpdates(const std::filesystem::path& file);  // empty if absent
GroundTruth readGroundTruth(const std::filesystem::path& gt_dir, const LabelSpace& labels);

// File name of frame `frame` with extension `ext` ("png", "bin", "json"): 000042.png
std::string frameFileName(KeyframeId frame, const std::string& ext);

// A whole sequence, frame by frame.
class SequenceReader {
 public:
  explicit SequenceReader(std::filesystem::path dir, const LabelSpace& labels = LabelSpace::psg());
  const SequenceInfo& info() const { return info_; }
  std::size_t size() const { return poses_.size(); }
  // Keyframe i (0-based position in poses.txt) with its images/cloud loaded.
  Keyframe keyframe(std::size_t i) const;
  PanopticGraph2D psg(std::size_t i) const;
  bool hasPsg() const;
  const std::vector<StampedPose>& poses() const { return poses_; }
  const std::vector<PoseUpdateBatch>& poseUpdates() const { return updates_; }
  std::optional<GroundTruth> groundTruth() const;  // nullopt when gt/ is absent
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
  const LabelSpace& labels_;
  SequenceInfo info_;
  std::vector<StampedPose> poses_;
  std::vector<PoseUpdateBatch> updates_;
};

}  // namespace g2n::io
