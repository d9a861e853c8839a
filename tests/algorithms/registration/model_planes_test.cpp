// The planes of a solid model (its planar faces, read from a STEP file) and the lines where they
// meet: a rotated box's 6 planes and 12 edges, a pipe's flat ends only, and bad files; a mesh of
// few large triangles by its faces.
#include "algorithms/registration/model_planes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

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
  EXPECT_EQ(found->merged, 6u);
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

}  // namespace
}  // namespace asbuilt
