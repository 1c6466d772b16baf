#include "g2n/mapping/label_projector.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

namespace g2n {

void LabelProjectorConfig::validate() const {
  if (pixel_stride < 1) {
    throw std::invalid_argument("label projector: field 'pixel_stride' must be >= 1, got " +
                                std::to_string(pixel_stride));
  }
  if (lidar_point_stride < 1) {
    throw std::invalid_argument("label projector: field 'lidar_point_stride' must be >= 1, got " +
                                std::to_string(lidar_point_stride));
  }
  if (!std::isfinite(min_score) || min_score < 0.0f || min_score > 1.0f) {
    throw std::invalid_argument("label projector: field 'min_score' must be in [0, 1]");
  }
}

LabelProjector::LabelProjector(LabelProjectorConfig config) : config_(config) {
  config_.validate();
}

namespace {

std::string sizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

// Segment id -> (class, score), checked against the label space up front. The last hit is cached:
// neighbouring pixels / consecutive LiDAR points usually share a segment.
class SegmentLookup {
 public:
  SegmentLookup(const PanopticGraph2D& psg, const LabelSpace& labels) {
    for (std::size_t i = 0; i < psg.segments.size(); ++i) {
      const Segment& s = psg.segments[i];
      const std::string where =
          "panoptic segments[" + std::to_string(i) + "] (id " + std::to_string(s.id) + ")";
      if (s.id == kVoidSegment) throw std::invalid_argument(where + ": id 0 is the void id");
      if (!labels.validClass(s.class_id)) {
        throw std::invalid_argument(where + ": unknown class id " + std::to_string(s.class_id) +
                                    " (label space has " + std::to_string(labels.numClasses()) +
                                    " classes)");
      }
      if (!std::isfinite(s.score) || s.score < 0.0f || s.score > 1.0f) {
        throw std::invalid_argument(where + ": score must be in [0, 1]");
      }
      if (!index_.emplace(s.id, &s).second) {
        throw std::invalid_argument(where + ": duplicate segment id");
      }
    }
  }
  // nullptr when the id is not listed.
  const Segment* find(SegmentId id) {
    if (id == last_id_) return last_;
    const auto it = index_.find(id);
    last_id_ = id;
    last_ = it == index_.end() ? nullptr : it->second;
    return last_;
  }

