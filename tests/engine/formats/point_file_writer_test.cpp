#include "engine/formats/point_file_writer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

// The file written by `write` through a PointFileWriter of `format` and `fields`.
template <typename Write>
std::string Written(PointFileFormat format, const PointFields& fields, Write write) {
  testing::TempDir dir;
  const std::string path = dir.Sub("points");
  auto out = std::move(OutputFile::Open(path).value());
  PointFileWriter writer(*out, format, fields);
  write(writer);
  EXPECT_TRUE(out->Commit().ok());
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

const double kPoint[3] = {1.5, -2.25, 3.125};
const std::uint8_t kColour[3] = {10, 20, 30};
const float kNormal[4] = {0, 0, 1, 0.75f};

TEST(PointFileWriter, PlyHasTheDeclaredPropertiesAndRecordsOfTheirSize) {
  PointFields fields;
  fields.colour = true;
  fields.normals = true;
  const std::string file = Written(PointFileFormat::kPly, fields, [](PointFileWriter& w) {
    ASSERT_TRUE(w.Header(2).ok());
    ASSERT_TRUE(w.Point(kPoint, 0.5f, kColour, kNormal).ok());
    ASSERT_TRUE(w.Point(kPoint, 0.25f, kColour, kNormal).ok());
  });
  const std::size_t end = file.find("end_header\n");
  ASSERT_NE(end, std::string::npos);
  const std::string header = file.substr(0, end);
  EXPECT_EQ(header.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  EXPECT_NE(header.find("element vertex 2\n"), std::string::npos);
  EXPECT_NE(header.find("property uchar red\n"), std::string::npos);
  EXPECT_NE(header.find("property float confidence\n"), std::string::npos);
  const std::size_t body = end + std::strlen("end_header\n");
  ASSERT_EQ(file.size() - body, 2u * (24 + 4 + 3 + 16)) << "double xyz, float, 3 uchar, 4 float";
  double x[3];
  std::memcpy(x, file.data() + body, 24);
  EXPECT_EQ(x[1], -2.25);
  EXPECT_EQ(static_cast<std::uint8_t>(file[body + 28]), 10);
}

TEST(PointFileWriter, PcdIsFloat32WithColourAsPclPacksItAndCountsPoints) {
  PointFields fields;
  fields.colour = true;
  const double far[3] = {1000.1, -2.25, 3.125};  // 1000.1 is no float: a rounding to measure
  const std::string file = Written(PointFileFormat::kPcd, fields, [&](PointFileWriter& w) {
    ASSERT_TRUE(w.Header(1).ok());
    ASSERT_TRUE(w.Point(far, 1.0f, kColour, nullptr).ok());
    EXPECT_EQ(w.float32_error(), std::abs(1000.1 - double{static_cast<float>(1000.1)}));
  });
  EXPECT_NE(file.find("FIELDS x y z intensity rgb\nSIZE 4 4 4 4 4\nTYPE F F F F F\n"
                      "COUNT 1 1 1 1 1\n"),
            std::string::npos)
      << file.substr(0, 200);
  EXPECT_NE(file.find("VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA binary\n"), std::string::npos);
  const std::size_t body = file.find("DATA binary\n") + std::strlen("DATA binary\n");
  ASSERT_EQ(file.size() - body, 20u);
  float xyz[3];
  std::memcpy(xyz, file.data() + body, 12);
  EXPECT_EQ(xyz[0], static_cast<float>(1000.1));
  EXPECT_EQ(xyz[1], -2.25f);
  std::uint32_t packed = 0;
  std::memcpy(&packed, file.data() + body + 16, 4);
  EXPECT_EQ(packed, (10u << 16) | (20u << 8) | 30u) << "0x00RRGGBB";
}

TEST(PointFileWriter, PcdDoubleOnRequestLosesNothing) {
  PointFields fields;
  fields.pcd_double = true;
  const double far[3] = {352140.123456, 5601870.5, 118};
  const std::string file = Written(PointFileFormat::kPcd, fields, [&](PointFileWriter& w) {
    ASSERT_TRUE(w.Header(1).ok());
    ASSERT_TRUE(w.Point(far, 0.5f, nullptr, nullptr).ok());
    EXPECT_EQ(w.float32_error(), 0);
  });
  EXPECT_NE(file.find("FIELDS x y z intensity\nSIZE 8 8 8 4\nTYPE F F F F\n"), std::string::npos);
  const std::size_t body = file.find("DATA binary\n") + std::strlen("DATA binary\n");
  ASSERT_EQ(file.size() - body, 28u);
  double x[3];
  std::memcpy(x, file.data() + body, 24);
  EXPECT_EQ(x[0], far[0]);
}

TEST(PointFileWriter, LabelsArePlyUintPcdU4AndTheLastXyzColumn) {
  PointFields fields;
  fields.colour = true;
  fields.label = true;
  const auto write = [](PointFileWriter& w) {
    ASSERT_TRUE(w.Header(1).ok());
    ASSERT_TRUE(w.Point(kPoint, 0.5f, kColour, nullptr, 0, 0, nullptr, 4000000007u).ok());
  };
  const std::string ply = Written(PointFileFormat::kPly, fields, write);
  EXPECT_NE(ply.find("property uchar blue\nproperty uint label\nend_header\n"), std::string::npos);
  std::uint32_t label = 0;
  std::memcpy(&label, ply.data() + ply.size() - 4, 4);
  EXPECT_EQ(label, 4000000007u);
  EXPECT_EQ(ply.size() - ply.find("end_header\n") - std::strlen("end_header\n"), 24u + 4 + 3 + 4);
  const std::string pcd = Written(PointFileFormat::kPcd, fields, write);
  EXPECT_NE(pcd.find("FIELDS x y z intensity rgb label\nSIZE 4 4 4 4 4 4\nTYPE F F F F F U\n"),
            std::string::npos);
  std::memcpy(&label, pcd.data() + pcd.size() - 4, 4);
  EXPECT_EQ(label, 4000000007u);
  fields.decimals = 2;
  EXPECT_EQ(Written(PointFileFormat::kXyz, fields, write),
            "1.50 -2.25 3.12 0.500000 10 20 30 4000000007\n");
}

TEST(PointFileWriter, E57RefusesLabels) {
  PointFields fields;
  fields.label = true;
  testing::TempDir dir;
  auto out = std::move(OutputFile::Open(dir.Sub("l.e57")).value());
  PointFileWriter writer(*out, PointFileFormat::kE57, fields);
  const Status refused = writer.Header(1);
  EXPECT_EQ(refused.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(refused.message().find("E57 has no field for a label"), std::string::npos);
}

TEST(PointFileWriter, XyzWritesColourAsIntegersAfterTheIntensity) {
  PointFields fields;
  fields.colour = true;
  fields.decimals = 3;
  const std::string file = Written(PointFileFormat::kXyz, fields, [](PointFileWriter& w) {
    ASSERT_TRUE(w.Header(1).ok());
    ASSERT_TRUE(w.Point(kPoint, 0.25f, kColour, nullptr).ok());
  });
  EXPECT_EQ(file, "1.500 -2.250 3.125 0.250000 10 20 30\n");
}

TEST(PointFileWriter, XyzWritesTheRequestedDecimals) {
  PointFields fields;
  fields.decimals = 2;
  fields.normals = true;
  const std::string file = Written(PointFileFormat::kXyz, fields, [](PointFileWriter& w) {
    ASSERT_TRUE(w.Header(1).ok());
    ASSERT_TRUE(w.Point(kPoint, 0.5f, nullptr, kNormal).ok());
  });
  EXPECT_EQ(file, "1.50 -2.25 3.12 0.500000 0.000000 0.000000 1.000000 0.750000\n");
}

TEST(PointFileFormat, ComesFromANameOrAnExtension) {
  EXPECT_EQ(ParsePointFileFormat("PLY").value(), PointFileFormat::kPly);
  EXPECT_EQ(ParsePointFileFormat("scan.txt").value(), PointFileFormat::kXyz);
  EXPECT_EQ(ParsePointFileFormat("a/b.pcd").value(), PointFileFormat::kPcd);
  EXPECT_EQ(ParsePointFileFormat("scan.LAS").value(), PointFileFormat::kLas);
  EXPECT_EQ(ParsePointFileFormat("e57").value(), PointFileFormat::kE57);
  const auto unknown = ParsePointFileFormat("scan.laz");
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(unknown.status().message().find("'scan.laz' is not ply, xyz, pcd, las or e57"),
            std::string::npos);
}

}  // namespace
}  // namespace asbuilt
