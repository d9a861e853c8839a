// Internal to asbuilt_algorithms (primitive_fit.cpp): the surfaces of seed 000 §4.3 in the minimal
// local parameterisations that primitive_fit's Levenberg–Marquardt refines — each gives the signed
// geometric distance of a point (primitive.hpp's distances) with its gradient in the parameters,
// takes a step, and reports its primitive and the standard deviations from a parameter covariance.
// Axes turn by two small angles in their orthogonal basis; axis points move across the axis only
// and are kept at the foot of the origin (the points' centroid).
// Thread-safety: a Model is a value; distinct models may be used from different threads.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <memory>

#include "algorithms/primitive.hpp"
#include "algorithms/primitive_fit.hpp"

namespace asbuilt::primitive_models {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

inline Vector3d E(const Vec3& v) {
  return {v[0], v[1], v[2]};
}
inline Vec3 A(const Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

// Two unit vectors completing `a` to an orthonormal basis.
inline void Basis(const Vector3d& a, Vector3d& u, Vector3d& v) {
  const Vector3d helper = std::abs(a.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
  u = a.cross(helper).normalized();
  v = a.cross(u);
}

// A surface in a minimal local parameterisation: residual (signed geometric distance) and its
// gradient with respect to the parameters, and an update by a parameter step.
class Model {
 public:
  virtual ~Model() = default;
  virtual int size() const = 0;
  virtual double Residual(const Vector3d& q, double* gradient) const = 0;
  virtual void Apply(const VectorXd& step) = 0;
  virtual std::unique_ptr<Model> Clone() const = 0;
  virtual Primitive Get() const = 0;
  // Standard deviations from the parameter covariance.
  virtual FitUncertainty Uncertainty(const MatrixXd& covariance) const = 0;
};

// The models, each from its parameters (directions need not be unit).
std::unique_ptr<Model> MakePlaneModel(const Vector3d& normal, double offset);
std::unique_ptr<Model> MakeCylinderModel(const Vector3d& axis_point, const Vector3d& axis,
                                         double radius, bool fixed_radius);
// radius_at_point: the radius at axis_point; half_angle signed (the radius grows along +axis).
std::unique_ptr<Model> MakeConeModel(const Vector3d& axis_point, const Vector3d& axis,
                                     double radius_at_point, double half_angle);
std::unique_ptr<Model> MakeSphereModel(const Vector3d& centre, double radius);
std::unique_ptr<Model> MakeTorusModel(const Vector3d& centre, const Vector3d& axis, double major,
                                      double minor);

}  // namespace asbuilt::primitive_models
