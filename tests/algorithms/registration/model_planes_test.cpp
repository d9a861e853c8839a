// The planes of a solid model (its planar faces, read from a STEP file) and the lines where they
// meet: a rotated box's 6 planes and 12 edges, a pipe's flat ends only, and bad files; a mesh of
// few large triangles by its faces, a tessellated cylinder's facets left out, faces that share no
// edge merged, and a model mesh's faces joined with the clustering of a finely meshed part.
#include "algorithms/registration/model_planes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <vector>

#include "algorithms/model/solids/model_export.hpp"
#include "algorithms/registration/plane_lines.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

double Dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

Feature BoxOf(const Vec3& centre, const Vec3& x_axis, const Vec3& size) {
  Feature f;
  f.id = 1;
  f.name = "box";
  BoxFeature box;
  box.centre = centre;
  box.x_axis = x_axis;
  box.y_axis = {-x_axis[1], x_axis[0], 0};
  box.size = size;
  f.geometry = box;
  return f;
}

TEST(ModelPlanes, AStepBoxHasSixPlanesAndTwelveLines) {
  testing::TempDir dir;
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
  const Vec3 centre{3, -2, 1.5}, size{2.0, 1.2, 0.8};
  const std::vector<Feature> model = {BoxOf(centre, {c, s, 0}, size)};
  ASSERT_TRUE(ExportModel(model, dir.Sub("box.step"), ModelFileFormat::kStep).ok());
  const auto found = FindStepPlanes(dir.Sub("box.step"));
  ASSERT_TRUE(found.ok()) << found.status().ToString();
  ASSERT_EQ(found->planes.size(), 6u);
  const Vec3 axes[3] = {{c, s, 0}, {-s, c, 0}, {0, 0, 1}};
  for (int a = 0; a < 3; ++a)
    for (const double sign : {1.0, -1.0}) {
      const Vec3 n{sign * axes[a][0], sign * axes[a][1], sign * axes[a][2]};
      // Outward: the face lies half the size from the centre along n.
      const double offset = -(Dot(n, centre) + size[a] / 2);
      int matches = 0;
      for (const SupportedPlane& p : found->planes) {
        if (Dot(p.normal, n) < 1 - 1e-9) continue;
        ++matches;
        EXPECT_NEAR(p.offset, offset, 1e-7);
        EXPECT_LT(p.rms, 1e-7);
        EXPECT_EQ(p.mean_confidence, 1);
      }
      EXPECT_EQ(matches, 1) << "axis " << a << " sign " << sign;
    }
  const auto lines = FindPlaneLines(found->planes, found->supports);
  ASSERT_TRUE(lines.ok());
  ASSERT_EQ(lines->lines.size(), 12u);
  for (const PlaneLine& l : lines->lines) {
    const Vec3 d{l.end[0] - l.start[0], l.end[1] - l.start[1], l.end[2] - l.start[2]};
    const double length = std::sqrt(Dot(d, d));
    int axis = 0;
    for (int a = 0; a < 3; ++a)
      if (std::abs(Dot(l.direction, axes[a])) > 0.999) axis = a;
    // The faces reach the edges: the segment is the edge, within the support's voxel.
    EXPECT_NEAR(length, size[axis], 0.1);
    EXPECT_NEAR(l.angle_degrees, 90, 1e-6);
  }
}

TEST(ModelPlanes, APipeHasOnlyItsFlatEndsAndBadFilesAreErrors) {
  testing::TempDir dir;
  Feature pipe;
  pipe.id = 1;
  PipeFeature geometry;
  geometry.start = {0, 0, 0};
  geometry.end = {2, 0, 0};
  geometry.outer_diameter = 0.2;
  geometry.wall_thickness = 0.01;
  pipe.geometry = geometry;
  ASSERT_TRUE(
      ExportModel(std::vector<Feature>{pipe}, dir.Sub("p.step"), ModelFileFormat::kStep).ok());
  const auto found = FindStepPlanes(dir.Sub("p.step"));
  ASSERT_TRUE(found.ok()) << found.status().ToString();
  ASSERT_EQ(found->planes.size(), 2u);  // the two annular ends
  EXPECT_NEAR(std::abs(found->planes[0].normal[0]), 1, 1e-9);
  const auto lines = FindPlaneLines(found->planes, found->supports);
  ASSERT_TRUE(lines.ok());
  EXPECT_TRUE(lines->lines.empty());  // parallel
  std::ofstream(dir.Sub("bad.step")) << "not a step file\n";
  EXPECT_FALSE(FindStepPlanes(dir.Sub("bad.step")).ok());
  EXPECT_FALSE(FindStepPlanes(dir.Sub("missing.step")).ok());
}

}  // namespace
}  // namespace asbuilt

