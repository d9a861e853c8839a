// Seed 001 §3.2.2.2 / Fig 3.3: each pathology made on purpose and reported by its name; closed
// meshes (cube, sphere, torus) valid.
#include "algorithms/update/mesh_validity.hpp"

#include <gtest/gtest.h>

#include "tests/algorithms/update/test_meshes.hpp"

namespace asbuilt {
namespace {

using test::CubeMesh;
using test::SphereMesh;
using test::TorusMesh;

MeshValidityReport Check(const TriangleMesh& mesh) {
  Result<MeshValidityReport> report = CheckMeshValidity(mesh);
  EXPECT_TRUE(report.ok()) << report.status().ToString();
  return report.ok() ? report.value() : MeshValidityReport{};
}

// Every pathology but `expected` is absent.
void ExpectOnly(const MeshValidityReport& r, std::initializer_list<MeshPathology> expected) {
  for (const PathologyFinding& f : r.findings) {
    const bool wanted = std::find(expected.begin(), expected.end(), f.pathology) != expected.end();
    EXPECT_EQ(f.count > 0, wanted) << MeshPathologyName(f.pathology) << ": " << r.Summary();
  }
}

TEST(MeshValidity, ClosedMeshesAreValid) {
  for (const TriangleMesh& mesh :
       {CubeMesh(), SphereMesh(1.5, 12, 24, {1, 2, 3}), TorusMesh(2, 0.5, 24, 12)}) {
    const MeshValidityReport r = Check(mesh);
    EXPECT_TRUE(r.Valid()) << r.Summary();
    EXPECT_EQ(r.Summary(), "valid");
    EXPECT_EQ(r.shells, 1u);
    EXPECT_EQ(r.edges * 2, r.triangles * 3);  // each edge in two triangles
    EXPECT_GT(r.signed_volume, 0);
  }
  EXPECT_DOUBLE_EQ(Check(CubeMesh(2)).signed_volume, 8);
}

TEST(MeshValidity, UnreferencedVertexNamed) {
  TriangleMesh m = CubeMesh();
  m.vertices.push_back({5, 5, 5});
  const MeshValidityReport r = Check(m);
  ExpectOnly(r, {MeshPathology::kUnreferencedVertices});
  const PathologyFinding& f = r.Of(MeshPathology::kUnreferencedVertices);
  EXPECT_EQ(f.count, 1u);
  ASSERT_EQ(f.examples.size(), 1u);
  EXPECT_EQ(f.examples[0].vertices, std::vector<std::uint32_t>{8});
  EXPECT_EQ(f.examples[0].position, (Vec3{5, 5, 5}));
  EXPECT_EQ(r.Summary(), "unreferenced vertices: 1 vertices");
}

TEST(MeshValidity, HoleIsAGap) {
  TriangleMesh m = CubeMesh();
  m.triangles.erase(m.triangles.begin() + 2);  // one triangle of the top
  const MeshValidityReport r = Check(m);
  ExpectOnly(r, {MeshPathology::kGaps});
  EXPECT_EQ(r.Of(MeshPathology::kGaps).count, 3u);
  EXPECT_EQ(r.Of(MeshPathology::kGaps).loops, 1u);
  EXPECT_EQ(r.Summary(), "gaps: 3 border edges in 1 loop");
  // Two holes far apart: two loops.
  TriangleMesh s = SphereMesh(1, 10, 20);
  s.triangles.erase(s.triangles.begin() + 100);
  s.triangles.erase(s.triangles.begin());
  EXPECT_EQ(Check(s).Of(MeshPathology::kGaps).loops, 2u);
}

TEST(MeshValidity, FlippedTriangleIsInconsistentOrientation) {
  TriangleMesh m = SphereMesh(1, 8, 16);
  std::swap(m.triangles[40][1], m.triangles[40][2]);
  const MeshValidityReport r = Check(m);
  ExpectOnly(r, {MeshPathology::kInconsistentOrientation});
  EXPECT_EQ(r.Of(MeshPathology::kInconsistentOrientation).count, 3u);  // its three edges
  for (const MeshExample& e : r.Of(MeshPathology::kInconsistentOrientation).examples)
    EXPECT_NE(std::find(e.triangles.begin(), e.triangles.end(), 40u), e.triangles.end());
}

TEST(MeshValidity, AllFlippedIsInward) {
  TriangleMesh m = TorusMesh(2, 0.5, 16, 8);
  for (auto& t : m.triangles)
    std::swap(t[1], t[2]);
  const MeshValidityReport r = Check(m);
  ExpectOnly(r, {MeshPathology::kInwardOrientation});
  EXPECT_EQ(r.Of(MeshPathology::kInwardOrientation).count, 1u);
  EXPECT_LT(r.signed_volume, 0);
}

TEST(MeshValidity, ThreeTrianglesOnAnEdgeAreADanglingSection) {
  // A fin: one triangle hanging from an edge of the cube (Fig 3.3 f).
  TriangleMesh m = CubeMesh();
  m.vertices.push_back({0.5, -1, 0});
  m.triangles.push_back({0, 1, 8});
  const MeshValidityReport r = Check(m);
  ExpectOnly(r, {MeshPathology::kDanglingSections, MeshPathology::kGaps});
  const PathologyFinding& f = r.Of(MeshPathology::kDanglingSections);
  EXPECT_EQ(f.count, 1u);
  ASSERT_EQ(f.examples.size(), 1u);
  EXPECT_EQ(f.examples[0].vertices, (std::vector<std::uint32_t>{0, 1}));
  EXPECT_EQ(f.examples[0].triangles.size(), 3u);
  EXPECT_EQ(f.examples[0].position, (Vec3{0.5, 0, 0}));
  // Two closed tetrahedra sharing an edge: non-manifold, nothing else wrong.
  TriangleMesh two;
  two.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, -1, 0}, {0, 0, -1}};
  two.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2},   // first: corners 0 1 2 3
                   {0, 1, 4}, {0, 5, 1}, {1, 5, 4}, {0, 4, 5}};  // second: 0 1 4 5, below
  const MeshValidityReport t = Check(two);
  ExpectOnly(t, {MeshPathology::kDanglingSections});
  EXPECT_EQ(t.Of(MeshPathology::kDanglingSections).count, 1u);
}

