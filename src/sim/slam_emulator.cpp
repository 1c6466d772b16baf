#include "g2n/sim/slam_emulator.hpp"

#include <cmath>
#include <stdexcept>

#include "random.hpp"

namespace g2n::sim {

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

double yawDiff(const Isometry3& a, const Isometry3& b) {
  // Heading of the sensor's forward axis projected on the ground; works for camera and LiDAR
  // frames alike (compare the same axis of both).
  const Vec3 fa = a.linear() * Vec3::UnitZ(), fb = b.linear() * Vec3::UnitZ();
  const Vec3 xa = a.linear() * Vec3::UnitX(), xb = b.linear() * Vec3::UnitX();
  // Pick the axis that is most horizontal (camera: z forward; LiDAR: x forward).
  const Vec3 da = std::abs(fa.z()) < std::abs(xa.z()) ? fa : xa;
  const Vec3 db = std::abs(fa.z()) < std::abs(xa.z()) ? fb : xb;
  const double ya = std::atan2(da.y(), da.x()), yb = std::atan2(db.y(), db.x());
  double d = std::abs(ya - yb);
  while (d > 2.0 * 3.14159265358979323846) d -= 2.0 * 3.14159265358979323846;
  return std::min(d, 2.0 * 3.14159265358979323846 - d);
}

// Rotation by `yaw` about the world z axis through point c, then a shift by t.
Isometry3 worldPerturbation(const Vec3& c, double yaw, const Vec3& t) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  T.translation() = c - T.linear() * c + t;
  return T;
}

}  // namespace

void SlamDriftOptions::validate() const {
  if (!(translation_sigma_per_m >= 0.0 && translation_sigma_per_m < 1.0)) {
    throw std::invalid_argument("translation_sigma_per_m: must be within [0, 1)");
  }
  if (!(yaw_sigma_deg_per_m >= 0.0 && yaw_sigma_deg_per_m < 30.0)) {
    throw std::invalid_argument("yaw_sigma_deg_per_m: must be within [0, 30)");
  }
  if (!(loop_radius_m > 0.0)) throw std::invalid_argument("loop_radius_m: must be > 0");
  if (!(loop_max_yaw_deg > 0.0)) throw std::invalid_argument("loop_max_yaw_deg: must be > 0");
  if (loop_min_separation < 1) throw std::invalid_argument("loop_min_separation: must be >= 1");
  if (!(residual_translation_m >= 0.0) || !(residual_yaw_deg >= 0.0)) {
    throw std::invalid_argument("residual_*: must not be negative");
  }
}

SlamResult emulateSlam(const std::vector<io::StampedPose>& truth, const SlamDriftOptions& o,
                       std::uint64_t seed) {
  o.validate();
  SlamResult result;
  if (truth.empty()) return result;
  detail::Rng rng(detail::mixSeed(seed, 0x534C414DULL));
  // A per-run systematic yaw bias makes the drift grow consistently, as real odometry does.
  const double yaw_bias_per_m = rng.normal(0.0, 0.5 * o.yaw_sigma_deg_per_m) * kDeg;
  std::vector<Isometry3> best(truth.size());  // current best estimate (after closures)
  best[0] = truth[0].T_world_sensor;
  result.estimate = truth;  // frames and stamps; poses are overwritten below
  std::size_t last_closure = 0;
  bool closed_once = false;
  for (std::size_t i = 1; i < truth.size(); ++i) {
    const Isometry3 delta = truth[i - 1].T_world_sensor.inverse() * truth[i].T_world_sensor;
    const double dist = delta.translation().norm();
    const Vec3 noise_t(rng.normal(0.0, o.translation_sigma_per_m * dist),
                       rng.normal(0.0, o.translation_sigma_per_m * dist),
                       rng.normal(0.0, 0.1 * o.translation_sigma_per_m * dist));
    const double turn = Eigen::AngleAxisd(delta.linear()).angle();
    const double noise_yaw =
        rng.normal(0.0, o.yaw_sigma_deg_per_m * kDeg * (dist + 0.02 * turn / kDeg)) +
        yaw_bias_per_m * dist;
    Isometry3 est = best[i - 1] * delta;
    est = worldPerturbation(best[i - 1].translation(), noise_yaw, noise_t) * est;
    best[i] = est;
    result.estimate[i].T_world_sensor = est;

    // Loop closure on revisits.
    if (closed_once && i - last_closure < o.loop_min_gap) continue;
    if (i < o.loop_min_separation) continue;
    bool revisit = false;
    for (std::size_t j = 0; j + o.loop_min_separation <= i && !revisit; ++j) {
      const double d =
          (truth[i].T_world_sensor.translation() - truth[j].T_world_sensor.translation()).norm();
      revisit = d < o.loop_radius_m && yawDiff(truth[i].T_world_sensor, truth[j].T_world_sensor) <
                                           o.loop_max_yaw_deg * kDeg;
    }
    if (!revisit) continue;
    io::PoseUpdateBatch batch;
    batch.after_frame = truth[i].frame;
    const Vec3 residual_t(rng.normal(0.0, o.residual_translation_m),
                          rng.normal(0.0, o.residual_translation_m),
                          rng.normal(0.0, 0.2 * o.residual_translation_m));
    const double residual_yaw = rng.normal(0.0, o.residual_yaw_deg * kDeg);
    const Vec3 anchor = truth[i].T_world_sensor.translation();
    for (std::size_t k = 0; k <= i; ++k) {
      const Isometry3 corrected =
          worldPerturbation(anchor, residual_yaw, residual_t) * truth[k].T_world_sensor;
      const double moved = translationDistance(corrected, best[k]);
      const double turned = rotationAngle(corrected, best[k]);
      if (moved < 0.005 && turned < 0.05 * kDeg) continue;
      best[k] = corrected;
      batch.poses.push_back({truth[k].frame, truth[k].stamp, corrected});
    }
    if (!batch.poses.empty()) result.loop_closures.push_back(std::move(batch));
    last_closure = i;
    closed_once = true;
  }
  return result;
}

}  // namespace g2n::sim
