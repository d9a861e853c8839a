#include "engine/ingest/formats/ply_format.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <fstream>

#include "engine/ingest/pipeline/reader_pass.hpp"
#include "tests/support/reader_contents.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

struct P {
  float x, y, z;
  std::uint8_t intensity, r, g, b;
};

std::vector<P> Points(int n) {
  std::vector<P> points;
  for (int i = 0; i < n; ++i)
    points.push_back({0.25f * static_cast<float>(i), -1.5f + 0.125f * static_cast<float>(i % 7),
                      2.0f + 0.5f * static_cast<float>(i % 3), static_cast<std::uint8_t>(i * 5),
                      static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(255 - i),
                      static_cast<std::uint8_t>(i * 3)});
  return points;
}

template <typename T>
void Put(std::string& out, T value, bool big) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if (big) std::reverse(bytes, bytes + sizeof(T));
  out.append(bytes, sizeof(T));
}

// A PLY with a `camera` element (a list) before the vertices and faces after them.
std::string PlyText(const std::vector<P>& points, const std::string& format) {
  const bool ascii = format == "ascii", big = format == "binary_big_endian";
  std::string text = "ply\nformat " + format +
                     " 1.0\ncomment test\nobj_info num_cols 3\nelement camera 2\n"
                     "property list uchar float view\nproperty uchar id\nelement vertex " +
                     std::to_string(points.size()) +
                     "\nproperty float x\nproperty float y\nproperty float z\n"
                     "property uchar intensity\nproperty float nx\nproperty float ny\n"
                     "property float nz\nproperty uchar red\nproperty uchar green\n"
                     "property uchar blue\nelement face 2\nproperty list uchar int "
                     "vertex_indices\nend_header\n";
  if (ascii) {
    text += "2 0.5 1.5 7\n0 8\n";
    for (const P& p : points)
      text += std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + " " +
              std::to_string(p.intensity) + " 0 0 1 " + std::to_string(p.r) + " " +
              std::to_string(p.g) + " " + std::to_string(p.b) + "\n";
    text += "3 0 1 2\n3 2 1 0\n";
    return text;
  }
  Put<std::uint8_t>(text, 2, big);
  Put<float>(text, 0.5f, big);
  Put<float>(text, 1.5f, big);
  Put<std::uint8_t>(text, 7, big);
  Put<std::uint8_t>(text, 0, big);
  Put<std::uint8_t>(text, 8, big);
  for (const P& p : points) {
    Put(text, p.x, big);
    Put(text, p.y, big);
    Put(text, p.z, big);
    Put(text, p.intensity, big);
    Put(text, 0.0f, big);
    Put(text, 0.0f, big);
    Put(text, 1.0f, big);
    Put(text, p.r, big);
    Put(text, p.g, big);
    Put(text, p.b, big);
  }
  for (int f = 0; f < 2; ++f) {
    Put<std::uint8_t>(text, 3, big);
    for (int v = 0; v < 3; ++v)
      Put<std::int32_t>(text, v, big);
  }
  return text;
}

using Read = testing::ReaderContents;

Read ReadAll(const std::string& path) {
  return testing::ReadEveryRecord(OpenPlyReader(path, "in.ply"), 64);  // many chunks
}