TEST(MeshValidity, ShellsTouchingAtAVertexAreADanglingSection) {
  TriangleMesh m = CubeMesh();
  TriangleMesh second = CubeMesh(1, {1, 1, 1});
  m.Append(second);
  // The second cube's corner (1,1,1) is vertex 8 + 0; make it the first cube's vertex 7.
  for (auto& t : m.triangles)
    for (auto& v : t)
      if (v == 8) v = 7;
  const MeshValidityReport r = Check(m);
  ExpectOnly(r, {MeshPathology::kDanglingSections, MeshPathology::kUnreferencedVertices});
  const PathologyFinding& f = r.Of(MeshPathology::kDanglingSections);
  EXPECT_EQ(f.count, 1u);
  ASSERT_EQ(f.examples.size(), 1u);
  EXPECT_EQ(f.examples[0].vertices, std::vector<std::uint32_t>{7});
  EXPECT_EQ(r.shells, 2u);
}

TEST(MeshValidity, OverlappingShellsSelfIntersect) {
  TriangleMesh m = CubeMesh();
  m.Append(SphereMesh(0.4, 8, 12, {1, 0.5, 0.5}));  // through the face x = 1
  const MeshValidityReport r = Check(m);
  ExpectOnly(r, {MeshPathology::kSelfIntersections});
  const PathologyFinding& f = r.Of(MeshPathology::kSelfIntersections);
  EXPECT_GT(f.count, 4u);
  ASSERT_FALSE(f.examples.empty());
  EXPECT_EQ(f.examples[0].triangles.size(), 2u);
  EXPECT_EQ(r.shells, 2u);
  // Disjoint shells do not.
  TriangleMesh apart = CubeMesh();
  apart.Append(SphereMesh(0.4, 8, 12, {3, 0.5, 0.5}));
  EXPECT_TRUE(Check(apart).Valid());
}

TEST(MeshValidity, FoldAndDuplicateFaceSelfIntersect) {
  // A duplicate triangle over the same three vertices.
  TriangleMesh m = CubeMesh();
  m.triangles.push_back(m.triangles[0]);
  const MeshValidityReport r = Check(m);
  EXPECT_GE(r.Of(MeshPathology::kSelfIntersections).count, 1u);
  EXPECT_EQ(r.Of(MeshPathology::kSelfIntersections).examples[0].triangles,
            (std::vector<std::uint32_t>{0, 12}));
  // A vertex pushed through the opposite face: triangles sharing a corner cross.
  TriangleMesh fold = CubeMesh();
  fold.vertices[7] = {0.5, 0.5, -0.5};
  const MeshValidityReport f = Check(fold);
  EXPECT_GT(f.Of(MeshPathology::kSelfIntersections).count, 0u) << f.Summary();
}

