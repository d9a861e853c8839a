// LAS 1.4: files written by LasFileWriter read back by the test kit's independent reader
// (tests/support/las_test_reader.hpp, the spec's offsets) and checked byte by byte where the
// standard fixes a value.
#include "engine/formats/las_file_writer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <random>

#include "engine/formats/point_file_writer.hpp"
#include "tests/support/las_test_reader.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::LasTestFile;
using testing::ReadLasForTest;
using testing::TempDir;

std::string Bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Writes `points` through a LasFileWriter with `fields`; the file's path.
std::string Write(const TempDir& dir, const LasFields& fields,
                  const std::vector<LasPoint>& points) {
  const std::string path = dir.Sub("out.las");
  auto out = std::move(OutputFile::Open(path).value());
  LasFileWriter writer(*out, fields);
  EXPECT_TRUE(writer.Begin().ok());
  for (const LasPoint& p : points)
    EXPECT_TRUE(writer.Point(p).ok());
  EXPECT_TRUE(writer.Finish().ok());
  EXPECT_TRUE(out->Commit().ok());
  return path;
}

LasPoint At(double x, double y, double z, std::uint16_t intensity) {
  LasPoint p;
  p.position[0] = x;
  p.position[1] = y;
  p.position[2] = z;
  p.intensity = intensity;
  return p;
}

TEST(LasFileWriter, WritesTheLas14HeaderWithCountsAndBoundsPatchedAtTheEnd) {
  TempDir dir;
  LasFields fields;
  fields.colour = true;
  fields.bounds = {500000, 4000000, 10, 500010, 4000020, 15};
  std::vector<LasPoint> points = {At(500001.25, 4000002.5, 11, 100),
                                  At(500009.5, 4000019.75, 14.5, 65535),
                                  At(500004, 4000010, 12.125, 0)};
  points[1].rgb = {65535, 257, 0};
  points[2].return_number = 2;
  points[2].number_of_returns = 2;
  const std::string path = Write(dir, fields, points);
  const std::string bytes = Bytes(path);
  ASSERT_EQ(bytes.size(), 375u + 3 * 36) << "header + 3 records of format 7";
  LasTestFile f;
  ASSERT_NO_THROW(f = ReadLasForTest(path));
  EXPECT_EQ(f.format, 7u);
  EXPECT_EQ(f.record_length, 36u);
  EXPECT_EQ(f.header_size, 375u);
  EXPECT_EQ(f.data_offset, 375u);
  EXPECT_EQ(f.vlr_count, 0u);
  EXPECT_EQ(f.count, 3u);
  EXPECT_EQ(f.legacy_count, 0u) << "zero for point formats 6-10 (§2.4)";
  EXPECT_EQ(f.by_return[0], 2u);
  EXPECT_EQ(f.by_return[1], 1u);
  EXPECT_EQ(f.system, "EXTRACTION");
  EXPECT_EQ(f.scale[0], 1e-4);
  EXPECT_EQ(f.offset[0], 500005);
  EXPECT_EQ(f.offset[1], 4000010);
  EXPECT_NEAR(f.min[0], 500001.25, 1e-9);
  EXPECT_NEAR(f.max[1], 4000019.75, 1e-9);
  EXPECT_NEAR(f.max[2], 14.5, 1e-9);
  EXPECT_EQ(f.points[1].intensity, 65535);
  EXPECT_EQ(f.points[1].rgb[1], 257);
  EXPECT_EQ(f.points[2].return_number, 2u);
  EXPECT_EQ(f.points[0].classification, 0u);
}

