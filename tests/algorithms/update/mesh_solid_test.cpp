// Seed 001 §4.7: valid closed meshes become OCCT solids of the mesh's volume, written as STEP and
// read back; invalid ones are refused with the pathologies' names.
#include "algorithms/update/mesh_solid.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "algorithms/model/solids/mesh_brep.hpp"
#include "algorithms/model/solids/model_export.hpp"
#include "tests/algorithms/update/test_meshes.hpp"

namespace asbuilt {
namespace {

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("asbuilt_mesh_solid_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

void ExpectSolidOf(const TriangleMesh& mesh, const std::string& name) {
  Result<MeshSolid> made = MeshToSolid(mesh);
  ASSERT_TRUE(made.ok()) << name << ": " << made.status().ToString();
  const Solid& solid = made.value().solid;
  EXPECT_TRUE(solid.Check().ok()) << name;
  EXPECT_EQ(solid.SolidCount(), 1) << name;
  const double expected = SignedVolume(mesh);
  EXPECT_NEAR(solid.Volume(), expected, 1e-9 * expected) << name;
  // Written as STEP and read back: one solid, same volume and bounds.
  const std::string path = TempPath(name + ".step");
  ASSERT_TRUE(WriteStepSolid(solid, name, path).ok());
  Result<std::vector<StepSolid>> back = ReadStepSolids(path);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back.value().size(), 1u) << name;
  EXPECT_EQ(back.value()[0].name, name);
  EXPECT_TRUE(back.value()[0].solid.Check().ok());
  EXPECT_NEAR(back.value()[0].solid.Volume(), expected, 1e-9 * expected) << name;
  const SolidBounds a = solid.Bounds(), b = back.value()[0].solid.Bounds();
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(a.min[k], b.min[k], 1e-9);
    EXPECT_NEAR(a.max[k], b.max[k], 1e-9);
  }
  std::filesystem::remove(path);
}

TEST(MeshSolid, CubeSphereTorusBecomeSolidsOfTheirVolume) {
  ExpectSolidOf(test::CubeMesh(2, {1, -1, 0.5}), "cube");
  EXPECT_NEAR(SignedVolume(test::CubeMesh(2)), 8, 1e-12);
  ExpectSolidOf(test::SphereMesh(1.5, 16, 32, {1, 2, 3}), "sphere");
  ExpectSolidOf(test::TorusMesh(2, 0.5, 32, 16), "torus");
}

TEST(MeshSolid, InwardMeshIsRefusedNotFlipped) {
  TriangleMesh m = test::CubeMesh();
  for (auto& t : m.triangles)
    std::swap(t[1], t[2]);
  Result<MeshSolid> made = MeshToSolid(m);
  ASSERT_FALSE(made.ok());
  EXPECT_EQ(made.status().code(), StatusCode::kBadInput);
  EXPECT_NE(made.status().message().find("inward orientation: 1 shells"), std::string::npos)
      << made.status().message();
}

TEST(MeshSolid, InvalidMeshRefusedWithPathologyNames) {
  TriangleMesh m = test::SphereMesh(1, 8, 16);
  m.triangles.pop_back();           // a hole
  m.vertices.push_back({4, 4, 4});  // an unreferenced vertex
  const std::string path = TempPath("refused.step");
  Result<MeshSolid> made = MeshToStep(m, "refused", path);
  ASSERT_FALSE(made.ok());
  const std::string& message = made.status().message();
  EXPECT_NE(message.find("gaps: 3 border edges in 1 loop"), std::string::npos) << message;
  EXPECT_NE(message.find("unreferenced vertices: 1 vertices"), std::string::npos) << message;
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(MeshSolid, TwoDisjointShellsMakeTwoSolids) {
  TriangleMesh m = test::CubeMesh();
  m.Append(test::SphereMesh(0.5, 8, 16, {3, 0, 0}));
  Result<MeshSolid> made = MeshToSolid(m);
  ASSERT_TRUE(made.ok()) << made.status().ToString();
  EXPECT_EQ(made.value().solid.SolidCount(), 2);
  EXPECT_NEAR(made.value().solid.Volume(), SignedVolume(m), 1e-9 * SignedVolume(m));
}

TEST(MeshBrep, DentedBoxMergesCoplanarTrianglesIntoFacesWithAHole) {
  const TriangleMesh m = test::DentedBoxMesh(12);
  // The dent's triangles: those with a corner moved below the top (within side/4 of its centre).
  std::uint64_t dent = 0;
  for (const auto& t : m.triangles) {
    bool moved = false;
    for (std::uint32_t v : t) {
      const Vec3& p = m.vertices[v];
      moved =
          moved || (std::hypot(p[0] - 0.5, p[1] - 0.5) < 0.25 && p[2] > 0.5 && p[2] < 1 - 1e-12);
    }
    dent += moved;
  }
  ASSERT_GT(dent, 20u);
  Result<MeshBrepSolid> made = MeshBrep(m);
  ASSERT_TRUE(made.ok()) << made.status().ToString();
  // Five flat sides and the flat top around the dent (one face with a hole), each triangle of the
  // curved dent a face of its own.
  EXPECT_EQ(made.value().merged_faces, 6u);
  EXPECT_EQ(made.value().faces, 6 + dent);
  EXPECT_EQ(made.value().split_faces, 0u);
  EXPECT_TRUE(made.value().solid.Check().ok());
  EXPECT_NEAR(made.value().solid.Volume(), SignedVolume(m), 1e-9 * SignedVolume(m));
  EXPECT_LT(SignedVolume(m), 1.0);
}

TEST(MeshBrep, ZeroToleranceGivesOneFacePerTriangle) {
  const TriangleMesh m = test::DentedBoxMesh(4);
  MeshBrepOptions options;
  options.coplanar_tolerance = 0;
  Result<MeshBrepSolid> made = MeshBrep(m, options);
  ASSERT_TRUE(made.ok()) << made.status().ToString();
  EXPECT_EQ(made.value().faces, m.triangles.size());
  EXPECT_EQ(made.value().merged_faces, 0u);
  EXPECT_EQ(made.value().edges, m.triangles.size() * 3 / 2);
  EXPECT_NEAR(made.value().solid.Volume(), SignedVolume(m), 1e-9 * SignedVolume(m));
}

TEST(MeshBrep, PinchedFlatFaceIsLeftAsTriangles) {
  // Two single vertices of the flat top raised, their rings touching at one vertex: the flat
  // top's boundary passes that vertex twice, so it is kept as one face per triangle.
  TriangleMesh m = test::DentedBoxMesh(6, 1, 0);
  for (Vec3& v : m.vertices) {
    const bool raised =
        v[2] == 1 && ((std::abs(v[0] - 2.0 / 6) < 1e-12 && std::abs(v[1] - 2.0 / 6) < 1e-12) ||
                      (std::abs(v[0] - 4.0 / 6) < 1e-12 && std::abs(v[1] - 4.0 / 6) < 1e-12));
    if (raised) v[2] += 0.05;
  }
  Result<MeshBrepSolid> made = MeshBrep(m);
  ASSERT_TRUE(made.ok()) << made.status().ToString();
  EXPECT_EQ(made.value().split_faces, 1u);
  EXPECT_EQ(made.value().merged_faces, 5u);
  EXPECT_TRUE(made.value().solid.Check().ok());
  EXPECT_NEAR(made.value().solid.Volume(), SignedVolume(m), 1e-9 * SignedVolume(m));
}

TEST(MeshBrep, OpenMeshIsRefused) {
  TriangleMesh m = test::CubeMesh();
  m.triangles.pop_back();
  Result<MeshBrepSolid> made = MeshBrep(m);
  ASSERT_FALSE(made.ok());
  EXPECT_EQ(made.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(made.status().message().find("open"), std::string::npos) << made.status().message();
}

}  // namespace
}  // namespace asbuilt