namespace asbuilt {
namespace {

// A box mesh of 12 triangles (two per face, 8 vertices): far too few vertices for the Gauss-map
// clustering, its faces give the 6 planes and the lines give the 12 edges.
TEST(ModelPlanes, AMeshOfFewLargeTrianglesHasThePlanesOfItsFaces) {
  const std::vector<Vec3> v = {{0, 0, 0}, {4, 0, 0}, {4, 3, 0}, {0, 3, 0},
                               {0, 0, 2}, {4, 0, 2}, {4, 3, 2}, {0, 3, 2}};
  const std::vector<std::array<std::uint32_t, 3>> t = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7},
                                                       {0, 1, 5}, {0, 5, 4}, {1, 2, 6}, {1, 6, 5},
                                                       {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  const auto found = FindMeshFacePlanes(v, t);
  ASSERT_TRUE(found.ok()) << found.status().ToString();
  ASSERT_EQ(found->planes.size(), 6u);
  EXPECT_EQ(found->clusters, 6u);  // each face's two triangles share its diagonal: one patch
  EXPECT_EQ(found->merged, 0u);
  for (const SupportedPlane& p : found->planes) {
    const double d = std::abs(p.offset);
    EXPECT_TRUE(std::abs(d) < 1e-9 || std::abs(d - 2) < 1e-9 || std::abs(d - 3) < 1e-9 ||
                std::abs(d - 4) < 1e-9)
        << p.offset;
  }
  const auto lines = FindPlaneLines(found->planes, found->supports);
  ASSERT_TRUE(lines.ok());
  EXPECT_EQ(lines->lines.size(), 12u);
  const std::vector<std::array<std::uint32_t, 3>> bad = {{0, 1, 8}};
  EXPECT_EQ(FindMeshFacePlanes(v, bad).status().code(), StatusCode::kInvalidArgument);
}

using Triangles = std::vector<std::array<std::uint32_t, 3>>;

// The 4 × 3 × 2 m box of 12 triangles, wound outwards.
void AddBox(std::vector<Vec3>& v, Triangles& t) {
  const auto o = static_cast<std::uint32_t>(v.size());
  for (const Vec3& p : std::vector<Vec3>{
           {0, 0, 0}, {4, 0, 0}, {4, 3, 0}, {0, 3, 0}, {0, 0, 2}, {4, 0, 2}, {4, 3, 2}, {0, 3, 2}})
    v.push_back(p);
  for (const auto& f : Triangles{{0, 2, 1},
                                 {0, 3, 2},
                                 {4, 5, 6},
                                 {4, 6, 7},
                                 {0, 1, 5},
                                 {0, 5, 4},
                                 {1, 2, 6},
                                 {1, 6, 5},
                                 {2, 3, 7},
                                 {2, 7, 6},
                                 {3, 0, 4},
                                 {3, 4, 7}})
    t.push_back({o + f[0], o + f[1], o + f[2]});
}

// A column of radius 0.3 m and 54 facets (the simulator's 0.5 mm chord), 3.5 cm wide each, its
// axis vertical at (x, y), open at both ends.
void AddColumn(std::vector<Vec3>& v, Triangles& t, double x, double y) {
  const int n = 54;
  const auto o = static_cast<std::uint32_t>(v.size());
  for (int k = 0; k < n; ++k) {
    const double a = 2 * M_PI * k / n;
    v.push_back({x + 0.3 * std::cos(a), y + 0.3 * std::sin(a), 0});
    v.push_back({x + 0.3 * std::cos(a), y + 0.3 * std::sin(a), 6});
  }
  for (std::uint32_t k = 0; k < n; ++k) {
    const std::uint32_t b0 = o + 2 * k, t0 = b0 + 1, b1 = o + 2 * ((k + 1) % n), t1 = b1 + 1;
    t.push_back({b0, b1, t1});
    t.push_back({b0, t1, t0});
  }
}

TEST(ModelPlanes, TheFacetsOfATessellatedColumnAreNoPlanesAndAreCounted) {
  std::vector<Vec3> v;
  Triangles t;
  AddBox(v, t);
  AddColumn(v, t, 10, 0);
  const auto found = FindMeshFacePlanes(v, t);
  ASSERT_TRUE(found.ok()) << found.status().ToString();
  EXPECT_EQ(found->planes.size(), 6u);
  EXPECT_EQ(found->discarded_clusters, 54u);  // one strip a facet
  EXPECT_EQ(found->discarded_points, 108u);   // their triangles
  // With no width asked for, every facet is a plane.
  const auto all = FindMeshFacePlanes(v, t, GaussMapOptions::ForModels(), 0);
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->planes.size(), 60u);
}

// An STL-like mesh repeats each triangle's vertices: its faces share no edge, and a face's
// triangles are merged as coplanar patches.
TEST(ModelPlanes, TrianglesOfOneFaceThatShareNoEdgeAreOnePlane) {
  std::vector<Vec3> welded;
  Triangles welded_t;
  AddBox(welded, welded_t);
  std::vector<Vec3> v;
  Triangles t;
  for (const auto& f : welded_t) {
    const auto o = static_cast<std::uint32_t>(v.size());
    for (const std::uint32_t i : f)
      v.push_back(welded[i]);
    t.push_back({o, o + 1, o + 2});
  }
  const auto found = FindMeshFacePlanes(v, t);
  ASSERT_TRUE(found.ok()) << found.status().ToString();
  EXPECT_EQ(found->planes.size(), 6u);
  EXPECT_EQ(found->clusters, 12u);
  EXPECT_EQ(found->merged, 6u);
}

// A model mesh whose box is drawn with 12 triangles and whose plate was meshed from a scan (2 cm
// vertices, 1 mm of noise, so neighbouring triangles differ by degrees): the faces give the box,
// the clustering the plate, the join both; a clustered plane on a face plane is joined to it.
TEST(ModelPlanes, AModelMeshHasItsFacesPlanesAndTheClusteringsPlaneOfAScannedPart) {
  std::vector<Vec3> v;
  Triangles t;
  AddBox(v, t);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0, 0.001);
  const int n = 60;  // 1.2 m square, upright at x = 8, facing −x
  const auto o = static_cast<std::uint32_t>(v.size());
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      v.push_back({8 + noise(rng), 0.02 * i, 0.02 * j});
  for (int i = 0; i + 1 < n; ++i)
    for (int j = 0; j + 1 < n; ++j) {
      const std::uint32_t a = o + i * n + j, b = a + n, c = b + 1, d = a + 1;
      t.push_back({a, d, c});
      t.push_back({a, c, b});
    }
  const auto faces = FindMeshFacePlanes(v, t);
  const auto clustered = FindMeshPlanes(v, t, GaussMapOptions{});
  const auto joined = FindMeshModelPlanes(v, t);
  ASSERT_TRUE(faces.ok() && clustered.ok() && joined.ok());
  EXPECT_EQ(faces->planes.size(), 6u);  // the plate's patches are slivers
  ASSERT_EQ(clustered->planes.size(), 1u);
  EXPECT_NEAR(std::abs(clustered->planes[0].offset), 8, 0.002);
  ASSERT_EQ(joined->planes.size(), 7u);
  bool plate = false;
  for (const SupportedPlane& p : joined->planes)
    plate = plate || std::abs(std::abs(p.offset) - 8) < 0.002;
  EXPECT_TRUE(plate);

  // The same plate on the box's x = 0 face: one plane, the plate's support joined to the face's.
  for (std::size_t k = o; k < v.size(); ++k)
    v[k][0] -= 8 + 1e-4;
  const auto on_face = FindMeshModelPlanes(v, t);
  ASSERT_TRUE(on_face.ok());
  EXPECT_EQ(on_face->planes.size(), 6u);
  EXPECT_GE(on_face->merged, 1u);
}

}  // namespace
}  // namespace asbuilt
