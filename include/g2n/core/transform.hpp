#pragma once
// Rigid transforms. Naming: T_a_b maps points expressed in frame b into frame a
// (p_a = T_a_b * p_b), so T_world_sensor is the sensor's pose in the world.

#include <Eigen/Geometry>
#include <string_view>

namespace g2n {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Vec3f = Eigen::Vector3f;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;
using Isometry3 = Eigen::Isometry3d;

// Pose from a translation and a quaternion (normalised here; TUM order is tx ty tz qx qy qz qw).
Isometry3 makePose(const Vec3& t, const Quat& q);
Isometry3 makePose(double tx, double ty, double tz, double qx, double qy, double qz, double qw);
// Pose from a position and a yaw about +z (planar robots).
Isometry3 makePoseXYYaw(double x, double y, double z, double yaw_rad);

// True when every entry is finite, the rotation is orthonormal with det +1 (within tol) and the
// last row is [0 0 0 1].
bool isValidPose(const Isometry3& T, double tol = 1e-6);

// Throws std::invalid_argument naming `what` when the pose is not valid.
void requireValidPose(const Isometry3& T, std::string_view what);

// Angle of the relative rotation between two poses, radians in [0, pi].
double rotationAngle(const Isometry3& T_a, const Isometry3& T_b);
// Distance between the two poses' origins.
double translationDistance(const Isometry3& T_a, const Isometry3& T_b);

// Yaw (rotation about +z) of the pose's x axis, radians.
double yawOf(const Isometry3& T);

}  // namespace g2n
