// Fitting base surfaces (seed 000 §4.3, §5.2) to synthetic scans of known surfaces: only the side
// facing a scanner is sampled, ranges carry Gaussian noise, and a share of points are outliers.
#include "algorithms/primitive_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <random>
#include <stdexcept>

namespace asbuilt {
namespace {

constexpr double kDegree = std::numbers::pi / 180;

double Dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
Vec3 Unit(Vec3 a) {
  const double n = std::sqrt(Dot(a, a));
  return {a[0] / n, a[1] / n, a[2] / n};
}
double AxisAngle(const Vec3& a, const Vec3& b) {
  return std::acos(std::min(1.0, std::abs(Dot(Unit(a), Unit(b)))));
}

struct Sampled {
  std::vector<Vec3> points, normals;
};

// Samples `surface` (a point and its unit normal from two parameters in [0, 1)) where it faces
// the scanner at `scanner`, moves each point along its ray by N(0, noise) and replaces a share
// `outliers` by points up to 0.3 m off the surface.
Sampled Scan(const std::function<std::pair<Vec3, Vec3>(double, double)>& surface, std::size_t count,
             double noise, double outliers, const Vec3& scanner, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0, 1), off(-0.3, 0.3);
  std::normal_distribution<double> gauss(0, noise);
  Sampled s;
  for (std::size_t tries = 0; s.points.size() < count; ++tries) {
    if (tries > 100 * count) throw std::runtime_error("the surface does not face the scanner");
    auto [p, n] = surface(unit(rng), unit(rng));
    Vec3 ray = Unit({p[0] - scanner[0], p[1] - scanner[1], p[2] - scanner[2]});
    if (Dot(n, ray) > -0.1) continue;  // back-facing or grazing: not seen
    const double e = unit(rng) < outliers ? off(rng) : gauss(rng);
    for (int k = 0; k < 3; ++k)
      p[k] += e * ray[k];
    s.points.push_back(p);
    s.normals.push_back(n);
  }
  return s;
}

// A cylinder of radius r along `axis` through `base`, 2 m long.
std::function<std::pair<Vec3, Vec3>(double, double)> Cylinder(Vec3 base, Vec3 axis, double r) {
  axis = Unit(axis);
  const Vec3 helper = std::abs(axis[0]) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  const Vec3 u =
      Unit({axis[1] * helper[2] - axis[2] * helper[1], axis[2] * helper[0] - axis[0] * helper[2],
            axis[0] * helper[1] - axis[1] * helper[0]});
  const Vec3 v = {axis[1] * u[2] - axis[2] * u[1], axis[2] * u[0] - axis[0] * u[2],
                  axis[0] * u[1] - axis[1] * u[0]};
  return [=](double a, double b) {
    const double t = 2 * std::numbers::pi * a, h = 2 * b;
    Vec3 n, p;
    for (int k = 0; k < 3; ++k) {
      n[k] = std::cos(t) * u[k] + std::sin(t) * v[k];
      p[k] = base[k] + h * axis[k] + r * n[k];
    }
    return std::make_pair(p, n);
  };
}

TEST(FitPrimitive, PlaneNormalWithinAFifthOfADegreeAndOffsetWithinAMillimetre) {
  // Facing the scanner at the origin, 2.5 m from it.
  const Vec3 normal = Unit({-0.2, 0.3, -0.93});
  const double offset = 2.5;
  // An orthonormal pair in the plane.
  const Vec3 u = Unit({normal[2], 0, -normal[0]});
  const Vec3 v = {normal[1] * u[2] - normal[2] * u[1], normal[2] * u[0] - normal[0] * u[2],
                  normal[0] * u[1] - normal[1] * u[0]};
  auto plane = [&](double a, double b) {
    Vec3 p;
    for (int k = 0; k < 3; ++k)
      p[k] = -offset * normal[k] + (4 * a - 2) * u[k] + (4 * b - 2) * v[k];
    return std::make_pair(p, normal);
  };
  const Sampled s = Scan(plane, 20000, 0.001, 0.02, {0, 0, 0}, 1);
  auto fit = FitPrimitive(PrimitiveType::kPlane, s.points, {});
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  const Primitive& p = fit->primitive;
  EXPECT_LT(std::acos(std::min(1.0, Dot(p.normal, normal))), 0.2 * kDegree);
  EXPECT_NEAR(p.offset, offset, 0.001);
  EXPECT_NEAR(fit->rms, 0.001, 0.0003);
  EXPECT_GT(fit->inliers, 19000u * 95 / 100);
  EXPECT_LT(fit->inliers, 20000u);  // the outliers are out
  EXPECT_GT(fit->uncertainty.direction, 0);
  EXPECT_LT(fit->uncertainty.position, 0.0005);
}

TEST(FitPrimitive, CylinderRadiusWithinAMillimetreAndAxisWithinHalfADegreeForNps2To24) {
  // Outer diameters of NPS 2, 4, 8, 12, 24 (ASME B36.10M), metres.
  for (const double od : {0.0603, 0.1143, 0.2191, 0.3239, 0.6096}) {
    const Vec3 axis = Unit({1, 0.2, 0.05});
    const Sampled s = Scan(Cylinder({-1, 3, 1.5}, axis, od / 2), 8000, 0.001, 0.02, {0, 0, 0}, 3);
    auto fit = FitPrimitive(PrimitiveType::kCylinder, s.points, s.normals);
    ASSERT_TRUE(fit.ok()) << fit.status().ToString();
    EXPECT_NEAR(fit->primitive.radius, od / 2, 0.001) << "OD " << od;
    EXPECT_LT(AxisAngle(fit->primitive.axis_dir, axis), 0.5 * kDegree) << "OD " << od;
    // The axis passes through the true axis line.
    const Primitive truth{PrimitiveType::kCylinder, {}, 0, {-1, 3, 1.5}, axis, od / 2};
    EXPECT_NEAR(SignedDistance(truth, fit->primitive.axis_point), -od / 2, 0.002);
    EXPECT_GT(fit->uncertainty.radius, 0);
  }
}

TEST(FitPrimitive, FixedRadiusRefitImprovesTheAxis) {
  // Over many small pipes (NPS 3, 88.9 mm OD, 3 mm noise: the hard case), fixing the radius at
  // its standard value lowers the mean axis error.
  double free_error = 0, fixed_error = 0;
  const double od = 0.0889;
  const Vec3 axis = Unit({1, 0.1, 0});
  for (unsigned seed = 0; seed < 20; ++seed) {
    const Sampled s = Scan(Cylinder({-1, 6, 1.0}, axis, od / 2), 1500, 0.003, 0.0, {0, 0, 0}, seed);
    auto free_fit = FitPrimitive(PrimitiveType::kCylinder, s.points, s.normals);
    FitOptions fixed;
    fixed.fixed_radius = od / 2;
    auto fixed_fit = FitPrimitive(PrimitiveType::kCylinder, s.points, s.normals, fixed);
    ASSERT_TRUE(free_fit.ok() && fixed_fit.ok());
    EXPECT_EQ(fixed_fit->primitive.radius, od / 2);
    EXPECT_EQ(fixed_fit->uncertainty.radius, 0);
    free_error += AxisAngle(free_fit->primitive.axis_dir, axis);
    fixed_error += AxisAngle(fixed_fit->primitive.axis_dir, axis);
  }
  EXPECT_LT(fixed_error, free_error);
}

TEST(FitPrimitive, SphereConeAndTorusWithinTolerances) {
  // Sphere target of 145 mm: centre and radius within 1 mm.
  const Vec3 centre{2, 1, 0.5};
  auto sphere = [&](double a, double b) {
    const double t = 2 * std::numbers::pi * a, z = 2 * b - 1, s = std::sqrt(1 - z * z);
    const Vec3 n{s * std::cos(t), s * std::sin(t), z};
    return std::make_pair(
        Vec3{centre[0] + 0.0725 * n[0], centre[1] + 0.0725 * n[1], centre[2] + 0.0725 * n[2]}, n);
  };
  const Sampled ss = Scan(sphere, 4000, 0.0005, 0.02, {0, 0, 0}, 5);
  auto sf = FitPrimitive(PrimitiveType::kSphere, ss.points, {});
  ASSERT_TRUE(sf.ok()) << sf.status().ToString();
  EXPECT_NEAR(sf->primitive.radius, 0.0725, 0.001);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(sf->primitive.center[k], centre[k], 0.001);

  // Concentric reducer NPS 12 → 10 (radius 0.162 → 0.137 over 0.356 m): half-angle within 0.5°,
  // radius at the fitted axis point within 2 mm.
  const double r0 = 0.162, r1 = 0.137, length = 0.356;
  const double angle = std::atan((r0 - r1) / length);
  auto cone = [&](double a, double b) {
    const double t = 2 * std::numbers::pi * a, h = length * b, r = r0 - (r0 - r1) * b;
    const Vec3 radial{0, std::cos(t), std::sin(t)};
    const Vec3 n =
        Unit({std::sin(angle), std::cos(angle) * radial[1], std::cos(angle) * radial[2]});
    return std::make_pair(Vec3{1 + h, 3 + r * radial[1], 1 + r * radial[2]}, n);
  };
  const Sampled cs = Scan(cone, 6000, 0.0005, 0.01, {0, 0, 0}, 6);
  auto cf = FitPrimitive(PrimitiveType::kCone, cs.points, cs.normals);
  ASSERT_TRUE(cf.ok()) << cf.status().ToString();
  EXPECT_NEAR(cf->primitive.half_angle, angle, 0.5 * kDegree);
  EXPECT_LT(AxisAngle(cf->primitive.axis_dir, {1, 0, 0}), 1.0 * kDegree);
  const double h = cf->primitive.axis_point[0] - 1;  // height of the fitted axis point
  EXPECT_NEAR(cf->primitive.radius, r0 - (r0 - r1) * h / length, 0.002);

  // Long-radius 90° elbow of NPS 8 (OD 219.1 mm, bend radius 1.5 × 203.2 mm): radii within 2 mm
  // and 1 mm, axis within 1°.
  const double major = 0.3048, minor = 0.10955;
  auto torus = [&](double a, double b) {
    const double s = 0.5 * std::numbers::pi * a, t = 2 * std::numbers::pi * b;
    const Vec3 radial{std::cos(s), std::sin(s), 0};
    const Vec3 n{std::cos(t) * radial[0], std::cos(t) * radial[1], std::sin(t)};
    return std::make_pair(Vec3{3 + major * radial[0] + minor * n[0],
                               1 + major * radial[1] + minor * n[1], 1 + minor * n[2]},
                          n);
  };
  const Sampled ts = Scan(torus, 8000, 0.0005, 0.01, {0, 0, 1.2}, 7);
  auto tf = FitPrimitive(PrimitiveType::kTorus, ts.points, ts.normals);
  ASSERT_TRUE(tf.ok()) << tf.status().ToString();
  EXPECT_NEAR(tf->primitive.major_radius, major, 0.002);
  EXPECT_NEAR(tf->primitive.minor_radius, minor, 0.001);
  EXPECT_LT(AxisAngle(tf->primitive.axis_dir, {0, 0, 1}), 1.0 * kDegree);
}

// A column capital: a wide cone (radius 0.35 → 0.55 m over 0.5 m, half-angle 21.8°), axis
// vertical, over `span` of its circumference from the side facing a scanner at (0, 0, 1.6).
std::function<std::pair<Vec3, Vec3>(double, double)> Capital(double span = 1) {
  const double angle = std::atan(0.2 / 0.5);
  const double facing = std::atan2(-1.0, -4.0) / (2 * std::numbers::pi);
  return [=](double a, double b) {
    const double t = 2 * std::numbers::pi * (facing + span * (a - 0.5)), h = 0.5 * b,
                 r = 0.35 + 0.4 * h;
    const Vec3 radial{std::cos(t), std::sin(t), 0};
    const Vec3 n{std::cos(angle) * radial[0], std::cos(angle) * radial[1], -std::sin(angle)};
    return std::make_pair(Vec3{4 + r * radial[0], 1 + r * radial[1], 5.4 + h}, n);
  };
}

TEST(FitPrimitive, WideConePatchWithinHalfADegree) {
  // A sixth of a capital's circumference (the reducer above is slender; capitals are not).
  const Sampled cs = Scan(Capital(1.0 / 6), 3000, 0.0005, 0.01, {0, 0, 1.6}, 8);
  auto cf = FitPrimitive(PrimitiveType::kCone, cs.points, cs.normals);
  ASSERT_TRUE(cf.ok()) << cf.status().ToString();
  EXPECT_NEAR(cf->primitive.half_angle, std::atan(0.4), 0.5 * kDegree);
  EXPECT_LT(AxisAngle(cf->primitive.axis_dir, {0, 0, 1}), 0.5 * kDegree);
  EXPECT_LT(cf->rms, 0.001);
}

TEST(FitPrimitive, WarmStartFromANearbySurfaceConvergesForCylindersConesAndPlanes) {
  // Each surface is started a few centimetres and degrees off, its axis point away from the foot
  // of the points' centroid: the refit lands where a cold fit does.
  const Sampled cyl =
      Scan(Cylinder({1, 2, 0}, {0, 0, 1}, 0.1683), 4000, 0.0005, 0.02, {0, 0, 1}, 9);
  Primitive start;
  start.type = PrimitiveType::kCylinder;
  start.axis_point = {1.02, 2.01, 5.0};
  start.axis_dir = Unit({0.02, 0, 1});
  start.radius = 0.18;
  FitOptions warm;
  warm.start = start;
  auto cf = FitPrimitive(PrimitiveType::kCylinder, cyl.points, cyl.normals, warm);
  ASSERT_TRUE(cf.ok()) << cf.status().ToString();
  EXPECT_NEAR(cf->primitive.radius, 0.1683, 0.001);
  EXPECT_LT(AxisAngle(cf->primitive.axis_dir, {0, 0, 1}), 0.5 * kDegree);
  // A start skips the initialisation, the one user of the normals: none are needed then (the
  // branch search fits points without normals from its hypothesis); without one they are.
  auto bare = FitPrimitive(PrimitiveType::kCylinder, cyl.points, {}, warm);
  ASSERT_TRUE(bare.ok()) << bare.status().ToString();
  EXPECT_NEAR(bare->primitive.radius, cf->primitive.radius, 1e-9);
  EXPECT_EQ(FitPrimitive(PrimitiveType::kCylinder, cyl.points, {}).status().code(),
            StatusCode::kInvalidArgument);

  const Sampled cone = Scan(Capital(), 3000, 0.0005, 0.01, {0, 0, 1.6}, 10);
  start = Primitive{};
  start.type = PrimitiveType::kCone;
  start.axis_dir = Unit({0.01, 0, 1});
  start.half_angle = std::atan(0.4) + 1 * kDegree;
  start.axis_point = {4.01, 1.0, 7.0};  // 1.6 m above the capital's base
  start.radius = 0.35 + (7.0 - 5.4) * std::tan(start.half_angle);
  warm.start = start;
  auto kf = FitPrimitive(PrimitiveType::kCone, cone.points, cone.normals, warm);
  ASSERT_TRUE(kf.ok()) << kf.status().ToString();
  EXPECT_NEAR(kf->primitive.half_angle, std::atan(0.4), 0.5 * kDegree);
  EXPECT_LT(kf->rms, 0.001);
  EXPECT_GT(kf->inliers, cone.points.size() * 9 / 10);

  start = Primitive{};
  start.type = PrimitiveType::kPlane;
  start.normal = Unit({0.02, 0.01, 1});
  start.offset = -0.51;
  auto plane = [](double a, double b) {
    return std::make_pair(Vec3{4 * a - 2, 4 * b - 2, 0.5}, Vec3{0, 0, 1});
  };
  const Sampled ps = Scan(plane, 2000, 0.0005, 0.02, {0, 0, 2}, 11);
  warm.start = start;
  auto pf = FitPrimitive(PrimitiveType::kPlane, ps.points, {}, warm);
  ASSERT_TRUE(pf.ok()) << pf.status().ToString();
  EXPECT_LT(AxisAngle(pf->primitive.normal, {0, 0, 1}), 0.2 * kDegree);
  EXPECT_NEAR(std::abs(pf->primitive.offset), 0.5, 0.001);
}

TEST(FitPrimitive, RefusesTooFewPointsMissingNormalsAndDegenerateSets) {
  const std::vector<Vec3> line{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}, {4, 0, 0}, {5, 0, 0}};
  EXPECT_EQ(FitPrimitive(PrimitiveType::kPlane, line, {}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(FitPrimitive(PrimitiveType::kCylinder, line, {}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(FitPrimitive(PrimitiveType::kTorus, std::span(line).first(3), {}).status().code(),
            StatusCode::kInvalidArgument);
  FitOptions fixed;
  fixed.fixed_radius = 0.1;
  EXPECT_EQ(FitPrimitive(PrimitiveType::kSphere, line, {}, fixed).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace asbuilt