 private:
  std::unordered_map<SegmentId, const Segment*> index_;
  SegmentId last_id_ = kVoidSegment;
  const Segment* last_ = nullptr;
};

[[noreturn]] void unlistedPixel(int u, int v, SegmentId id) {
  throw std::invalid_argument("panoptic image: pixel (" + std::to_string(u) + ", " +
                              std::to_string(v) + ") has segment id " + std::to_string(id) +
                              " which no segment lists");
}

}  // namespace

LabeledCloud LabelProjector::fromDepth(const PinholeCamera& camera, const DepthImage& depth_m,
                                       const PanopticGraph2D& psg, const LabelSpace& labels) const {
  LabeledCloud out;
  fromDepth(camera, depth_m, psg, labels, out);
  return out;
}

LabeledCloud LabelProjector::fromLidar(const LidarCamera& rig, const std::vector<Vec3f>& points_L,
                                       const PanopticGraph2D& psg, const LabelSpace& labels) const {
  LabeledCloud out;
  fromLidar(rig, points_L, psg, labels, out);
  return out;
}

void LabelProjector::fromDepth(const PinholeCamera& camera, const DepthImage& depth_m,
                               const PanopticGraph2D& psg, const LabelSpace& labels,
                               LabeledCloud& out) const {
  if (!depth_m.sameSize(camera.width(), camera.height())) {
    throw std::invalid_argument("label projector: depth image is " +
                                sizeText(depth_m.width(), depth_m.height()) +
                                " but the camera is " + sizeText(camera.width(), camera.height()));
  }
  if (!psg.segment_ids.sameSize(depth_m)) {
    throw std::invalid_argument("label projector: panoptic image is " +
                                sizeText(psg.segment_ids.width(), psg.segment_ids.height()) +
                                " but the depth image is " +
                                sizeText(depth_m.width(), depth_m.height()));
  }
  SegmentLookup segments(psg, labels);
  const int stride = config_.pixel_stride;
  const PinholeIntrinsics& k = camera.intrinsics();
  const float min_d = static_cast<float>(k.min_depth_m);
  const float max_d = static_cast<float>(k.max_depth_m);
  const float inv_fx = static_cast<float>(1.0 / k.fx);
  const float inv_fy = static_cast<float>(1.0 / k.fy);
  const float cx = static_cast<float>(k.cx);
  const float cy = static_cast<float>(k.cy);

  out.points.clear();
  out.stats = ProjectionStats{};
  const std::size_t cols = static_cast<std::size_t>((depth_m.width() + stride - 1) / stride);
  const std::size_t rows = static_cast<std::size_t>((depth_m.height() + stride - 1) / stride);
  out.points.reserve(cols * rows);
  // x / z of every visited column, computed once (the same float operations as per pixel).
  std::vector<float> x_over_z(cols);
  for (std::size_t i = 0; i < cols; ++i) {
    x_over_z[i] = (static_cast<float>(static_cast<int>(i) * stride) - cx) * inv_fx;
  }
  // Counters in locals: as fields of `out` they were reloaded and stored for every pixel (the
  // compiler cannot tell them apart from the points being written).
  std::size_t non_finite = 0, out_of_range = 0, void_label = 0, low_score = 0;
  const float min_score = config_.min_score;
  for (int v = 0; v < depth_m.height(); v += stride) {
    const float* drow = depth_m.data() + static_cast<std::size_t>(v) * depth_m.width();
    const SegmentId* srow =
        psg.segment_ids.data() + static_cast<std::size_t>(v) * psg.segment_ids.width();
    const float y_over_z = (static_cast<float>(v) - cy) * inv_fy;
    std::size_t col = 0;
    for (int u = 0; u < depth_m.width(); u += stride, ++col) {
      const float d = drow[u];
      // One test for the common case (false for NaN too); the reason only when it fails.
      if (!(d >= min_d && d <= max_d && d != 0.0f)) [[unlikely]] {
        if (!std::isfinite(d)) {
          ++non_finite;
        } else {
          ++out_of_range;
        }
        continue;
      }
      const SegmentId id = srow[u];
      if (id == kVoidSegment) {
        ++void_label;
        continue;
      }
      const Segment* seg = segments.find(id);
      if (seg == nullptr) unlistedPixel(u, v, id);
      if (seg->score < min_score) {
        ++low_score;
        continue;
      }
      out.points.push_back(
          LabeledPoint{Vec3f(x_over_z[col] * d, y_over_z * d, d), id, seg->class_id, seg->score});
    }
  }
  ProjectionStats& st = out.stats;
  st.input = cols * rows;
  st.non_finite = non_finite;
  st.out_of_range = out_of_range;
  st.void_label = void_label;
  st.low_score = low_score;
  st.kept = out.points.size();
}

void LabelProjector::fromLidar(const LidarCamera& rig, const std::vector<Vec3f>& points_L,
                               const PanopticGraph2D& psg, const LabelSpace& labels,
                               LabeledCloud& out) const {
  const PinholeCamera& cam = rig.camera();
  if (!psg.segment_ids.sameSize(cam.width(), cam.height())) {
    throw std::invalid_argument("label projector: panoptic image is " +
                                sizeText(psg.segment_ids.width(), psg.segment_ids.height()) +
                                " but the camera is " + sizeText(cam.width(), cam.height()));
  }
  SegmentLookup segments(psg, labels);
  out.points.clear();
  out.stats = ProjectionStats{};
  ProjectionStats& st = out.stats;
  const std::size_t stride = static_cast<std::size_t>(config_.lidar_point_stride);
  out.points.reserve(points_L.size() / stride + 1);
  for (std::size_t i = 0; i < points_L.size(); i += stride) {
    ++st.input;
    const Vec3f& pf = points_L[i];
    if (!pf.allFinite()) {
      ++st.non_finite;
      continue;
    }
    const Vec3 p = pf.cast<double>();
    if (!rig.rangeValid(p)) {
      ++st.out_of_range;
      continue;
    }
    const auto px = rig.pixelOf(p);
    if (!px) {
      ++st.outside_image;
      continue;
    }
    const SegmentId id = psg.segment_ids(px->u, px->v);
    if (id == kVoidSegment) {
      ++st.void_label;
      continue;
    }
    const Segment* seg = segments.find(id);
    if (seg == nullptr) unlistedPixel(px->u, px->v, id);
    if (seg->score < config_.min_score) {
      ++st.low_score;
      continue;
    }
    out.points.push_back(LabeledPoint{pf, id, seg->class_id, seg->score});
  }
  st.kept = out.points.size();
}

}  // namespace g2n