TEST(MeshValidity, TrianglesFoldedOntoTheirSharedEdgeOverlap) {
  // Bottom triangles 0 (0 2 1) and 1 (1 2 3) share the edge 1–2; vertex 3 moved into triangle 0's
  // side of it, in the same plane, folds triangle 1 over triangle 0.
  TriangleMesh m = CubeMesh();
  m.vertices[3] = {0.25, 0.25, 0};
  const MeshValidityReport r = Check(m);
  const PathologyFinding& f = r.Of(MeshPathology::kSelfIntersections);
  ASSERT_GT(f.count, 0u) << r.Summary();
  EXPECT_EQ(f.examples[0].triangles, (std::vector<std::uint32_t>{0, 1}));
}

// Axis-aligned faces finely gridded (the case whose boxes share a coordinate, checked on turned
// boxes): a valid box stays valid; two boxes touching along a face overlap there (each coplanar
// pair of the shared face is found), and 1e-9 apart they are valid again; a dent pushed through
// the bottom crosses it.
TEST(MeshValidity, GriddedAxisAlignedFacesFoundExactly) {
  using test::DentedBoxMesh;
  const TriangleMesh box = DentedBoxMesh(40, 1, 0);
  EXPECT_TRUE(Check(box).Valid()) << Check(box).Summary();
  auto shifted = [&](double dx) {
    TriangleMesh m = box;
    TriangleMesh other = DentedBoxMesh(40, 1, 0);
    for (auto& v : other.vertices)
      v[0] += dx;
    m.Append(other);
    return m;
  };
  const MeshValidityReport touching = Check(shifted(1));
  ExpectOnly(touching, {MeshPathology::kSelfIntersections});
  // Each of the face's 3200 triangles overlaps its mirror image at least.
  EXPECT_GE(touching.Of(MeshPathology::kSelfIntersections).count, 3200u);
  EXPECT_TRUE(Check(shifted(1 + 1e-9)).Valid());
  const TriangleMesh through = DentedBoxMesh(40, 1, 1.2);
  EXPECT_GT(Check(through).Of(MeshPathology::kSelfIntersections).count, 0u);
}

TEST(MeshValidity, DegenerateTriangleAndDanglingEdges) {
  // A zero-area triangle on the cube's edge 0–1 through a new midpoint: its edges 0–m and m–1
  // belong to no face (Fig 3.3 c).
  TriangleMesh m = CubeMesh();
  m.vertices.push_back({0.5, 0, 0});
  m.triangles.push_back({0, 8, 1});
  const MeshValidityReport r = Check(m);
  ExpectOnly(r, {MeshPathology::kDegenerateTriangles, MeshPathology::kDanglingEdges});
  EXPECT_EQ(r.Of(MeshPathology::kDegenerateTriangles).count, 1u);
  EXPECT_EQ(r.Of(MeshPathology::kDegenerateTriangles).examples[0].triangles,
            std::vector<std::uint32_t>{12});
  EXPECT_EQ(r.Of(MeshPathology::kDanglingEdges).count, 2u);
  // A triangle repeating a vertex is degenerate; its edge 0–1 is the cube's, so not dangling.
  TriangleMesh repeat = CubeMesh();
  repeat.triangles.push_back({0, 1, 1});
  const MeshValidityReport q = Check(repeat);
  ExpectOnly(q, {MeshPathology::kDegenerateTriangles});
}

TEST(MeshValidity, EveryNameDistinct) {
  for (int i = 0; i < kMeshPathologyCount; ++i)
    for (int j = i + 1; j < kMeshPathologyCount; ++j) {
      EXPECT_NE(MeshPathologyName(static_cast<MeshPathology>(i)),
                MeshPathologyName(static_cast<MeshPathology>(j)));
      EXPECT_NE(MeshPathologyKey(static_cast<MeshPathology>(i)),
                MeshPathologyKey(static_cast<MeshPathology>(j)));
    }
  EXPECT_EQ(MeshPathologyName(MeshPathology::kDanglingSections), "dangling sections");
}

TEST(MeshValidity, BadIndicesAreAnError) {
  TriangleMesh m = CubeMesh();
  m.triangles.push_back({0, 1, 99});
  const Result<MeshValidityReport> r = CheckMeshValidity(m);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("triangle 12 refers to vertex 99"), std::string::npos);
}

TEST(MeshValidity, ExamplesAreCapped) {
  TriangleMesh m = SphereMesh(1, 10, 20);
  for (int i = 0; i < 30; ++i)
    m.vertices.push_back({10.0 + i, 0, 0});
  Result<MeshValidityReport> r = CheckMeshValidity(m, {.max_examples = 3});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.value().Of(MeshPathology::kUnreferencedVertices).count, 30u);
  EXPECT_EQ(r.value().Of(MeshPathology::kUnreferencedVertices).examples.size(), 3u);
}

}  // namespace
}  // namespace asbuilt
