#include "algorithms/primitive_models.hpp"

#include <algorithm>

namespace asbuilt::primitive_models {
namespace {

double Sd(const MatrixXd& c, int i) {
  return std::sqrt(std::max(0.0, c(i, i)));
}
double DirectionSd(const MatrixXd& c, int i) {
  return std::sqrt(std::max(0.0, std::max(c(i, i), c(i + 1, i + 1))));
}

class PlaneModel final : public Model {
 public:
  PlaneModel(const Vector3d& n, double d) : n_(n.normalized()), d_(d) { Basis(n_, u_, v_); }
  int size() const override { return 3; }
  double Residual(const Vector3d& q, double* g) const override {
    if (g) {
      g[0] = q.dot(u_);
      g[1] = q.dot(v_);
      g[2] = 1;
    }
    return n_.dot(q) + d_;
  }
  void Apply(const VectorXd& s) override {
    n_ = (n_ + s[0] * u_ + s[1] * v_).normalized();
    d_ += s[2];
    Basis(n_, u_, v_);
  }
  std::unique_ptr<Model> Clone() const override { return std::make_unique<PlaneModel>(*this); }
  Primitive Get() const override {
    Primitive p;
    p.type = PrimitiveType::kPlane;
    p.normal = A(n_);
    p.offset = d_;
    return p;
  }
  FitUncertainty Uncertainty(const MatrixXd& c) const override {
    FitUncertainty u;
    u.direction = DirectionSd(c, 0);
    u.position = Sd(c, 2);
    return u;
  }

 private:
  Vector3d n_, u_, v_;
  double d_;
};

// Axis point p (kept at the foot of the origin, the points' centroid), unit direction a.
class AxisModel : public Model {
 protected:
  AxisModel(const Vector3d& p, const Vector3d& a) : p_(p), a_(a.normalized()) { Recentre(); }
  void Turn(double alpha, double beta, double s, double t) {
    p_ += s * u_ + t * v_;
    a_ = (a_ + alpha * u_ + beta * v_).normalized();
  }
  // Slides the axis point to the foot of the origin; returns the distance slid along a.
  double Recentre() {
    const double h = -p_.dot(a_);
    p_ += h * a_;
    Basis(a_, u_, v_);
    return h;
  }
  Vector3d p_, a_, u_, v_;
};

class CylinderModel final : public AxisModel {
 public:
  CylinderModel(const Vector3d& p, const Vector3d& a, double r, bool fixed)
      : AxisModel(p, a), r_(r), fixed_(fixed) {}
  int size() const override { return fixed_ ? 4 : 5; }
  double Residual(const Vector3d& q, double* g) const override {
    const Vector3d w = q - p_;
    const double h = w.dot(a_);
    const Vector3d d = w - h * a_;
    const double rho = std::max(d.norm(), 1e-12);
    if (g) {
      const double du = d.dot(u_) / rho, dv = d.dot(v_) / rho;
      g[0] = -h * du;  // turn towards u
      g[1] = -h * dv;
      g[2] = -du;  // move across the axis
      g[3] = -dv;
      if (!fixed_) g[4] = -1;
    }
    return rho - r_;
  }
  void Apply(const VectorXd& s) override {
    Turn(s[0], s[1], s[2], s[3]);
    if (!fixed_) r_ += s[4];
    Recentre();
  }
  std::unique_ptr<Model> Clone() const override { return std::make_unique<CylinderModel>(*this); }
  Primitive Get() const override {
    Primitive p;
    p.type = PrimitiveType::kCylinder;
    p.axis_point = A(p_);
    p.axis_dir = A(a_);
    p.radius = r_;
    return p;
  }
  FitUncertainty Uncertainty(const MatrixXd& c) const override {
    FitUncertainty u;
    u.direction = DirectionSd(c, 0);
    u.position = DirectionSd(c, 2);
    if (!fixed_) u.radius = Sd(c, 4);
    return u;
  }

 private:
  double r_;
  bool fixed_;
};

// Radius r0 at the axis point, half-angle w; the distance is to the nearest generator line.
class ConeModel final : public AxisModel {
 public:
  // r0: the radius at p. AxisModel slides p to the foot of the origin on the axis first, so the
  // radius is carried along that slide here.
  ConeModel(const Vector3d& p, const Vector3d& a, double r0, double w)
      : AxisModel(p, a), r0_(r0 - p.dot(a.normalized()) * std::tan(w)), w_(w) {}
  int size() const override { return 6; }
  double Residual(const Vector3d& q, double* g) const override {
    const Vector3d w = q - p_;
    const double h = w.dot(a_);
    const Vector3d d = w - h * a_;
    const double rho = std::max(d.norm(), 1e-12);
    const double c = std::cos(w_), s = std::sin(w_);
    if (g) {
      const double du = d.dot(u_) / rho, dv = d.dot(v_) / rho;
      g[0] = c * (-h * du) - s * w.dot(u_);
      g[1] = c * (-h * dv) - s * w.dot(v_);
      g[2] = -c * du;
      g[3] = -c * dv;
      g[4] = -c;
      g[5] = -rho * s + r0_ * s - h * c;
    }
    return rho * c - r0_ * c - h * s;
  }
  void Apply(const VectorXd& s) override {
    Turn(s[0], s[1], s[2], s[3]);
    r0_ += s[4];
    w_ += s[5];
    r0_ += Recentre() * std::tan(w_);
  }
  std::unique_ptr<Model> Clone() const override { return std::make_unique<ConeModel>(*this); }
  Primitive Get() const override {
    Primitive p;
    p.type = PrimitiveType::kCone;
    p.axis_point = A(p_);
    // The radius grows along axis_dir: a negative angle is the same cone seen from the other end.
    p.axis_dir = A(w_ >= 0 ? a_ : Vector3d(-a_));
    p.radius = r0_;
    p.half_angle = std::abs(w_);
    return p;
  }
  FitUncertainty Uncertainty(const MatrixXd& c) const override {
    FitUncertainty u;
    u.direction = DirectionSd(c, 0);
    u.position = DirectionSd(c, 2);
    u.radius = Sd(c, 4);
    u.half_angle = Sd(c, 5);
    return u;
  }

