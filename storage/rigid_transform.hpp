// RigidTransform: a rotation and a translation, p' = R·p + t: the one rigid motion type (scan
// poses, registration, moving features of the model).
//
// Owns: composing, inverting and applying rigid transforms; the conversions to and from the
// archive's row-major 4 × 4 poses (ScanInfo::pose, world ← scanner) and unit quaternions; the
// rotation angle and translation distance between two transforms (the registration errors the
// tests and reports measure).
// Thread-safety: value type and pure functions.
#pragma once

#include <array>

#include "storage/status.hpp"

namespace asbuilt {

using Vec3 = std::array<double, 3>;  // as storage/feature.hpp

struct RigidTransform {
  std::array<double, 9> rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major, orthonormal, det +1
  Vec3 translation{0, 0, 0};
};

Vec3 Apply(const RigidTransform& transform, const Vec3& p);   // R·p + t
Vec3 Rotate(const RigidTransform& transform, const Vec3& v);  // R·v
// (a ∘ b)(p) = a(b(p)).
RigidTransform Compose(const RigidTransform& a, const RigidTransform& b);
RigidTransform Inverse(const RigidTransform& transform);

// The archive's row-major 4 × 4 pose. FromPose: kInvalidArgument unless the last row is
// (0 0 0 1) and the 3 × 3 block is a rotation within 1e-6 (orthonormal, determinant +1); the
// block is re-orthonormalised (nearest rotation) so that round-off does not accumulate.
std::array<double, 16> ToPose(const RigidTransform& transform);
Result<RigidTransform> FromPose(const std::array<double, 16>& pose);

// Unit quaternion w x y z (normalised here; kInvalidArgument for a zero or non-finite one).
Result<RigidTransform> FromQuaternion(const std::array<double, 4>& wxyz, const Vec3& translation);
std::array<double, 4> ToQuaternion(const RigidTransform& transform);  // w ≥ 0

// The rotation about `axis` (need not be unit; kInvalidArgument when zero) by `degrees`.
Result<RigidTransform> FromAxisAngle(const Vec3& axis, double degrees, const Vec3& translation);

// The angle of the rotation a⁻¹·b, degrees in [0, 180], and |t_a − t_b|: how far two estimates
// of one pose are apart.
double RotationErrorDegrees(const RigidTransform& a, const RigidTransform& b);
double TranslationError(const RigidTransform& a, const RigidTransform& b);
// The angle, degrees, by which `t` tilts the z axis (the vertical of levelled scanners'
// frames): acos of its rotation's zz entry.
double TiltDegrees(const RigidTransform& t);

}  // namespace asbuilt
