// Round trips out to the exchange formats: LAS → archive → LAS keeps the points within the
// quantum with their intensity and colour; a structured E57 → archive → E57 keeps the lattice
// (rowIndex/columnIndex), the points, the pose and the limits. The written files are read by the
// test kit's independent readers (tests/support/las_test_reader.hpp, e57_test_reader.hpp); the
// E57 is also ingested again through the repo's reader.
#include "engine/points/point_export.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>

#include "engine/formats/las_file_writer.hpp"
#include "engine/ingest/ingest.hpp"
#include "tests/support/e57_test_reader.hpp"
#include "tests/support/e57_writer.hpp"
#include "tests/support/las_test_reader.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::E57TestData3D;
using testing::LasTestFile;
using testing::LasTestPoint;
using testing::TempDir;

constexpr double kPi = std::numbers::pi;
constexpr double kQuantum = 1e-4;
const double kStation[3] = {352140, 5601870, 118};  // a UTM-like scanner position

Result<ScanInfo> IngestOne(const std::string& archive, const std::string& file,
                           std::optional<std::array<double, 3>> origin = std::nullopt) {
  IngestOptions options;
  options.archive = archive;
  options.files = {file};
  options.tile_size = 16;
  options.progress = ProgressMode::kNone;
  options.memory_bytes = 64u << 20;
  options.origin = origin;
  options.resolution_degrees = origin ? 0.5 : 0;
  ASBUILT_ASSIGN_OR_RETURN(auto report, Ingest(options, nullptr));
  if (report.files.size() != 1 || report.files[0].scans.size() != 1)
    return Status::Internal("expected one scan");
  return report.files[0].scans[0];
}

Result<std::uint64_t> Export(const std::string& archive, const ScanInfo& scan,
                             PointFileFormat format, CoordinateFrame frame,
                             const std::string& output) {
  ASBUILT_ASSIGN_OR_RETURN(auto store, OpenArchive(archive, {.read_only = true}));
  return ExportPoints(*store, scan, {format, frame, output, "points"}, nullptr);
}

// A single-station cloud around kStation: directions on a 2° × 3° lattice (cells of a 0.5°
// binning grid apart), ranges 5-20 m, intensity and 8-bit colour stored as 16 bits (× 257).
std::string WriteStationLas(const TempDir& dir) {
  const std::string path = dir.Sub("station.las");
  auto out = std::move(OutputFile::Open(path).value());
  LasFields fields;
  fields.colour = true;
  fields.bounds = {kStation[0] - 20, kStation[1] - 20, kStation[2] - 20,
                   kStation[0] + 20, kStation[1] + 20, kStation[2] + 20};
  LasFileWriter writer(*out, fields);
  EXPECT_TRUE(writer.Begin().ok());
  for (int a = 0; a < 180; ++a)
    for (int e = -10; e <= 10; ++e) {
      const double az = a * 2 * kPi / 180, el = e * 3 * kPi / 180;
      const double range = 5 + 15 * (0.5 + 0.5 * std::sin(0.3 * a + 0.7 * e));
      LasPoint p;
      p.position[0] = kStation[0] + range * std::cos(el) * std::cos(az);
      p.position[1] = kStation[1] + range * std::cos(el) * std::sin(az);
      p.position[2] = kStation[2] + range * std::sin(el);
      p.intensity = static_cast<std::uint16_t>((a * 331 + e * 17 + 1000) % 65536);
      p.rgb = {static_cast<std::uint16_t>(257 * (a % 256)),
               static_cast<std::uint16_t>(257 * ((e + 10) * 12)), 257 * 200};
      EXPECT_TRUE(writer.Point(p).ok());
    }
  EXPECT_TRUE(writer.Finish().ok());
  EXPECT_TRUE(out->Commit().ok());
  return path;
}

