#include "algorithms/update/mesh_measures.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <numbers>

#include "algorithms/model/solids/model_export.hpp"
#include "algorithms/update/mesh_input.hpp"
#include "tests/algorithms/update/analytic_meshes.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::BoxMesh;
using testing::CylinderMesh;

TEST(MeshMeasures, BoxMeasures) {
  const TriangleMesh box = BoxMesh({-1, 0, 2}, {1, 3, 6});
  const MeshBox bounds = BoundingBox(box);
  EXPECT_EQ(bounds.min, (std::array<double, 3>{-1, 0, 2}));
  EXPECT_EQ(bounds.max, (std::array<double, 3>{1, 3, 6}));
  EXPECT_NEAR(SurfaceArea(box), 2 * (2 * 3 + 2 * 4 + 3 * 4), 1e-12);
  EXPECT_NEAR(SignedVolume(box), 2 * 3 * 4, 1e-12);
  EXPECT_EQ(CountUnpairedEdges(box), 0u);
}

TEST(MeshMeasures, InsideOutAndOpenMeshesAreTold) {
  TriangleMesh box = BoxMesh({0, 0, 0}, {1, 1, 1});
  for (auto& t : box.triangles)
    std::swap(t[1], t[2]);
  EXPECT_NEAR(SignedVolume(box), -1, 1e-12);
  EXPECT_EQ(CountUnpairedEdges(box), 0u);  // consistently wound the other way: still closed
  box.triangles.pop_back();
  EXPECT_EQ(CountUnpairedEdges(box), 3u);
}

TEST(MeshMeasures, CylinderVolumeApproachesAnalytic) {
  const TriangleMesh c = CylinderMesh(0.5, 2, 1024, 3);
  EXPECT_EQ(CountUnpairedEdges(c), 0u);
  EXPECT_NEAR(SignedVolume(c), std::numbers::pi * 0.25 * 2, 1e-4);
  EXPECT_NEAR(SurfaceArea(c), 2 * std::numbers::pi * 0.5 * 2 + 2 * std::numbers::pi * 0.25, 1e-3);
}

TEST(MeshMeasures, LoadsAnOffFile) {
  const testing::TempDir dir;
  const std::string path = dir.Sub("box.off");
  const TriangleMesh box = BoxMesh({0, 0, 0}, {2, 1, 1});
  {
    std::ofstream out(path);
    out << "OFF\n" << box.vertices.size() << " " << box.triangles.size() << " 0\n";
    for (const auto& v : box.vertices)
      out << v[0] << " " << v[1] << " " << v[2] << "\n";
    for (const auto& t : box.triangles)
      out << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
  }
  const auto loaded = ReadSolidMesh(path);
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  EXPECT_EQ(loaded->format, "off");
  EXPECT_EQ(loaded->mesh.triangles.size(), 12u);
  EXPECT_NEAR(SignedVolume(loaded->mesh), 2, 1e-12);
}

TEST(MeshMeasures, LoadsAStepModelTessellated) {
  const testing::TempDir dir;
  const std::string path = dir.Sub("model.step");
  Feature pipe;
  pipe.id = 1;
  pipe.name = "pipe";
  pipe.geometry = PipeFeature{{0, 0, 0}, {2, 0, 0}, 0.2, 0};
  Feature box;
  box.id = 2;
  box.name = "box";
  box.geometry = BoxFeature{{0, 2, 0}, {1, 0, 0}, {0, 1, 0}, {1, 2, 0.5}};
  const std::vector<Feature> model{pipe, box};
  ASSERT_TRUE(ExportModel(model, path, ModelFileFormat::kStep).ok());
  const auto loaded = ReadSolidMesh(path, 0.0002);
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  EXPECT_EQ(loaded->format, "step");
  EXPECT_EQ(loaded->step_solids, 2u);
  EXPECT_EQ(CountUnpairedEdges(loaded->mesh), 0u);
  const double volume = std::numbers::pi * 0.01 * 2 + 1 * 2 * 0.5;
  EXPECT_NEAR(SignedVolume(loaded->mesh), volume, volume * 2e-3);
  const MeshBox bounds = BoundingBox(loaded->mesh);
  EXPECT_NEAR(bounds.max[0], 2, 1e-9);
  EXPECT_NEAR(bounds.min[2], -0.25, 1e-9);
}

TEST(MeshMeasures, BadFilesAreRefusedWithTheirName) {
  const testing::TempDir dir;
  EXPECT_EQ(ReadSolidMesh(dir.Sub("none.off")).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(ReadSolidMesh(dir.Sub("none.step")).status().code(), StatusCode::kNotFound);
  const std::string path = dir.Sub("bad.off");
  std::ofstream(path) << "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n";
  const auto bad = ReadSolidMesh(path);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("bad.off"), std::string::npos) << bad.status().ToString();
  EXPECT_EQ(ReadSolidMesh(dir.Sub("x.dwg")).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace asbuilt
