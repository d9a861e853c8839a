#include "engine/formats/mesh_file_writer.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <sstream>

#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

std::string Triangle(MeshFileFormat format) {
  testing::TempDir dir;
  const std::string path = dir.Sub("mesh");
  {
    auto out = std::move(OutputFile::Open(path).value());
    MeshFileWriter writer(*out, format, "test mesh", 3);
    EXPECT_TRUE(writer.Begin(3, 1).ok());
    EXPECT_TRUE(writer.Vertex({0, 0, 0}, 0.5f).ok());
    EXPECT_TRUE(writer.Vertex({1, 0, 0}, 0.5f).ok());
    EXPECT_TRUE(writer.Vertex({0, 1.25, 0}, 0.5f).ok());
    EXPECT_TRUE(writer.Face(0, 1, 2).ok());
    EXPECT_TRUE(out->Commit().ok());
  }
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(MeshFileWriter, ObjCountsVerticesFromOneAndOffFromZero) {
  EXPECT_EQ(Triangle(MeshFileFormat::kObj),
            "# test mesh\n# 3 vertices, 1 triangles\nv 0.000 0.000 0.000\nv 1.000 0.000 0.000\n"
            "v 0.000 1.250 0.000\nf 1 2 3\n");
  EXPECT_EQ(Triangle(MeshFileFormat::kOff),
            "OFF\n# test mesh\n3 1 0\n0.000 0.000 0.000\n1.000 0.000 0.000\n0.000 1.250 0.000\n"
            "3 0 1 2\n");
}

TEST(MeshFileWriter, PlyRecordsAreDoublesAFloatAndIntFaces) {
  const std::string file = Triangle(MeshFileFormat::kPly);
  const std::size_t end = file.find("end_header\n");
  ASSERT_NE(end, std::string::npos);
  EXPECT_NE(file.find("element vertex 3\n"), std::string::npos);
  EXPECT_NE(file.find("element face 1\nproperty list uchar int vertex_indices\n"),
            std::string::npos);
  EXPECT_EQ(file.size() - (end + 11), 3u * 28 + 13);
}

TEST(MeshFileWriter, StlRepeatsTheCornersWithAUnitNormal) {
  const std::string file = Triangle(MeshFileFormat::kStl);
  ASSERT_EQ(file.size(), 84u + 50);
  EXPECT_EQ(file.substr(0, 12), "binary STL: ");  // never "solid": readers would take it for text
  std::uint32_t count = 0;
  std::memcpy(&count, file.data() + 80, 4);
  EXPECT_EQ(count, 1u);
  float record[12];
  std::memcpy(record, file.data() + 84, sizeof(record));
  const float expected[12] = {0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1.25f, 0};
  for (int k = 0; k < 12; ++k)
    EXPECT_EQ(record[k], expected[k]) << k;
  EXPECT_EQ(file[132], 0);  // attribute byte count
  EXPECT_EQ(file[133], 0);
  EXPECT_EQ(*ParseMeshFileFormat("plant.stl"), MeshFileFormat::kStl);
}

TEST(MeshFileWriter, MoreVerticesThanThirtyOneBitIndicesAreRefused) {
  testing::TempDir dir;
  auto out = std::move(OutputFile::Open(dir.Sub("big.ply")).value());
  MeshFileWriter writer(*out, MeshFileFormat::kPly, "big", 3);
  EXPECT_EQ(writer.Begin(1ull << 31, 1).code(), StatusCode::kUnsupported);
}

}  // namespace
}  // namespace asbuilt