TEST(LasFileWriter, CoordinatesFarFromTheOriginRoundTripWithinHalfAQuantum) {
  TempDir dir;
  LasFields fields;
  fields.quantum = 1e-4;
  fields.bounds = {-2500, 1e6, -50, 2500, 1e6 + 300, 80};
  std::mt19937 random(7);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<LasPoint> points;
  for (int i = 0; i < 5000; ++i)
    points.push_back(At(-2500 + 5000 * u(random), 1e6 + 300 * u(random), -50 + 130 * u(random), 7));
  const LasTestFile f = ReadLasForTest(Write(dir, fields, points));
  ASSERT_EQ(f.points.size(), points.size());
  EXPECT_EQ(f.format, 6u);
  EXPECT_EQ(f.record_length, 30u);
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_NEAR(f.points[i].x, points[i].position[0], 0.5e-4 + 1e-9);
    EXPECT_NEAR(f.points[i].y, points[i].position[1], 0.5e-4 + 1e-9);
    EXPECT_NEAR(f.points[i].z, points[i].position[2], 0.5e-4 + 1e-9);
  }
}

TEST(LasFileWriter, ScaleGrowsByTensUntilTheBoxFitsInt32) {
  const LasScale small = ChooseLasScale(1e-4, {0, 0, 0, 100, 100, 100});
  EXPECT_EQ(small.scale[0], 1e-4);
  EXPECT_EQ(small.offset[2], 50);
  // 300 km either side of the centre does not fit 2^31 steps of 0.1 mm (214 km): 1 mm does.
  const LasScale wide = ChooseLasScale(1e-4, {-3e5, 0, 0, 3e5, 1, 1});
  EXPECT_NEAR(wide.scale[0], 1e-3, 1e-12);
  EXPECT_LT((3e5 + 1) / wide.scale[0], 2147483647.0);
  EXPECT_EQ(ChooseLasScale(1e-4, {-2e5, 0, 0, 2e5, 1, 1}).scale[0], 1e-4) << "200 km fits";
}

TEST(LasFileWriter, APointOutsideTheScaleIsRefusedNamingTheFile) {
  TempDir dir;
  auto out = std::move(OutputFile::Open(dir.Sub("far.las")).value());
  LasFields fields;
  fields.bounds = {0, 0, 0, 1, 1, 1};
  LasFileWriter writer(*out, fields);
  ASSERT_TRUE(writer.Begin().ok());
  const Status far = writer.Point(At(1e6, 0, 0, 0));
  ASSERT_FALSE(far.ok());
  EXPECT_NE(far.message().find("far.las: point 0"), std::string::npos) << far.message();
}

TEST(LasFileWriter, StandardOutputIsRefusedBeforeAnythingIsWritten) {
  auto out = std::move(OutputFile::Open("-").value());
  LasFileWriter writer(*out, LasFields{});
  const Status refused = writer.Begin();
  EXPECT_EQ(refused.code(), StatusCode::kUnsupported);
  EXPECT_NE(refused.message().find("standard output"), std::string::npos) << refused.message();
  EXPECT_EQ(out->bytes(), 0u);
}

TEST(PointFileWriter, LasTakesIntensityAsSixteenBitsAndColourTimes257) {
  TempDir dir;
  const std::string path = dir.Sub("p.las");
  auto out = std::move(OutputFile::Open(path).value());
  PointFields fields;
  fields.colour = true;
  fields.bounds = {0, 0, 0, 2, 2, 2};
  PointFileWriter writer(*out, PointFileFormat::kLas, fields);
  ASSERT_TRUE(writer.Header(1).ok());
  const double p[3] = {1, 1.5, 2};
  const std::uint8_t rgb[3] = {255, 1, 128};
  ASSERT_TRUE(writer.Point(p, 20000.0f / 65535.0f, rgb, nullptr).ok());
  ASSERT_TRUE(writer.Finish().ok());
  ASSERT_TRUE(out->Commit().ok());
  const LasTestFile f = ReadLasForTest(path);
  ASSERT_EQ(f.points.size(), 1u);
  EXPECT_EQ(f.points[0].intensity, 20000);
  EXPECT_EQ(f.points[0].rgb[0], 65535);
  EXPECT_EQ(f.points[0].rgb[1], 257);
  EXPECT_EQ(f.points[0].rgb[2], 128 * 257);
}

}  // namespace
}  // namespace asbuilt
