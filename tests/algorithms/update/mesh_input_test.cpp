// ReadSolidMesh / CheckSolidMesh: mesh files and STEP models in, the reader's drops counted in the
// report; MeshValidityJson's layout.
#include "algorithms/update/mesh_input.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "algorithms/update/mesh_solid.hpp"
#include "algorithms/update/mesh_validity_json.hpp"
#include "tests/algorithms/update/test_meshes.hpp"

namespace asbuilt {
namespace {

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("asbuilt_mesh_input_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

std::string WriteOff(const TriangleMesh& m, const std::string& name,
                     const std::string& extra_faces = "", int extra_count = 0) {
  const std::string path = TempPath(name);
  std::ofstream out(path);
  out << "OFF\n" << m.vertices.size() << " " << m.triangles.size() + extra_count << " 0\n";
  out.precision(17);
  for (const Vec3& v : m.vertices)
    out << v[0] << " " << v[1] << " " << v[2] << "\n";
  for (const auto& t : m.triangles)
    out << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
  out << extra_faces;
  return path;
}

TEST(SolidMeshInput, OffReadAndRepeatedVertexCountedDegenerate) {
  const std::string path = WriteOff(test::CubeMesh(), "cube.off", "3 0 1 1\n", 1);
  Result<SolidMesh> input = ReadSolidMesh(path);
  ASSERT_TRUE(input.ok()) << input.status().ToString();
  EXPECT_EQ(input.value().format, "off");
  EXPECT_EQ(input.value().mesh.triangles.size(), 12u);  // the reader dropped 0 1 1
  EXPECT_EQ(input.value().degenerate_dropped, 1u);
  Result<MeshValidityReport> report = CheckSolidMesh(input.value());
  ASSERT_TRUE(report.ok());
  EXPECT_FALSE(report.value().Valid());
  EXPECT_EQ(report.value().Summary(), "degenerate triangles: 1 triangles");
  EXPECT_EQ(report.value().triangles, 13u);
  std::filesystem::remove(path);
}

TEST(SolidMeshInput, StepModelCheckedThroughItsTessellation) {
  const std::string step = TempPath("torus.step");
  ASSERT_TRUE(MeshToStep(test::TorusMesh(2, 0.5, 24, 12), "torus", step).ok());
  Result<SolidMesh> input = ReadSolidMesh(step);
  ASSERT_TRUE(input.ok()) << input.status().ToString();
  EXPECT_EQ(input.value().format, "step");
  EXPECT_EQ(input.value().step_solids, 1u);
  Result<MeshValidityReport> report = CheckSolidMesh(input.value());
  ASSERT_TRUE(report.ok());
  EXPECT_TRUE(report.value().Valid()) << report.value().Summary();
  EXPECT_NEAR(report.value().signed_volume, SignedVolume(test::TorusMesh(2, 0.5, 24, 12)), 1e-9);
  std::filesystem::remove(step);
}

TEST(SolidMeshInput, MissingFileNamed) {
  Result<SolidMesh> input = ReadSolidMesh(TempPath("absent.off"));
  ASSERT_FALSE(input.ok());
  EXPECT_NE(input.status().message().find("absent.off"), std::string::npos);
}

TEST(MeshValidityJson, EveryPathologyByKeyWithExamples) {
  TriangleMesh m = test::CubeMesh();
  m.triangles.pop_back();
  Result<MeshValidityReport> report = CheckMeshValidity(m);
  ASSERT_TRUE(report.ok());
  const nlohmann::json j = MeshValidityJson(report.value());
  EXPECT_FALSE(j["valid"].get<bool>());
  EXPECT_EQ(j["pathologies"].size(), static_cast<std::size_t>(kMeshPathologyCount));
  EXPECT_EQ(j["pathologies"]["gaps"]["name"], "gaps");
  EXPECT_EQ(j["pathologies"]["gaps"]["count"], 3);
  EXPECT_EQ(j["pathologies"]["gaps"]["loops"], 1);
  EXPECT_EQ(j["pathologies"]["gaps"]["examples"][0]["vertices"].size(), 2u);
  EXPECT_EQ(j["pathologies"]["self_intersections"]["count"], 0);
  EXPECT_EQ(j["failed"], nlohmann::json{"gaps"});
}

}  // namespace
}  // namespace asbuilt