// The lattice direction of a point as seen from kStation: its key for matching.
std::pair<long, long> Direction(const LasTestPoint& p) {
  const double dx = p.x - kStation[0], dy = p.y - kStation[1], dz = p.z - kStation[2];
  const double az = std::atan2(dy, dx) * 180 / kPi, el = std::atan2(dz, std::hypot(dx, dy));
  return {std::lround((az < -1 ? az + 360 : az) / 2), std::lround(el * 180 / kPi / 3)};
}

TEST(LasRoundTrip, LasThroughTheArchiveComesBackWithinTheQuantumWithIntensityAndColour) {
  TempDir dir;
  const std::string source = WriteStationLas(dir);
  const LasTestFile in = testing::ReadLasForTest(source);
  auto scan =
      IngestOne(dir.Sub("a"), source, std::array<double, 3>{kStation[0], kStation[1], kStation[2]});
  ASSERT_TRUE(scan.ok()) << scan.status().ToString();
  ASSERT_EQ(scan->stats.points, in.count) << "one point per binning cell: none dropped";
  const std::string exported = dir.Sub("back.las");
  auto written =
      Export(dir.Sub("a"), *scan, PointFileFormat::kLas, CoordinateFrame::kWorld, exported);
  ASSERT_TRUE(written.ok()) << written.status().ToString();
  LasTestFile out;
  ASSERT_NO_THROW(out = testing::ReadLasForTest(exported));
  ASSERT_EQ(out.count, in.count);
  EXPECT_EQ(out.format, 7u);
  EXPECT_EQ(out.scale[0], kQuantum);
  std::map<std::pair<long, long>, const LasTestPoint*> by_direction;
  for (const LasTestPoint& p : in.points)
    by_direction[Direction(p)] = &p;
  ASSERT_EQ(by_direction.size(), in.points.size());
  for (const LasTestPoint& p : out.points) {
    const auto found = by_direction.find(Direction(p));
    ASSERT_NE(found, by_direction.end());
    const LasTestPoint& q = *found->second;
    ASSERT_NEAR(p.x, q.x, kQuantum);
    ASSERT_NEAR(p.y, q.y, kQuantum);
    ASSERT_NEAR(p.z, q.z, kQuantum);
    ASSERT_EQ(p.intensity, q.intensity);
    ASSERT_EQ(p.rgb, q.rgb);
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(out.min[static_cast<std::size_t>(k)], in.min[static_cast<std::size_t>(k)],
                kQuantum);
    EXPECT_NEAR(out.max[static_cast<std::size_t>(k)], in.max[static_cast<std::size_t>(k)],
                kQuantum);
  }
}

// A structured scan of 80 × 60 cells, every 9th without a return, posed 20° about z and moved.
testing::E57TestScan StructuredScan() {
  testing::E57TestScan scan;
  scan.name = "station-7";
  scan.rows = 60;
  scan.columns = 80;
  scan.invalid_state = true;
  scan.colour = true;
  scan.coordinates = testing::E57Coordinates::kScaledInteger;
  scan.rotation = {std::cos(kPi / 18), 0, 0, std::sin(kPi / 18)};
  scan.translation = {12.5, -4, 1.25};
  scan.records = 80 * 60;
  scan.point = [](std::uint64_t i) {
    const auto c = static_cast<std::uint32_t>(i / 60), r = static_cast<std::uint32_t>(i % 60);
    testing::E57TestPoint p;
    const double az = (-40 + 1.0 * c) * kPi / 180, el = (45 - 1.2 * r) * kPi / 180;
    const double range = 4 + std::sin(0.1 * c) + 0.5 * std::cos(0.2 * r);
    p.a = std::round(range * std::cos(el) * std::cos(az) / kQuantum) * kQuantum;
    p.b = std::round(range * std::cos(el) * std::sin(az) / kQuantum) * kQuantum;
    p.c = std::round(range * std::sin(el) / kQuantum) * kQuantum;
    p.intensity = (7 * c + 13 * r) % 4096;
    p.rgb = {static_cast<std::uint16_t>(c * 3 % 256), static_cast<std::uint16_t>(r * 4), 90};
    p.row = r;
    p.column = c;
    p.invalid = i % 9 == 0 ? 2 : 0;
    return p;
  };
  return scan;
}

