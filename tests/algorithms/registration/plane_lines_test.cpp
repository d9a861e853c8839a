// The lines where planes meet (seed 001 §4.3.1), clipped to where both planes are supported: a
// box corner of three planes with supports of different extents, the pairs that give no line
// (parallel, too shallow an angle, supports that never meet), and the lines of a meshed box.
#include "algorithms/registration/plane_lines.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "algorithms/registration/gauss_map_planes.hpp"
#include "tests/algorithms/registration/plane_meshes.hpp"

namespace asbuilt {
namespace {

double Dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

double Length(const PlaneLine& l) {
  const Vec3 d{l.end[0] - l.start[0], l.end[1] - l.start[1], l.end[2] - l.start[2]};
  return std::sqrt(Dot(d, d));
}

// Points of a rectangle origin + a·u + b·v, a, b ∈ [0, 1], every 2 cm.
PlaneAccumulator Rectangle(const Vec3& origin, const Vec3& u, const Vec3& v, const Vec3& normal) {
  PlaneAccumulator plane(0.05);
  const double lu = std::sqrt(Dot(u, u)), lv = std::sqrt(Dot(v, v));
  const int nu = static_cast<int>(std::lround(lu / 0.02)),
            nv = static_cast<int>(std::lround(lv / 0.02));
  for (int i = 0; i <= nu; ++i)
    for (int j = 0; j <= nv; ++j) {
      const double a = static_cast<double>(i) / nu, b = static_cast<double>(j) / nv;
      plane.Add({origin[0] + a * u[0] + b * v[0], origin[1] + a * u[1] + b * v[1],
                 origin[2] + a * u[2] + b * v[2]},
                normal, 1.0);
    }
  return plane;
}

struct Planes {
  std::vector<SupportedPlane> planes;
  std::vector<PlaneSupport> supports;
  void Add(const PlaneAccumulator& a) {
    planes.push_back(a.Plane());
    supports.push_back(a.Support());
  }
};

const PlaneLine* LineOf(const PlaneLines& lines, std::uint32_t a, std::uint32_t b) {
  for (const PlaneLine& l : lines.lines)
    if (l.plane_a == a && l.plane_b == b) return &l;
  return nullptr;
}

// The parameter of p along the line.
double At(const PlaneLine& l, const Vec3& p) {
  return Dot({p[0] - l.point[0], p[1] - l.point[1], p[2] - l.point[2]}, l.direction);
}

TEST(PlaneLines, BoxCornerLinesAreClippedToTheCommonSupport) {
  Planes s;
  // A corner at the origin, its supports stopping 4 cm short of the edges (as clustering leaves
  // them: the windows there see two planes).
  s.Add(Rectangle({0.04, 0.04, 0}, {2, 0, 0}, {0, 3, 0}, {0, 0, 1}));  // 0: floor to x 2.04, y 3.04
  s.Add(Rectangle({0, 0.04, 0.04}, {0, 1.5, 0}, {0, 0, 2}, {1, 0, 0}));  // 1: wall x = 0, y ≤ 1.54
  s.Add(Rectangle({0.04, 0, 0.04}, {1, 0, 0}, {0, 0, 2.5}, {0, 1, 0}));  // 2: wall y = 0, x ≤ 1.04
  s.Add(Rectangle({10, 10, 0.04}, {0, 2, 0}, {0, 0, 1}, {-1, 0, 0}));    // 3: wall x = 10, far off
  s.Add(Rectangle({0.04, 0.04, 2.04}, {1, 0, 0}, {0, 1, 0}, {0, 0, -1}));  // 4: ceiling ∥ floor
  const auto found = FindPlaneLines(s.planes, s.supports);
  ASSERT_TRUE(found.ok()) << found.status().ToString();
  // Pairs: 0-1 0-2 0-3 1-2 1-4 2-3 2-4 3-4 (0-4 and 1-3 parallel).
  EXPECT_EQ(found->pairs, 8u);
  const struct {
    std::uint32_t a, b;
    Vec3 from, to;  // the common support's ends on the line
  } expected[] = {{0, 1, {0, 0.04, 0}, {0, 1.54, 0}},
                  {0, 2, {0.04, 0, 0}, {1.04, 0, 0}},
                  {1, 2, {0, 0, 0.04}, {0, 0, 2.04}},
                  {1, 4, {0, 0.04, 2.04}, {0, 1.04, 2.04}},
                  {2, 4, {0.04, 0, 2.04}, {1.04, 0, 2.04}}};
  ASSERT_EQ(found->lines.size(), 5u);  // 0-3, 2-3, 3-4: supports that never meet
  EXPECT_EQ(found->unsupported, 3u);
  for (const auto& e : expected) {
    SCOPED_TRACE(std::to_string(e.a) + "-" + std::to_string(e.b));
    const PlaneLine* l = LineOf(*found, e.a, e.b);
    ASSERT_NE(l, nullptr);
    EXPECT_NEAR(l->angle_degrees, 90, 1e-9);
    // direction = n_a × n_b; the point on both planes, nearest the origin (⟂ the direction).
    const Vec3& na = s.planes[e.a].normal;
    const Vec3& nb = s.planes[e.b].normal;
    const Vec3 cross{na[1] * nb[2] - na[2] * nb[1], na[2] * nb[0] - na[0] * nb[2],
                     na[0] * nb[1] - na[1] * nb[0]};
    EXPECT_NEAR(Dot(cross, l->direction), 1, 1e-12);
    EXPECT_NEAR(Dot(l->point, l->direction), 0, 1e-9);
    EXPECT_NEAR(Dot(na, l->point) + s.planes[e.a].offset, 0, 1e-9);
    EXPECT_NEAR(Dot(nb, l->point) + s.planes[e.b].offset, 0, 1e-9);
    // Start before end along the direction; the ends where both supports reach, within a voxel.
    EXPECT_GT(At(*l, l->end), At(*l, l->start));
    const double lo = std::min(At(*l, e.from), At(*l, e.to)),
                 hi = std::max(At(*l, e.from), At(*l, e.to));
    EXPECT_NEAR(At(*l, l->start), lo, 0.05);
    EXPECT_NEAR(At(*l, l->end), hi, 0.05);
  }
}

TEST(PlaneLines, ShallowAnglesAndShortSegmentsGiveNoLine) {
  Planes s;
  s.Add(Rectangle({0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0, 0, 1}));
  const double t = std::tan(10 * M_PI / 180);  // a plane 10° off the first, meeting it at x = 2
  s.Add(Rectangle({2, 0, 0}, {2, 0, 2 * t}, {0, 2, 0},
                  {-std::sin(10 * M_PI / 180), 0, std::cos(10 * M_PI / 180)}));
  auto found = FindPlaneLines(s.planes, s.supports);
  ASSERT_TRUE(found.ok());
  EXPECT_EQ(found->pairs, 0u);
  PlaneLineOptions options;
  options.min_angle_degrees = 5;
  found = FindPlaneLines(s.planes, s.supports, options);
  ASSERT_TRUE(found.ok());
  ASSERT_EQ(found->lines.size(), 1u);
  EXPECT_NEAR(found->lines[0].angle_degrees, 10, 1e-6);
  EXPECT_NEAR(Length(found->lines[0]), 2, 0.1);
  options.min_length = 2.5;
  found = FindPlaneLines(s.planes, s.supports, options);
  ASSERT_TRUE(found.ok());
  EXPECT_TRUE(found->lines.empty());
  EXPECT_EQ(found->short_dropped, 1u);
  EXPECT_FALSE(IntersectPlanes(s.planes[0], s.planes[0]).has_value());
  EXPECT_EQ(FindPlaneLines(s.planes, std::span(s.supports).first(1)).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(PlaneLines, AMeshedBoxHasTwelveEdges) {
  const auto box = testing::BoxMesh(2.0, 1.5, 1.0, 0.05);
  const auto planes = FindMeshPlanes(box.vertices, box.triangles, GaussMapOptions{});
  ASSERT_TRUE(planes.ok());
  ASSERT_EQ(planes->planes.size(), 6u);
  const auto found = FindPlaneLines(planes->planes, planes->supports);
  ASSERT_TRUE(found.ok());
  EXPECT_EQ(found->pairs, 12u);
  ASSERT_EQ(found->lines.size(), 12u);
  int along[3] = {0, 0, 0};
  for (const PlaneLine& l : found->lines) {
    const int axis = std::abs(l.direction[0]) > 0.99 ? 0 : std::abs(l.direction[1]) > 0.99 ? 1 : 2;
    ++along[axis];
    const double size[3] = {2.0, 1.5, 1.0};
    // The faces' clusters stop a vertex or two short of the edges and corners.
    EXPECT_GT(Length(l), size[axis] - 0.35);
    EXPECT_LT(Length(l), size[axis] + 0.05);
  }
  EXPECT_EQ(along[0], 4);
  EXPECT_EQ(along[1], 4);
  EXPECT_EQ(along[2], 4);
}

}  // namespace
}  // namespace asbuilt