std::string Write(const testing::TempDir& dir, const std::string& text) {
  const std::string path = dir.Sub("in.ply");
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(PlyFormat, AsciiLittleAndBigEndianReadTheSamePointsAndSkipOtherElements) {
  testing::TempDir dir;
  const auto points = Points(200);
  for (const std::string format : {"ascii", "binary_little_endian", "binary_big_endian"}) {
    const Read read = ReadAll(Write(dir, PlyText(points, format)));
    ASSERT_TRUE(read.status.ok()) << format << ": " << read.status.ToString();
    EXPECT_EQ(read.header.points, points.size());
    EXPECT_TRUE(read.header.has_colour);
    EXPECT_TRUE(read.header.has_intensity);
    EXPECT_FALSE(read.header.intensity_is_float);  // uchar: divided by 255
    ASSERT_EQ(read.all.size(), points.size()) << format;
    for (std::size_t i = 0; i < points.size(); ++i) {
      EXPECT_FLOAT_EQ(read.all.xyz[3 * i], points[i].x) << format << " " << i;
      EXPECT_FLOAT_EQ(read.all.xyz[3 * i + 1], points[i].y);
      EXPECT_FLOAT_EQ(read.all.xyz[3 * i + 2], points[i].z);
      EXPECT_FLOAT_EQ(read.all.intensity[i], points[i].intensity / 255.0f);
      EXPECT_EQ(read.all.rgb[3 * i], points[i].r);
      EXPECT_EQ(read.all.rgb[3 * i + 1], points[i].g);
      EXPECT_EQ(read.all.rgb[3 * i + 2], points[i].b);
    }
  }
}

TEST(PlyFormat, HugeDeclaredVertexCountFailsAtOnceNamingTheHeaderLine) {
  testing::TempDir dir;
  for (const std::string format : {"ascii", "binary_little_endian"}) {
    const std::string text = "ply\nformat " + format +
                             " 1.0\nelement vertex 10000000000\nproperty float x\nproperty float "
                             "y\nproperty float z\nend_header\n1 2 3\n";
    const auto started = std::chrono::steady_clock::now();
    const Read read = ReadAll(Write(dir, text));
    EXPECT_LT(std::chrono::steady_clock::now() - started, std::chrono::milliseconds(200));
    ASSERT_EQ(read.status.code(), StatusCode::kBadInput);
    EXPECT_NE(read.status.message().find("in.ply: line 3: the header declares 10000000000 "
                                         "'vertex' elements"),
              std::string::npos)
        << read.status.message();
  }
}

TEST(PlyFormat, BadInputNamesFileAndPosition) {
  testing::TempDir dir;
  const auto points = Points(20);
  const std::string binary = PlyText(points, "binary_little_endian");
  const std::string ascii = PlyText(points, "ascii");
  const std::size_t body = binary.find("end_header\n") + 11;
  std::string nan_binary = binary;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(nan_binary.data() + body + 12 + 5 * 28 + 4, &nan, 4);  // y of vertex 5
  const std::size_t ascii_vertex = ascii.find("end_header\n") + 11 + 16;
  const std::pair<std::string, std::string> cases[] = {
      {binary.substr(0, binary.size() - 10), "file ends inside the 'face' elements"},
      {binary + "x", "1 bytes more than the header declares"},
      {nan_binary, "vertex 5: non-finite"},
      {ascii.substr(0, ascii_vertex) + "1 oops 3 4 0 0 1 1 2 3\n" + ascii.substr(ascii_vertex),
       "line 24: 'oops' is not a number"},
      {ascii.substr(0, ascii_vertex) + "1 2 3\n" + ascii.substr(ascii_vertex),
       "line 24: a vertex line has 10 numbers, this one 3"},
      {ascii.substr(0, ascii.rfind("3 0 1 2")), "file ends after 0 of the 2 'face' elements"},
      {ascii + "9 9 9\n", "more data than the header declares"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", "no end_header"},
      {"ply\nformat binary_middle_endian 1.0\n", "line 2: unknown PLY format"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n",
       "line 3: the vertex element lacks an x, y or z"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty flot x\n", "line 4: unknown property"},
      {"ply\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n",
       "no 'format' line"},
  };
  for (const auto& [text, expected] : cases) {
    const Read read = ReadAll(Write(dir, text));
    ASSERT_EQ(read.status.code(), StatusCode::kBadInput) << expected;
    EXPECT_NE(read.status.message().find("in.ply: "), std::string::npos) << read.status.message();
    EXPECT_NE(read.status.message().find(expected), std::string::npos) << read.status.message();
  }
}

}  // namespace
}  // namespace asbuilt