// The cells of an E57 scan as (row, column) → x y z intensity(0..1) red green blue.
std::map<std::pair<long, long>, std::array<double, 7>> Cells(E57TestData3D& s) {
  std::map<std::pair<long, long>, std::array<double, 7>> cells;
  const double lo = s.intensity_limits ? (*s.intensity_limits)[0] : 0;
  const double hi = s.intensity_limits ? (*s.intensity_limits)[1] : 1;
  for (std::uint64_t i = 0; i < s.record_count; ++i) {
    if (s.values.count("cartesianInvalidState") && s.values["cartesianInvalidState"][i] != 0)
      continue;
    cells[{std::lround(s.values["rowIndex"][i]), std::lround(s.values["columnIndex"][i])}] = {
        s.values["cartesianX"][i], s.values["cartesianY"][i],
        s.values["cartesianZ"][i], (s.values["intensity"][i] - lo) / (hi - lo),
        s.values["colorRed"][i],   s.values["colorGreen"][i],
        s.values["colorBlue"][i]};
  }
  return cells;
}

TEST(E57RoundTrip, AStructuredScanComesBackWithItsLatticePointsPoseAndLimits) {
  TempDir dir;
  const std::string source = dir.Sub("station.e57");
  testing::WriteE57File(source, {StructuredScan()});
  auto in = testing::ReadE57ForTest(source);
  auto scan = IngestOne(dir.Sub("a"), source);
  ASSERT_TRUE(scan.ok()) << scan.status().ToString();
  ASSERT_TRUE(scan->structured);
  const std::string exported = dir.Sub("back.e57");
  auto written =
      Export(dir.Sub("a"), *scan, PointFileFormat::kE57, CoordinateFrame::kScanner, exported);
  ASSERT_TRUE(written.ok()) << written.status().ToString();
  testing::E57TestFile out;
  ASSERT_NO_THROW(out = testing::ReadE57ForTest(exported));
  ASSERT_EQ(out.scans.size(), 1u);
  E57TestData3D& s = out.scans[0];
  EXPECT_EQ(s.name, "station-7");
  ASSERT_TRUE(s.index_bounds.has_value());
  EXPECT_EQ(*s.index_bounds, (std::array<std::int64_t, 4>{0, 59, 0, 79}));
  for (std::size_t k = 0; k < 4; ++k)
    EXPECT_NEAR(s.rotation[k], in.scans[0].rotation[k], 1e-9);
  EXPECT_EQ(s.translation, in.scans[0].translation);
  const auto before = Cells(in.scans[0]), after = Cells(s);
  ASSERT_EQ(after.size(), before.size());
  ASSERT_EQ(after.size(), 80u * 60 - (80 * 60 + 8) / 9);
  for (const auto& [cell, v] : before) {
    const auto found = after.find(cell);
    ASSERT_NE(found, after.end()) << "row " << cell.first << " column " << cell.second;
    for (int k = 0; k < 3; ++k)
      ASSERT_NEAR(found->second[static_cast<std::size_t>(k)], v[static_cast<std::size_t>(k)],
                  kQuantum);
    ASSERT_NEAR(found->second[3], v[3], 1.0 / 65535);
    for (int k = 4; k < 7; ++k)
      ASSERT_EQ(found->second[static_cast<std::size_t>(k)], v[static_cast<std::size_t>(k)]);
  }

  // The written file through the repo's own reader: the same lattice and points again.
  auto again = IngestOne(dir.Sub("b"), exported);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_TRUE(again->structured);
  EXPECT_EQ(again->rows, scan->rows);
  EXPECT_EQ(again->columns, scan->columns);
  EXPECT_EQ(again->stats.points, scan->stats.points);
  for (std::size_t k = 0; k < 16; ++k)
    EXPECT_NEAR(again->pose[k], scan->pose[k], 1e-12) << "pose element " << k;
  const std::string twice = dir.Sub("twice.e57");
  ASSERT_TRUE(
      Export(dir.Sub("b"), *again, PointFileFormat::kE57, CoordinateFrame::kScanner, twice).ok());
  auto last = testing::ReadE57ForTest(twice);
  EXPECT_EQ(Cells(last.scans[0]), after);
}

