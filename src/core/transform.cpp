#include "g2n/core/transform.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace g2n {

Isometry3 makePose(const Vec3& t, const Quat& q) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = t;
  return T;
}

Isometry3 makePose(double tx, double ty, double tz, double qx, double qy, double qz, double qw) {
  return makePose(Vec3(tx, ty, tz), Quat(qw, qx, qy, qz));
}

Isometry3 makePoseXYYaw(double x, double y, double z, double yaw_rad) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = Eigen::AngleAxisd(yaw_rad, Vec3::UnitZ()).toRotationMatrix();
  T.translation() = Vec3(x, y, z);
  return T;
}

bool isValidPose(const Isometry3& T, double tol) {
  const auto& m = T.matrix();
  if (!m.allFinite()) return false;
  const Mat3 R = T.linear();
  if (((R * R.transpose()) - Mat3::Identity()).cwiseAbs().maxCoeff() > tol) return false;
  if (std::abs(R.determinant() - 1.0) > tol * 10) return false;
  return std::abs(m(3, 0)) <= tol && std::abs(m(3, 1)) <= tol && std::abs(m(3, 2)) <= tol &&
         std::abs(m(3, 3) - 1.0) <= tol;
}

void requireValidPose(const Isometry3& T, std::string_view what) {
  if (!isValidPose(T)) {
    throw std::invalid_argument(std::string(what) +
                                ": pose is not a finite rigid transform (NaN/inf or non-orthonormal "
                                "rotation)");
  }
}

double rotationAngle(const Isometry3& T_a, const Isometry3& T_b) {
  const Eigen::AngleAxisd aa(T_a.linear().transpose() * T_b.linear());
  return std::abs(aa.angle());
}

double translationDistance(const Isometry3& T_a, const Isometry3& T_b) {
  return (T_a.translation() - T_b.translation()).norm();
}

double yawOf(const Isometry3& T) {
  const Vec3 x = T.linear().col(0);
  return std::atan2(x.y(), x.x());
}

}  // namespace g2n
