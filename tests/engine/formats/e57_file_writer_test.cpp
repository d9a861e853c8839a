// E57: files written by E57FileWriter read back by the test kit's independent reader
// (tests/support/e57_test_reader.hpp: page CRCs, header, XML, section and packet headers,
// bit-pack decoding), which is first shown to read files libE57Format wrote.
#include "engine/formats/e57_file_writer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>

#include "engine/formats/crc32c.hpp"
#include "tests/support/e57_test_reader.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::E57TestData3D;
using testing::E57TestFile;
using testing::ReadE57ForTest;
using testing::TempDir;

TEST(E57TestReader, ReadsTheFilesLibE57FormatWrote) {
  const std::string dir = ASBUILT_SHARED_DATA_DIR "/real/e57";
  if (!std::filesystem::exists(dir + "/bunnyInt32.e57")) GTEST_SKIP() << dir << " is absent";
  E57TestFile f;
  ASSERT_NO_THROW(f = ReadE57ForTest(dir + "/bunnyInt32.e57"));
  ASSERT_EQ(f.scans.size(), 1u);
  EXPECT_EQ(f.scans[0].record_count, 30571u);
  EXPECT_EQ(f.scans[0].values["cartesianX"].size(), 30571u);
  ASSERT_NO_THROW(f = ReadE57ForTest(dir + "/A_B.e57"));
  EXPECT_EQ(f.scans.size(), 2u);
}

// A rotation of 30° about z and a translation, as a row-major world ← scanner matrix.
std::array<double, 16> Pose() {
  const double c = std::cos(std::numbers::pi / 6), s = std::sin(std::numbers::pi / 6);
  return {c, -s, 0, 100, s, c, 0, -20, 0, 0, 1, 3.5, 0, 0, 0, 1};
}

E57Point Sample(std::uint32_t i, std::uint32_t columns) {
  E57Point p;
  p.row = i / columns;
  p.column = i % columns;
  p.position[0] = 10 * std::cos(0.01 * i) + 1e-4 * (i % 7);
  p.position[1] = 10 * std::sin(0.01 * i);
  p.position[2] = -1.5 + 0.001 * p.row;
  p.intensity = static_cast<std::uint16_t>(i * 37 % 65536);
  p.rgb = {static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(i >> 3), 200};
  return p;
}

TEST(E57FileWriter, WritesPagedScansWithPoseBoundsLimitsAndLattice) {
  TempDir dir;
  const std::string path = dir.Sub("out.e57");
  auto out = std::move(OutputFile::Open(path).value());
  E57FileWriter writer(*out);
  ASSERT_TRUE(writer.Begin().ok());
  E57ScanFields structured;
  structured.name = "station <1> & ]]> done";
  structured.pose = Pose();
  structured.bounds = {-10, -10, -2, 10, 10, 0};
  structured.colour = true;
  structured.rows = 100;
  structured.columns = 120;
  ASSERT_TRUE(writer.BeginScan(structured).ok());
  const std::uint32_t n = 12000;  // several 64 KiB packets
  for (std::uint32_t i = 0; i < n; ++i)
    ASSERT_TRUE(writer.Point(Sample(i, 120)).ok());
  ASSERT_TRUE(writer.EndScan().ok());
  E57ScanFields cloud;
  cloud.name = "cloud";
  cloud.bounds = {-10, -10, -2, 10, 10, 0};
  ASSERT_TRUE(writer.BeginScan(cloud).ok());
  for (std::uint32_t i = 0; i < 5; ++i)
    ASSERT_TRUE(writer.Point(Sample(i, 120)).ok());
  ASSERT_TRUE(writer.EndScan().ok());
  ASSERT_TRUE(writer.Finish().ok());
  ASSERT_TRUE(out->Commit().ok());

  E57TestFile f;
  ASSERT_NO_THROW(f = ReadE57ForTest(path));
  ASSERT_EQ(f.scans.size(), 2u);
  E57TestData3D& s = f.scans[0];
  EXPECT_EQ(s.name, structured.name);
  EXPECT_NE(s.guid, f.scans[1].guid);
  EXPECT_EQ(s.record_count, n);
  ASSERT_TRUE(s.index_bounds.has_value());
  EXPECT_EQ(*s.index_bounds, (std::array<std::int64_t, 4>{0, 99, 0, 119}));
  EXPECT_NEAR(s.rotation[0], std::cos(std::numbers::pi / 12), 1e-12);
  EXPECT_NEAR(s.rotation[3], std::sin(std::numbers::pi / 12), 1e-12);
  EXPECT_EQ(s.translation, (std::array<double, 3>{100, -20, 3.5}));
  ASSERT_TRUE(s.intensity_limits && s.colour_limits && s.cartesian_bounds);
  EXPECT_EQ((*s.intensity_limits)[1], 65535);
  EXPECT_EQ((*s.colour_limits)[1], 255);
  for (std::uint32_t i = 0; i < n; ++i) {
    const E57Point p = Sample(i, 120);
    ASSERT_EQ(s.values["rowIndex"][i], p.row);
    ASSERT_EQ(s.values["columnIndex"][i], p.column);
    ASSERT_NEAR(s.values["cartesianX"][i], p.position[0], 0.5e-4 + 1e-12);
    ASSERT_NEAR(s.values["cartesianZ"][i], p.position[2], 0.5e-4 + 1e-12);
    ASSERT_EQ(s.values["intensity"][i], p.intensity);
    ASSERT_EQ(s.values["colorGreen"][i], p.rgb[1]);
    ASSERT_GE(s.values["cartesianY"][i], (*s.cartesian_bounds)[2]);
    ASSERT_LE(s.values["cartesianY"][i], (*s.cartesian_bounds)[3]);
  }
  EXPECT_FALSE(f.scans[1].index_bounds.has_value());
  EXPECT_EQ(f.scans[1].values.count("rowIndex"), 0u);
  EXPECT_EQ(f.scans[1].values.count("colorRed"), 0u);
  EXPECT_EQ(f.scans[1].record_count, 5u);
}