TEST(E57RoundTrip, RealFilesComeBackAsE57AndLasWithEveryStoredPoint) {
  const std::string real = ASBUILT_SHARED_DATA_DIR "/real/e57";
  if (!std::filesystem::exists(real + "/A_B.e57")) GTEST_SKIP() << real << " is absent";
  TempDir dir;
  IngestOptions options;
  options.archive = dir.Sub("a");
  options.files = {real + "/A_B.e57", real + "/ColourRepresentation.e57", real + "/bunnyInt32.e57"};
  options.progress = ProgressMode::kNone;
  options.memory_bytes = 64u << 20;
  auto report = Ingest(options, nullptr);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  for (const IngestedFile& file : report->files)
    for (const ScanInfo& scan : file.scans) {
      const std::string e57 = dir.Sub(std::to_string(scan.id) + ".e57");
      const std::string las = dir.Sub(std::to_string(scan.id) + ".las");
      ASSERT_TRUE(
          Export(options.archive, scan, PointFileFormat::kE57, CoordinateFrame::kScanner, e57)
              .ok());
      ASSERT_TRUE(
          Export(options.archive, scan, PointFileFormat::kLas, CoordinateFrame::kWorld, las).ok());
      testing::E57TestFile e;
      ASSERT_NO_THROW(e = testing::ReadE57ForTest(e57)) << scan.name;
      LasTestFile l;
      ASSERT_NO_THROW(l = testing::ReadLasForTest(las)) << scan.name;
      ASSERT_EQ(e.scans.size(), 1u);
      EXPECT_EQ(e.scans[0].name, scan.source_name.empty() ? scan.name : scan.source_name);
      EXPECT_EQ(e.scans[0].record_count, scan.stats.points) << scan.name;
      EXPECT_EQ(l.count, scan.stats.points) << scan.name;
      EXPECT_EQ(l.format, scan.has_colour ? 7u : 6u);
      EXPECT_EQ(e.scans[0].values.count("colorRed"), scan.has_colour ? 1u : 0u);
      // The LAS holds the E57's points moved by the scan's pose.
      const auto& m = scan.pose;
      const double p[3] = {e.scans[0].values["cartesianX"][0], e.scans[0].values["cartesianY"][0],
                           e.scans[0].values["cartesianZ"][0]};
      const double world[3] = {l.points[0].x, l.points[0].y, l.points[0].z};
      for (std::size_t r = 0; r < 3; ++r)
        EXPECT_NEAR(m[4 * r] * p[0] + m[4 * r + 1] * p[1] + m[4 * r + 2] * p[2] + m[4 * r + 3],
                    world[r], kQuantum)
            << scan.name;
    }
}

TEST(PointExport, E57RefusesTheWorldFrameAndLasRefusesStandardOutput) {
  TempDir dir;
  const std::string source = dir.Sub("station.e57");
  testing::WriteE57File(source, {StructuredScan()});
  auto scan = IngestOne(dir.Sub("a"), source);
  ASSERT_TRUE(scan.ok());
  auto world =
      Export(dir.Sub("a"), *scan, PointFileFormat::kE57, CoordinateFrame::kWorld, dir.Sub("w.e57"));
  ASSERT_FALSE(world.ok());
  EXPECT_NE(world.status().message().find("w.e57: E57 holds scanner-frame points"),
            std::string::npos);
  auto piped = Export(dir.Sub("a"), *scan, PointFileFormat::kLas, CoordinateFrame::kWorld, "-");
  ASSERT_FALSE(piped.ok());
  EXPECT_EQ(piped.status().code(), StatusCode::kUnsupported);
}

}  // namespace
}  // namespace asbuilt
