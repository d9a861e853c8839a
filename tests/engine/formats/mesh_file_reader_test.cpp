// ReadMeshFile: what MeshFileWriter writes reads back (every format), the other layouts the reader
// takes (ascii PLY, big-endian PLY, ascii STL, OBJ polygons and relative indices), and bad files
// rejected with the file, the position and what is wrong.
#include "engine/formats/mesh_file_reader.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <fstream>

#include "engine/formats/mesh_file_writer.hpp"
#include "engine/formats/output_file.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

// A unit tetrahedron.
const std::vector<std::array<double, 3>> kVertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
const std::vector<std::array<std::uint32_t, 3>> kTriangles = {
    {0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::string Message(const std::string& path) {
  const auto mesh = ReadMeshFile(path);
  EXPECT_FALSE(mesh.ok()) << path;
  if (mesh.ok()) return "";
  EXPECT_EQ(mesh.status().code(), StatusCode::kBadInput) << mesh.status().ToString();
  return mesh.status().message();
}

TEST(MeshFileReader, ReadsWhatTheWriterWritesInEveryFormat) {
  testing::TempDir dir;
  for (const char* name : {"t.ply", "t.obj", "t.off", "t.stl"}) {
    SCOPED_TRACE(name);
    const std::string path = dir.Sub(name);
    const MeshFileFormat format = ParseMeshFileFormat(path).value();
    {
      auto out = OutputFile::Open(path).value();
      MeshFileWriter writer(*out, format, "test", 6);
      ASSERT_TRUE(writer.Begin(kVertices.size(), kTriangles.size()).ok());
      for (const auto& v : kVertices)
        ASSERT_TRUE(writer.Vertex(v, 0.5f).ok());
      for (const auto& t : kTriangles)
        ASSERT_TRUE(writer.Face(t[0], t[1], t[2]).ok());
      ASSERT_TRUE(out->Commit().ok());
    }
    const auto mesh = ReadMeshFile(path);
    ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
    EXPECT_EQ(mesh->format, format);
    // STL: the corners welded back, numbered in the order of first use; the same corners.
    ASSERT_EQ(mesh->vertices.size(), kVertices.size());
    ASSERT_EQ(mesh->triangles.size(), kTriangles.size());
    for (std::size_t t = 0; t < kTriangles.size(); ++t)
      for (int c = 0; c < 3; ++c)
        EXPECT_EQ(mesh->vertices[mesh->triangles[t][c]], kVertices[kTriangles[t][c]]);
    if (format != MeshFileFormat::kStl) {
      EXPECT_EQ(mesh->vertices, kVertices);
      EXPECT_EQ(mesh->triangles, kTriangles);
    }
    EXPECT_EQ(mesh->binary, format == MeshFileFormat::kPly || format == MeshFileFormat::kStl);
    if (format == MeshFileFormat::kStl) {
      EXPECT_EQ(mesh->duplicates_welded, 8u);
    }
  }
}

TEST(MeshFileReader, ReadsAsciiAndBigEndianPlyAsciiStlAndObjPolygons) {
  testing::TempDir dir;
  WriteText(dir.Sub("a.ply"),
            "ply\nformat ascii 1.0\ncomment x\nelement vertex 4\nproperty float x\nproperty float "
            "y\nproperty float z\nproperty uchar red\nelement face 1\nproperty list uchar int "
            "vertex_indices\nelement edge 1\nproperty int a\nproperty int b\nend_header\n0 0 0 "
            "9\n1 0 0 9\n1 1 0 9\n0 1 0 9\n4 0 1 2 3\n0 1\n");
  auto ply = ReadMeshFile(dir.Sub("a.ply"));
  ASSERT_TRUE(ply.ok()) << ply.status().ToString();
  EXPECT_EQ(ply->vertices.size(), 4u);
  EXPECT_EQ(ply->triangles.size(), 2u);  // the quad fanned
  EXPECT_EQ(ply->polygons_fanned, 1u);
  EXPECT_EQ(ply->elements_skipped, 1u);  // the edge

  std::string big =
      "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\nproperty double "
      "y\nproperty double z\nelement face 1\nproperty list uchar uint vertex_indices\nend_header\n";
  for (const double v : {0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 3.0, 0.0}) {
    const auto bits = __builtin_bswap64(std::bit_cast<std::uint64_t>(v));
    big.append(reinterpret_cast<const char*>(&bits), 8);
  }
  big.push_back(3);
  for (const std::uint32_t i : {0u, 1u, 2u}) {
    const auto bits = __builtin_bswap32(i);
    big.append(reinterpret_cast<const char*>(&bits), 4);
  }
  WriteText(dir.Sub("b.ply"), big);
  auto be = ReadMeshFile(dir.Sub("b.ply"));
  ASSERT_TRUE(be.ok()) << be.status().ToString();
  EXPECT_EQ(be->vertices[1], (std::array<double, 3>{2, 0, 0}));
  EXPECT_EQ(be->vertices[2], (std::array<double, 3>{0, 3, 0}));
  EXPECT_EQ(be->triangles, (std::vector<std::array<std::uint32_t, 3>>{{0, 1, 2}}));

  WriteText(
      dir.Sub("a.stl"),
      "solid s\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 "
      "1 0\n endloop\nendfacet\nfacet normal 0 0 1\n outer loop\n  vertex 1 0 0\n  vertex 1 "
      "1 0\n  vertex 0 1 0\n endloop\nendfacet\nendsolid s\nsolid t\nfacet normal 0 0 1\nouter "
      "loop\nvertex 5 0 0\nvertex 6 0 0\nvertex 5 1 0\nendloop\nendfacet\nendsolid t\n");
  auto stl = ReadMeshFile(dir.Sub("a.stl"));
  ASSERT_TRUE(stl.ok()) << stl.status().ToString();
  EXPECT_FALSE(stl->binary);
  EXPECT_EQ(stl->vertices.size(), 7u);  // two solids
  EXPECT_EQ(stl->triangles.size(), 3u);

  WriteText(dir.Sub("a.obj"),
            "# quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1 4//1\nf -4 -3 "
            "-2\nl 1 2\n");
  auto obj = ReadMeshFile(dir.Sub("a.obj"));
  ASSERT_TRUE(obj.ok()) << obj.status().ToString();
  EXPECT_EQ(obj->triangles.size(), 3u);
  EXPECT_EQ(obj->triangles[2], (std::array<std::uint32_t, 3>{0, 1, 2}));
  EXPECT_EQ(obj->elements_skipped, 1u);
}

TEST(MeshFileReader, BadFilesNameTheFilePositionAndProblem) {
  testing::TempDir dir;
  WriteText(dir.Sub("i.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n");
  EXPECT_NE(Message(dir.Sub("i.obj")).find("i.obj:4: vertex 7 is not among the 3"),
            std::string::npos)
      << Message(dir.Sub("i.obj"));
  WriteText(dir.Sub("n.obj"), "v 0 zero 0\n");
  EXPECT_NE(Message(dir.Sub("n.obj")).find("n.obj:1: 'zero' is not a number"), std::string::npos);
  WriteText(dir.Sub("t.off"), "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n");
  EXPECT_NE(Message(dir.Sub("t.off")).find("after 0 of its 1 faces"), std::string::npos)
      << Message(dir.Sub("t.off"));
  WriteText(dir.Sub("f.off"), "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n");
  EXPECT_NE(Message(dir.Sub("f.off")).find("f.off:6:"), std::string::npos)
      << Message(dir.Sub("f.off"));
  WriteText(dir.Sub("t.ply"),
            "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float "
            "x\nproperty float y\nproperty float z\nend_header\n123456789012");
  const std::string ply = Message(dir.Sub("t.ply"));
  EXPECT_NE(ply.find("t.ply: at byte"), std::string::npos) << ply;
  EXPECT_NE(ply.find("ends before"), std::string::npos) << ply;
  WriteText(dir.Sub("x.ply"), "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n");
  EXPECT_NE(Message(dir.Sub("x.ply")).find("no end_header"), std::string::npos);
  WriteText(dir.Sub("y.ply"),
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n");
  EXPECT_NE(Message(dir.Sub("y.ply")).find("y.ply: PLY header: the vertex element lacks x, y or z"),
            std::string::npos);
  WriteText(dir.Sub("s.stl"), std::string(84, '\0') + "x");  // count 0, one stray byte
  EXPECT_NE(Message(dir.Sub("s.stl")).find("needs 84 bytes, the file has 85"), std::string::npos)
      << Message(dir.Sub("s.stl"));
  WriteText(dir.Sub("a.stl"), "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0\n");
  EXPECT_NE(Message(dir.Sub("a.stl")).find("a.stl:4:"), std::string::npos)
      << Message(dir.Sub("a.stl"));
  EXPECT_EQ(ReadMeshFile(dir.Sub("missing.obj")).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(ReadMeshFile(dir.Sub("mesh.dae")).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace asbuilt