TEST(E57FileWriter, APointOutsideItsLatticeOrRangeIsRefused) {
  TempDir dir;
  auto out = std::move(OutputFile::Open(dir.Sub("bad.e57")).value());
  E57FileWriter writer(*out);
  ASSERT_TRUE(writer.Begin().ok());
  E57ScanFields scan;
  scan.name = "s";
  scan.bounds = {0, 0, 0, 1, 1, 1};
  scan.rows = scan.columns = 4;
  ASSERT_TRUE(writer.BeginScan(scan).ok());
  E57Point p;
  p.row = 4;
  EXPECT_NE(writer.Point(p).message().find("bad.e57: scan 's' cell (0, 4) is outside"),
            std::string::npos);
  p.row = 0;
  p.position[0] = 50;
  EXPECT_NE(writer.Point(p).message().find("outside the coordinate range"), std::string::npos);
  ASSERT_TRUE(writer.EndScan().ok());
  E57ScanFields huge = scan;
  huge.bounds = {-1e300, 0, 0, 1e300, 1, 1};
  EXPECT_NE(writer.BeginScan(huge).message().find("does not fit 52-bit integers"),
            std::string::npos);
  auto stdout_file = std::move(OutputFile::Open("-").value());
  E57FileWriter piped(*stdout_file);
  EXPECT_EQ(piped.Begin().code(), StatusCode::kUnsupported);
}

TEST(E57PageWriter, APatchedPageGetsItsChecksumRecomputed) {
  TempDir dir;
  const std::string path = dir.Sub("pages");
  auto out = std::move(OutputFile::Open(path).value());
  E57PageWriter pages(*out);
  pages.Keep(0);
  pages.Keep(1020);
  const std::vector<std::uint8_t> data(4000, 7);
  ASSERT_TRUE(pages.Write(data.data(), data.size()).ok());  // pages 0-2 out, 3 filling
  const std::uint8_t mark[4] = {1, 2, 3, 4};
  ASSERT_TRUE(pages.Patch(1018, mark, 4).ok()) << "spans kept pages 0 and 1";
  ASSERT_FALSE(pages.Patch(2100, mark, 4).ok()) << "page 2 was not kept";
  ASSERT_TRUE(pages.Patch(3100, mark, 4).ok()) << "page 3 is still being filled";
  EXPECT_EQ(E57PageWriter::ToPhysical(3100), 3u * 1024 + 40);
  ASSERT_TRUE(pages.Finish().ok());
  ASSERT_TRUE(out->Commit().ok());
  std::ifstream in(path, std::ios::binary);
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in),
                                        std::istreambuf_iterator<char>()};
  ASSERT_EQ(bytes.size(), 4u * 1024);
  EXPECT_EQ(bytes[1018], 1);
  EXPECT_EQ(bytes[1024], 3) << "logical 1020 is the first byte of page 1";
  EXPECT_EQ(bytes[3112], 1);
  for (std::size_t page = 0; page < 4; ++page) {
    const std::uint8_t* p = bytes.data() + page * 1024;
    const std::uint32_t stored = std::uint32_t{p[1020]} << 24 | std::uint32_t{p[1021]} << 16 |
                                 std::uint32_t{p[1022]} << 8 | p[1023];
    EXPECT_EQ(Crc32c({p, 1020}), stored) << "page " << page;
  }
}

}  // namespace
}  // namespace asbuilt