 private:
  double r0_, w_;
};

class SphereModel final : public Model {
 public:
  SphereModel(const Vector3d& c, double r) : c_(c), r_(r) {}
  int size() const override { return 4; }
  double Residual(const Vector3d& q, double* g) const override {
    const Vector3d w = q - c_;
    const double n = std::max(w.norm(), 1e-12);
    if (g) {
      for (int k = 0; k < 3; ++k)
        g[k] = -w[k] / n;
      g[3] = -1;
    }
    return n - r_;
  }
  void Apply(const VectorXd& s) override {
    c_ += s.head<3>();
    r_ += s[3];
  }
  std::unique_ptr<Model> Clone() const override { return std::make_unique<SphereModel>(*this); }
  Primitive Get() const override {
    Primitive p;
    p.type = PrimitiveType::kSphere;
    p.center = A(c_);
    p.radius = r_;
    return p;
  }
  FitUncertainty Uncertainty(const MatrixXd& c) const override {
    FitUncertainty u;
    u.position = std::sqrt(std::max(0.0, c(0, 0) + c(1, 1) + c(2, 2)));
    u.radius = Sd(c, 3);
    return u;
  }

 private:
  Vector3d c_;
  double r_;
};

class TorusModel final : public Model {
 public:
  TorusModel(const Vector3d& c, const Vector3d& a, double major, double minor)
      : c_(c), a_(a.normalized()), big_(major), small_(minor) {
    Basis(a_, u_, v_);
  }
  int size() const override { return 7; }
  double Residual(const Vector3d& q, double* g) const override {
    const Vector3d w = q - c_;
    const double h = w.dot(a_);
    const Vector3d d = w - h * a_;
    const double rho = std::max(d.norm(), 1e-12);
    const double e = rho - big_;
    const double D = std::max(std::hypot(e, h), 1e-12);
    if (g) {
      const Vector3d dc = -((e / rho) * d + h * a_) / D;
      g[0] = dc.x();
      g[1] = dc.y();
      g[2] = dc.z();
      g[3] = (-e * h * d.dot(u_) / rho + h * w.dot(u_)) / D;
      g[4] = (-e * h * d.dot(v_) / rho + h * w.dot(v_)) / D;
      g[5] = -e / D;
      g[6] = -1;
    }
    return D - small_;
  }
  void Apply(const VectorXd& s) override {
    c_ += s.head<3>();
    a_ = (a_ + s[3] * u_ + s[4] * v_).normalized();
    big_ += s[5];
    small_ += s[6];
    Basis(a_, u_, v_);
  }
  std::unique_ptr<Model> Clone() const override { return std::make_unique<TorusModel>(*this); }
  Primitive Get() const override {
    Primitive p;
    p.type = PrimitiveType::kTorus;
    p.center = A(c_);
    p.axis_dir = A(a_);
    p.major_radius = big_;
    p.minor_radius = small_;
    return p;
  }
  FitUncertainty Uncertainty(const MatrixXd& c) const override {
    FitUncertainty u;
    u.position = std::sqrt(std::max(0.0, c(0, 0) + c(1, 1) + c(2, 2)));
    u.direction = DirectionSd(c, 3);
    u.radius = Sd(c, 5);
    u.minor_radius = Sd(c, 6);
    return u;
  }

 private:
  Vector3d c_, a_, u_, v_;
  double big_, small_;
};

}  // namespace

std::unique_ptr<Model> MakePlaneModel(const Vector3d& normal, double offset) {
  return std::make_unique<PlaneModel>(normal, offset);
}
std::unique_ptr<Model> MakeCylinderModel(const Vector3d& axis_point, const Vector3d& axis,
                                         double radius, bool fixed_radius) {
  return std::make_unique<CylinderModel>(axis_point, axis, radius, fixed_radius);
}
std::unique_ptr<Model> MakeConeModel(const Vector3d& axis_point, const Vector3d& axis,
                                     double radius_at_point, double half_angle) {
  return std::make_unique<ConeModel>(axis_point, axis, radius_at_point, half_angle);
}
std::unique_ptr<Model> MakeSphereModel(const Vector3d& centre, double radius) {
  return std::make_unique<SphereModel>(centre, radius);
}
std::unique_ptr<Model> MakeTorusModel(const Vector3d& centre, const Vector3d& axis, double major,
                                      double minor) {
  return std::make_unique<TorusModel>(centre, axis, major, minor);
}

}  // namespace asbuilt::primitive_models
