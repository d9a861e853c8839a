// Tests of the scanner simulator's geometry (tools/simulator): exact primitive intersections
// (quadrics, boxes, the quartic of a torus segment against a marched implicit surface, height
// fields) and the BVH's nearest hit against brute force on the pipe rack.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "tools/simulator/builtin_scenes.hpp"
#include "tools/simulator/simulator.hpp"

namespace asbuilt::sim {
namespace {

constexpr double kDeg = kPi / 180.0;

Scene Builtin(const std::string& name) {
  auto scene = BuiltinScene(name);
  EXPECT_TRUE(scene.ok()) << scene.status().ToString();
  return std::move(scene).value();
}

Ray MakeRay(const Vec3& origin, const Vec3& direction) {
  return {origin, direction.normalized()};
}

// ---- geometry -------------------------------------------------------------------------------

TEST(SimulatorGeometry, QuadricsAndBoxHitAtAnalyticDistances) {
  Hit hit;
  SphereShape sphere;
  sphere.center = Vec3(10, 0, 0);
  sphere.radius = 0.5;
  ASSERT_TRUE(sphere.Prepare().ok());
  ASSERT_TRUE(sphere.Intersect(MakeRay({0, 0, 0}, {1, 0, 0}), 0, 100, hit));
  EXPECT_NEAR(hit.t, 9.5, 1e-12);
  EXPECT_NEAR(std::abs(hit.normal.x()), 1.0, 1e-12);
  // A small sphere far away: no cancellation in the discriminant.
  sphere.center = Vec3(75, 0, 0);
  sphere.radius = 0.0725;
  ASSERT_TRUE(sphere.Prepare().ok());
  ASSERT_TRUE(sphere.Intersect(MakeRay({0, 0, 0}, {1, 0.0005, 0}), 0, 100, hit));
  const double offset = 75 * 0.0005 / std::sqrt(1 + 0.0005 * 0.0005);
  EXPECT_NEAR(hit.t,
              std::sqrt(75.0 * 75.0 + 0.0) * std::cos(std::atan(0.0005)) -
                  std::sqrt(0.0725 * 0.0725 - offset * offset),
              1e-9);

  CylinderShape pipe;
  pipe.start = Vec3(5, -1, 0);
  pipe.end = Vec3(5, 1, 0);
  pipe.radius = 0.1;
  ASSERT_TRUE(pipe.Prepare().ok());
  ASSERT_TRUE(pipe.Intersect(MakeRay({0, 0, 0}, {1, 0, 0}), 0, 100, hit));
  EXPECT_NEAR(hit.t, 4.9, 1e-12);
  EXPECT_FALSE(pipe.Intersect(MakeRay({0, 0, 0}, {1, 0.5, 0}), 0, 100, hit));  // past the end
  // Open end: a ray along the axis enters the tube without hitting it; with caps it hits.
  EXPECT_FALSE(pipe.Intersect(MakeRay({5, -3, 0}, {0, 1, 0}), 0, 100, hit));
  pipe.caps = true;
  ASSERT_TRUE(pipe.Intersect(MakeRay({5, -3, 0}, {0, 1, 0}), 0, 100, hit));
  EXPECT_NEAR(hit.t, 2.0, 1e-12);

  ConeShape reducer;
  reducer.start = Vec3(0, 0, 2);
  reducer.end = Vec3(0, 0, 3);
  reducer.start_radius = 0.2;
  reducer.end_radius = 0.1;
  ASSERT_TRUE(reducer.Prepare().ok());
  ASSERT_TRUE(reducer.Intersect(MakeRay({-5, 0, 2.5}, {1, 0, 0}), 0, 100, hit));
  EXPECT_NEAR(hit.t, 5 - 0.15, 1e-12);
  const Vec3 expected_normal = Vec3(-1, 0, 0.1).normalized();
  EXPECT_NEAR(std::abs(hit.normal.dot(expected_normal)), 1.0, 1e-12);

  BoxShape box;
  box.center = Vec3(3, 0, 0);
  box.size = Vec3(1, 2, 2);
  box.rotation = AxisAngleRotation(Vec3::UnitZ(), 45 * kDeg);
  ASSERT_TRUE(box.Prepare().ok());
  ASSERT_TRUE(box.Intersect(MakeRay({0, 0, 0}, {1, 0, 0}), 0, 100, hit));
  // Rotated by 45°: the ray meets the face x' = -0.5 at 3 - 0.5·√2.
  EXPECT_NEAR(hit.t, 3 - 0.5 * std::sqrt(2.0), 1e-12);
  ASSERT_TRUE(box.Intersect(MakeRay({3, 0, 0}, {0, 0, 1}), 0, 100, hit));  // from inside
  EXPECT_NEAR(hit.t, 1.0, 1e-12);

  PolygonShape l_shape;  // non-convex
  l_shape.vertices = {{0, 0, 1}, {2, 0, 1}, {2, 1, 1}, {1, 1, 1}, {1, 2, 1}, {0, 2, 1}};
  ASSERT_TRUE(l_shape.Prepare().ok());
  EXPECT_TRUE(l_shape.Intersect(MakeRay({0.5, 1.5, 0}, {0, 0, 1}), 0, 100, hit));
  EXPECT_NEAR(hit.t, 1.0, 1e-12);
  EXPECT_FALSE(l_shape.Intersect(MakeRay({1.5, 1.5, 0}, {0, 0, 1}), 0, 100, hit));
  l_shape.vertices[2].z() = 1.1;
  EXPECT_FALSE(l_shape.Prepare().ok());
}

TEST(SimulatorGeometry, QuarticRootsAreAllFoundInOrder) {
  // (x + 0.5)(x - 1)(x - 1.001)(x - 3.25): two roots a millimetre apart.
  const double r[4] = {-0.5, 1.0, 1.001, 3.25};
  double c[5] = {1, 0, 0, 0, 0};
  for (double root : r) {
    double next[5] = {0, 0, 0, 0, 0};
    for (int i = 0; i < 4; ++i) {
      next[i + 1] += c[i];
      next[i] -= root * c[i];
    }
    std::copy(next, next + 5, c);
  }
  double roots[4];
  ASSERT_EQ(PolynomialRootsInInterval(c, 4, -10, 10, roots), 4);
  for (int i = 0; i < 4; ++i)
    EXPECT_NEAR(roots[i], r[i], 1e-12);
  ASSERT_EQ(PolynomialRootsInInterval(c, 4, 0, 2, roots), 2);
  EXPECT_NEAR(roots[0], 1.0, 1e-12);
  const double none[5] = {1, 0, 1, 0, 1};  // x⁴ + x² + 1 > 0
  EXPECT_EQ(PolynomialRootsInInterval(none, 4, -10, 10, roots), 0);
}

// Reference for the torus: march along the ray on the implicit function, bisect the first sign
// change whose point lies in the sweep.
double TorusByMarching(const TorusShape& torus, const Ray& ray, double tmax) {
  auto f = [&](double t) {
    const Vec3 p = torus.frame.transpose() * (ray.origin + t * ray.direction - torus.center);
    const double R = torus.major_radius, r = torus.minor_radius;
    const double q = p.squaredNorm() + R * R - r * r;
    return q * q - 4 * R * R * (p.x() * p.x() + p.y() * p.y());
  };
  auto in_sweep = [&](double t) {
    const Vec3 p = torus.frame.transpose() * (ray.origin + t * ray.direction - torus.center);
    double a = std::atan2(p.y(), p.x());
    if (a < 0) a += 2 * kPi;
    return a <= torus.sweep;
  };
  const double step = 1e-4;
  double prev = f(0);
  for (double t = step; t < tmax; t += step) {
    const double value = f(t);
    if ((prev < 0) != (value < 0)) {
      double lo = t - step, hi = t;
      for (int i = 0; i < 80; ++i) {
        const double mid = 0.5 * (lo + hi);
        if ((f(lo) < 0) != (f(mid) < 0))
          hi = mid;
        else
          lo = mid;
      }
      if (in_sweep(lo)) return lo;
    }
    prev = value;
  }
  return kInfinity;
}

TEST(SimulatorGeometry, TorusSegmentMatchesMarchedImplicitSurface) {
  TorusShape elbow;
  elbow.center = Vec3(2, 1, 0.5);
  elbow.axis = Vec3(0.2, 1, 0.1);
  elbow.start_direction = Vec3(0, 0, 1);
  elbow.major_radius = 0.3048;
  elbow.minor_radius = 0.10955;
  elbow.sweep = 90 * kDeg;
  ASSERT_TRUE(elbow.Prepare().ok());
  const Aabb bounds = elbow.Bounds();
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> unit(-1, 1);
  int hits = 0;
  for (int k = 0; k < 300; ++k) {
    const Vec3 origin = elbow.center + Vec3(unit(random), unit(random), unit(random)) * 1.5;
    const Vec3 target =
        bounds.Center() +
        0.5 *
            (bounds.max - bounds.min).cwiseProduct(Vec3(unit(random), unit(random), unit(random)));
    const Ray ray = MakeRay(origin, target - origin);
    Hit hit;
    const bool found = elbow.Intersect(ray, 1e-9, 5, hit);
    const double reference = TorusByMarching(elbow, ray, 5);
    if (!found) {
      EXPECT_FALSE(reference < kInfinity) << "ray " << k << " missed, reference t=" << reference;
      continue;
    }
    ++hits;
    EXPECT_NEAR(hit.t, reference, 1e-7) << "ray " << k;
    // The hit lies on the tube: distance to the centre circle equals the minor radius.
    const Vec3 p = elbow.frame.transpose() * (ray.origin + hit.t * ray.direction - elbow.center);
    const double ring = std::hypot(p.x(), p.y()) - elbow.major_radius;
    EXPECT_NEAR(std::hypot(ring, p.z()), elbow.minor_radius, 1e-10);
    // Every hit lies inside the bounds the BVH uses.
    const Vec3 w = ray.origin + hit.t * ray.direction;
    EXPECT_TRUE((w.array() >= bounds.min.array() - 1e-12).all() &&
                (w.array() <= bounds.max.array() + 1e-12).all());
  }
  EXPECT_GT(hits, 50);
}

TEST(SimulatorGeometry, HeightFieldIsAClosedBlockUnderItsSurface) {
  HeightFieldShape field;
  field.origin = Vec3(0, 0, 1);
  field.size = Vec2(4, 2);
  field.cell = 0.1;
  field.base = 1;
  ASSERT_TRUE(field.Prepare().ok());
  Hit hit;
  // Flat: from above it is the plane z = 1.
  ASSERT_TRUE(field.Intersect(MakeRay({1.234, 0.77, 5}, {0.1, 0.05, -1}), 0, 100, hit));
  EXPECT_NEAR((Vec3(1.234, 0.77, 5) + hit.t * Vec3(0.1, 0.05, -1).normalized()).z(), 1.0, 1e-12);
  EXPECT_NEAR(hit.normal.z(), 1.0, 1e-12);
  // From the side below the surface: the wall.
  ASSERT_TRUE(field.Intersect(MakeRay({-3, 1, 0.5}, {1, 0, 0}), 0, 100, hit));
  EXPECT_NEAR(hit.t, 3.0, 1e-12);
  EXPECT_NEAR(hit.normal.x(), -1.0, 1e-12);
  // A dent: the ray straight down into its centre reaches the dent's depth.
  field.dents.push_back(HeightFieldDent{Vec2(2, 1), Vec2(0.5, 0.5), 0.4});
  field.noise.amplitude = 0.01;
  ASSERT_TRUE(field.Prepare().ok());
  ASSERT_TRUE(field.Intersect(MakeRay({2, 1, 5}, {0, 0, -1}), 0, 100, hit));
  EXPECT_NEAR(5 - hit.t, 1 + field.SurfaceHeight(2, 1), 1e-9);
  EXPECT_LT(5 - hit.t, 0.62);
  // A slanted ray from inside the cavity meets its far rim exactly on the triangulated surface.
  ASSERT_TRUE(field.Intersect(MakeRay({2.0, 1.0, 0.7}, {1, 0.2, 0.25}), 0, 100, hit));
  const Vec3 p = Vec3(2.0, 1.0, 0.7) + hit.t * Vec3(1, 0.2, 0.25).normalized();
  EXPECT_GT(p.x(), 2.2);
  EXPECT_NEAR(p.z() - 1, field.SurfaceHeight(p.x(), p.y()), 1e-9);
}

TEST(SimulatorBvh, NearestHitEqualsBruteForceOnPipeRack) {
  const Scene scene = Builtin("pipe-rack");
  ASSERT_GE(scene.objects.size(), 500u);
  const RayCaster caster(scene.objects);
  std::mt19937_64 random(11);
  std::uniform_real_distribution<double> x(-8, 56), y(-13, 13), z(0.5, 11), d(-1, 1);
  for (int k = 0; k < 3000; ++k) {
    const Ray ray = MakeRay({x(random), y(random), z(random)}, {d(random), d(random), d(random)});
    CastResult fast;
    caster.Cast(ray, 1e-9, 200, fast);
    double best = 200;
    std::int32_t best_object = -1;
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
      Hit hit;
      if (IntersectShape(scene.objects[i].shape, ray, 1e-9, best, hit)) {
        best = hit.t;
        best_object = static_cast<std::int32_t>(i);
      }
    }
    ASSERT_EQ(fast.object >= 0, best_object >= 0) << "ray " << k;
    if (best_object >= 0) {
      EXPECT_NEAR(fast.t, best, 1e-12) << "ray " << k;
    }
  }
}

}  // namespace
}  // namespace asbuilt::sim
