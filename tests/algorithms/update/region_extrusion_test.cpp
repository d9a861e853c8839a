// The extruded cover (criterion 3, region_extrusion.hpp) through CloseRegion with the model: a
// V-notch breach whose border runs over a façade and the terrace's top (the seed's one plane
// folds) closed and applied, H = S − G* valid and short of the notch's volume by nothing; a dent
// in a cylinder, its border curved in space, closed to the dent's volume; a slit tube deep inside
// a large model, which no cover closes, a clear error naming both covers tried; an open model.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "algorithms/update/distance_field.hpp"
#include "algorithms/update/mesh_validity.hpp"
#include "algorithms/update/region_closing.hpp"
#include "algorithms/update/solid_boolean.hpp"

namespace asbuilt {
namespace {

// The box [lo, hi], wound outward.
TriangleMesh BoxMesh(const Vec3& lo, const Vec3& hi) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.push_back(
        {(i & 1) ? hi[0] : lo[0], (i & 2) ? hi[1] : lo[1], (i & 4) ? hi[2] : lo[2]});
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

void FlipTowards(TriangleMesh& m, const Vec3& air) {
  double dot = 0;
  for (const auto& t : m.triangles) {
    const Vec3 &a = m.vertices[t[0]], &b = m.vertices[t[1]], &c = m.vertices[t[2]];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    dot += (u[1] * v[2] - u[2] * v[1]) * air[0] + (u[2] * v[0] - u[0] * v[2]) * air[1] +
           (u[0] * v[1] - u[1] * v[0]) * air[2];
  }
  if (dot < 0)
    for (auto& t : m.triangles)
      std::swap(t[1], t[2]);
}

// The simulator's breach (monument-damaged): a V notch in the façade y = y0 of a terrace whose
// top is z = 2, apex z = 0.6, 3 m wide at the top, 1.6 m deep — its two walls and its back wall
// as one patch (an unfolded grid s ∈ [0, 3] × z, the walls' bottom rows the same line), shifted
// by `shift`. Removed volume ½ · 3 · 1.4 · 1.6 = 3.36 m³.
TriangleMesh NotchPatch(double x0, double y0, const Vec3& shift = {0, 0, 0}, int n = 16) {
  const double apex = 0.6, top = 2.0, depth = 1.6, slope = 1.5 / (top - apex);
  const int ns = 3 * n, nz = 24;
  TriangleMesh m;
  const auto at = [&](int i, int k) {
    const double z = apex + (top - apex) * k / nz, w = slope * (z - apex);
    Vec3 p;
    if (i <= n) {  // left wall, façade to back
      p = {x0 - w, y0 + depth * i / n, z};
    } else if (i <= 2 * n) {  // back wall, left to right
      p = {x0 - w + 2 * w * (i - n) / n, y0 + depth, z};
    } else {  // right wall, back to façade: its bottom row is the left wall's, the same points
      p = {x0 + w, y0 + depth * (ns - i) / n, z};
    }
    return Vec3{p[0] + shift[0], p[1] + shift[1], p[2] + shift[2]};
  };
  for (int k = 0; k <= nz; ++k)
    for (int i = 0; i <= ns; ++i)
      m.vertices.push_back(at(i, k));
  const auto index = [&](int i, int k) { return static_cast<std::uint32_t>(k * (ns + 1) + i); };
  for (int k = 0; k < nz; ++k)
    for (int i = 0; i < ns; ++i) {
      m.triangles.push_back({index(i, k), index(i + 1, k), index(i + 1, k + 1)});
      m.triangles.push_back({index(i, k), index(i + 1, k + 1), index(i, k + 1)});
    }
  FlipTowards(m, {0, -1, 1});  // the notch's air: out of the façade and up
  return m;
}

void ExpectValid(const TriangleMesh& mesh, const char* what) {
  const auto report = CheckMeshValidity(mesh);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  EXPECT_TRUE(report->Valid()) << what << ": " << report->Summary();
}

TEST(RegionExtrusion, BreachOverFacadeAndTopIsClosedAndRemovesItsVolume) {
  // The façade and the top 5 mm beyond the notch's border, as a scanned border lies inside the
  // model by the threshold (a border exactly on S's faces is a coplanar contact CGAL's
  // corefinement rounds into an invalid H).
  const double sink = 0.005;
  const TriangleMesh s = BoxMesh({0, -15 - sink, 0}, {12, 15, 2 + sink});
  const TriangleMesh patch = NotchPatch(6, -15);
  const auto model = DistanceModel::Build(s);
  ASSERT_TRUE(model.ok());
  const auto closed = CloseRegion(patch, RegionSide::kRemoved, {}, model->get());
  ASSERT_TRUE(closed.ok()) << closed.status().ToString();
  EXPECT_EQ(closed->report.criterion, 3);
  EXPECT_GE(closed->report.extrusion_tries, 1u);
  // Pushed outward: the mean of the façade's and the top's normals, weighted by border length.
  const Vec3& d = closed->report.extrusion_direction;
  EXPECT_LT(d[1], 0);
  EXPECT_GT(d[2], 0);
  ExpectValid(closed->mesh, "G*");
  const UpdateRegion region{closed->mesh, RegionSide::kRemoved, "breach"};
  const auto h = UpdateSolid(s, std::span(&region, 1));
  ASSERT_TRUE(h.ok()) << h.status().ToString();
  ExpectValid(h->mesh, "H");
  // The cover lies wholly outside S: S − G* takes exactly the notch and the 5 mm of S over its
  // openings in the façade (2.1 m²) and the top (4.8 m²).
  EXPECT_NEAR(h->regions[0].volume, 3.36, 0.02 * 3.36);
  EXPECT_NEAR(h->regions[0].volume, 3.36 + sink * (2.1 + 4.8), 1e-3);
}

// Seen from a station in front of it, the breach is extruded towards the scanner (the air the
// scanner saw inside S), not along the model normal: the cover leaves the notch horizontally, so
// the 5 mm of S over its opening in the top stays (the station cannot see it) and only the notch
// and the façade's 5 mm over its opening are removed.
TEST(RegionExtrusion, ARemovedPatchSeenFromAStationIsExtrudedTowardsIt) {
  const double sink = 0.005;
  const TriangleMesh s = BoxMesh({0, -15 - sink, 0}, {12, 15, 2 + sink});
  const auto model = DistanceModel::Build(s);
  ASSERT_TRUE(model.ok());
  CloseParams params;
  params.station = Vec3{6, -23, 1.3};
  const auto closed = CloseRegion(NotchPatch(6, -15), RegionSide::kRemoved, params, model->get());
  ASSERT_TRUE(closed.ok()) << closed.status().ToString();
  EXPECT_EQ(closed->report.criterion, 3);
  const Vec3& d = closed->report.extrusion_direction;
  // Towards the station from the patch (within the 5° tilts tried about it).
  const Vec3 view = {0, -23 + 14.2, 1.3 - 1.5};
  const double norm = std::sqrt(view[0] * view[0] + view[1] * view[1] + view[2] * view[2]);
  EXPECT_GT((d[0] * view[0] + d[1] * view[1] + d[2] * view[2]) / norm, std::cos(0.15));
  ExpectValid(closed->mesh, "G*");
  const UpdateRegion region{closed->mesh, RegionSide::kRemoved, "breach"};
  const auto h = UpdateSolid(s, std::span(&region, 1));
  ASSERT_TRUE(h.ok()) << h.status().ToString();
  ExpectValid(h->mesh, "H");
  EXPECT_NEAR(h->regions[0].volume, 3.36, 0.02 * 3.36);
}

// A cylinder of radius r about the z axis, z ∈ [0, height], `segments` facets, wound outward.
TriangleMesh CylinderMesh(double r, double height, int segments) {
  TriangleMesh m;
  for (int k = 0; k < 2; ++k)
    for (int i = 0; i < segments; ++i) {
      const double a = 2 * std::numbers::pi * i / segments;
      m.vertices.push_back({r * std::cos(a), r * std::sin(a), k * height});
    }
  const auto n = static_cast<std::uint32_t>(segments);
  m.vertices.push_back({0, 0, 0});
  m.vertices.push_back({0, 0, height});
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t j = (i + 1) % n;
    m.triangles.push_back({i, j, n + j});
    m.triangles.push_back({i, n + j, n + i});
    m.triangles.push_back({2 * n, j, i});
    m.triangles.push_back({2 * n + 1, n + i, n + j});
  }
  return m;
}

TEST(RegionExtrusion, CurvedBorderOfADentInACylinderIsClosed) {
  const double radius = 2, sink = 5e-4, dent = 0.3, half = std::numbers::pi / 3;
  const int segments = 256;
  const TriangleMesh s = CylinderMesh(radius, 4, segments);
  // The dent: θ ∈ [−60°, 60°], z ∈ [1, 3], its border on the wall (sunk 0.5 mm, inside the
  // facets), so the border is an arc over 120° in space: not planar.
  const auto depth = [&](double theta, double z) {
    return dent * std::pow(std::cos(theta / half * std::numbers::pi / 2), 2) *
           std::pow(std::sin((z - 1) / 2 * std::numbers::pi), 2);
  };
  const int nt = 96, nz = 48;
  TriangleMesh patch;
  for (int k = 0; k <= nz; ++k)
    for (int i = 0; i <= nt; ++i) {
      const double theta = -half + 2 * half * i / nt, z = 1 + 2.0 * k / nz;
      const double r = radius - sink - depth(theta, z);
      patch.vertices.push_back({r * std::cos(theta), r * std::sin(theta), z});
    }
  for (int k = 0; k < nz; ++k)
    for (int i = 0; i < nt; ++i) {
      const auto v = [&](int a, int b) { return static_cast<std::uint32_t>(b * (nt + 1) + a); };
      patch.triangles.push_back({v(i, k), v(i, k + 1), v(i + 1, k + 1)});
      patch.triangles.push_back({v(i, k), v(i + 1, k + 1), v(i + 1, k)});
    }
  FlipTowards(patch, {1, 0, 0});
  const auto model = DistanceModel::Build(s);
  ASSERT_TRUE(model.ok());
  const auto closed = CloseRegion(patch, RegionSide::kRemoved, {}, model->get());
  ASSERT_TRUE(closed.ok()) << closed.status().ToString();
  EXPECT_EQ(closed->report.criterion, 3);
  EXPECT_GT(closed->report.plane_rms, CloseParams{}.epsilon);
  ExpectValid(closed->mesh, "G*");
  const UpdateRegion region{closed->mesh, RegionSide::kRemoved, "dent"};
  const auto h = UpdateSolid(s, std::span(&region, 1));
  ASSERT_TRUE(h.ok()) << h.status().ToString();
  ExpectValid(h->mesh, "H");
  // The truth: between the faceted wall (its polar radius) and the dent, by quadrature.
  double truth = 0;
  const int qt = 1200, qz = 400;
  const double facet = 2 * std::numbers::pi / segments;
  for (int i = 0; i < qt; ++i)
    for (int k = 0; k < qz; ++k) {
      const double theta = -half + 2 * half * (i + 0.5) / qt, z = 1 + 2.0 * (k + 0.5) / qz;
      const double local = theta - facet * (std::floor(theta / facet) + 0.5);
      const double wall = radius * std::cos(facet / 2) / std::cos(local);
      const double r = radius - sink - depth(theta, z);
      truth += (wall * wall - r * r) / 2 * (2 * half / qt) * (2.0 / qz);
    }
  EXPECT_NEAR(h->regions[0].volume, truth, 0.02 * truth);
}

// A tube's wall open along a slit (340° of it): its border, two arcs and the slit's sides, folds
// under a projection along any direction.
TriangleMesh SlitTubePatch(double radius, double height) {
  const int nt = 68, nz = 8;
  const double span = 340.0 / 180 * std::numbers::pi;
  TriangleMesh m;
  for (int k = 0; k <= nz; ++k)
    for (int i = 0; i <= nt; ++i) {
      const double a = span * i / nt;
      m.vertices.push_back({radius * std::cos(a), radius * std::sin(a), height * k / nz});
    }
  for (int k = 0; k < nz; ++k)
    for (int i = 0; i < nt; ++i) {
      const auto v = [&](int a, int b) { return static_cast<std::uint32_t>(b * (nt + 1) + a); };
      m.triangles.push_back({v(i, k), v(i + 1, k), v(i + 1, k + 1)});
      m.triangles.push_back({v(i, k), v(i + 1, k + 1), v(i, k + 1)});
    }
  return m;
}

TEST(RegionExtrusion, ABorderNoCoverClosesIsAClearError) {
  // The slit tube at the centre of a 100 m cube: no direction reaches the outside within the
  // patch's own size, and the seed's plane folds.
  const TriangleMesh s = BoxMesh({-50, -50, -50}, {50, 50, 50});
  const TriangleMesh patch = SlitTubePatch(1, 1);
  const auto model = DistanceModel::Build(s);
  ASSERT_TRUE(model.ok());
  const auto closed = CloseRegion(patch, RegionSide::kRemoved, {}, model->get());
  ASSERT_FALSE(closed.ok());
  const std::string text = closed.status().message();
  EXPECT_NE(text.find("no extrusion direction closes the region"), std::string::npos) << text;
  EXPECT_NE(text.find("does not reach the outside of the model"), std::string::npos) << text;
  EXPECT_NE(text.find("criterion 2"), std::string::npos) << text;
}

TEST(RegionExtrusion, AnOpenModelCannotBeExtrudedThrough) {
  TriangleMesh s = BoxMesh({0, -15, 0}, {12, 15, 2});
  s.triangles.pop_back();
  const auto model = DistanceModel::Build(s);
  ASSERT_TRUE(model.ok());
  const auto closed = CloseRegion(SlitTubePatch(1, 1), RegionSide::kRemoved, {}, model->get());
  ASSERT_FALSE(closed.ok());
  EXPECT_NE(closed.status().message().find("needs a closed model"), std::string::npos)
      << closed.status().ToString();
}

}  // namespace
}  // namespace asbuilt
