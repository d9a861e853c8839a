// The rotations are done with Eigen; only plain arrays cross the header.
#include "storage/rigid_transform.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace asbuilt {
namespace {

using Matrix3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

Matrix3 RotationOf(const RigidTransform& transform) {
  return Matrix3(transform.rotation.data());
}

Eigen::Vector3d V(const Vec3& v) {
  return {v[0], v[1], v[2]};
}
Vec3 A(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

RigidTransform Make(const Matrix3& rotation, const Eigen::Vector3d& translation) {
  RigidTransform transform;
  Eigen::Map<Matrix3>(transform.rotation.data()) = rotation;
  transform.translation = A(translation);
  return transform;
}

// The rotation nearest to `m` (polar decomposition by SVD).
Matrix3 NearestRotation(const Matrix3& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

}  // namespace

Vec3 Apply(const RigidTransform& transform, const Vec3& p) {
  return A(RotationOf(transform) * V(p) + V(transform.translation));
}

Vec3 Rotate(const RigidTransform& transform, const Vec3& v) {
  return A(RotationOf(transform) * V(v));
}

RigidTransform Compose(const RigidTransform& a, const RigidTransform& b) {
  const Matrix3 ra = RotationOf(a);
  return Make(ra * RotationOf(b), ra * V(b.translation) + V(a.translation));
}

RigidTransform Inverse(const RigidTransform& transform) {
  const Matrix3 rt = RotationOf(transform).transpose();
  return Make(rt, -(rt * V(transform.translation)));
}

std::array<double, 16> ToPose(const RigidTransform& transform) {
  const auto& r = transform.rotation;
  const auto& t = transform.translation;
  return {r[0], r[1], r[2], t[0], r[3], r[4], r[5], t[1], r[6], r[7], r[8], t[2], 0, 0, 0, 1};
}

Result<RigidTransform> FromPose(const std::array<double, 16>& pose) {
  for (double value : pose) {
    if (!std::isfinite(value)) return Status::InvalidArgument("the pose has a non-finite entry");
  }
  if (pose[12] != 0 || pose[13] != 0 || pose[14] != 0 || pose[15] != 1) {
    return Status::InvalidArgument("the pose's last row is not (0 0 0 1)");
  }
  Matrix3 m;
  m << pose[0], pose[1], pose[2], pose[4], pose[5], pose[6], pose[8], pose[9], pose[10];
  const double off = (m * m.transpose() - Matrix3::Identity()).cwiseAbs().maxCoeff();
  if (off > 1e-6 || m.determinant() < 0) {
    return Status::InvalidArgument("the pose's 3 x 3 block is not a rotation (off by " +
                                   std::to_string(off) + ")");
  }
  return Make(NearestRotation(m), Eigen::Vector3d(pose[3], pose[7], pose[11]));
}

Result<RigidTransform> FromQuaternion(const std::array<double, 4>& wxyz, const Vec3& translation) {
  Eigen::Quaterniond q(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
  const double norm = q.norm();
  if (!std::isfinite(norm) || norm == 0) {
    return Status::InvalidArgument("the quaternion is zero or not finite");
  }
  q.normalize();
  return Make(q.toRotationMatrix(), V(translation));
}

std::array<double, 4> ToQuaternion(const RigidTransform& transform) {
  Eigen::Quaterniond q(Eigen::Matrix3d(RotationOf(transform)));
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return {q.w(), q.x(), q.y(), q.z()};
}

Result<RigidTransform> FromAxisAngle(const Vec3& axis, double degrees, const Vec3& translation) {
  const Eigen::Vector3d a = V(axis);
  if (!(a.norm() > 0) || !std::isfinite(degrees)) {
    return Status::InvalidArgument("the rotation axis is zero or the angle is not finite");
  }
  const Eigen::AngleAxisd rotation(degrees * M_PI / 180.0, a.normalized());
  return Make(rotation.toRotationMatrix(), V(translation));
}

double RotationErrorDegrees(const RigidTransform& a, const RigidTransform& b) {
  const Matrix3 relative = RotationOf(a).transpose() * RotationOf(b);
  // acos of (trace − 1)/2 loses precision near 0; the angle of the quaternion does not.
  const Eigen::Quaterniond q{Eigen::Matrix3d(relative)};
  const double angle = 2 * std::atan2(q.vec().norm(), std::abs(q.w()));
  return angle * 180.0 / M_PI;
}

double TiltDegrees(const RigidTransform& t) {
  return std::acos(std::clamp(t.rotation[8], -1.0, 1.0)) * 180.0 / M_PI;
}

double TranslationError(const RigidTransform& a, const RigidTransform& b) {
  return (V(a.translation) - V(b.translation)).norm();
}

}  // namespace asbuilt
