// Attributes (issue 18 item 3): every per-point field of LAS (with extra bytes), PLY and PCD goes
// into the `attributes` layer with its point — through stacked cells (several points in one cell,
// nearest first) and through the spill files of a small --memory — and comes back out: LAS → LAS
// keeps every field, the extra bytes included; PCD and PLY exports carry them by name and type;
// an E57's returns and time stamps go with each return.
#include "engine/ingest/formats/point_attributes.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "engine/ingest/ingest.hpp"
#include "engine/points/point_export.hpp"
#include "tests/support/archive_dump.hpp"
#include "tests/support/e57_test_reader.hpp"
#include "tests/support/e57_writer.hpp"
#include "tests/support/las_test_reader.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::TempDir;

template <typename T>
void Put(std::string& out, std::size_t at, T v) {
  if (out.size() < at + sizeof v) out.resize(at + sizeof v, '\0');
  std::memcpy(out.data() + at, &v, sizeof v);
}

// The fields a test point carries, as LAS format 6 and its two extra bytes fields hold them.
struct Fields {
  std::uint8_t ret = 1, returns = 1, classification = 0, flags = 0, user = 0;
  std::int16_t angle = 0;
  std::uint16_t source = 0, amplitude = 0;
  double time = 0;
  float deviation = 0;
  auto Key() const {
    return std::tie(ret, returns, classification, flags, user, angle, source, amplitude, time,
                    deviation);
  }
  bool operator==(const Fields& o) const { return Key() == o.Key(); }
};

struct Point {
  std::int32_t raw[3];  // mm, offset 0
  Fields f;
};

// Points on few directions, each direction at several ranges, so most cells hold several points.
std::vector<Point> StackedPoints(int n) {
  std::vector<Point> points;
  for (int i = 0; i < n; ++i) {
    const int direction = i % 97, step = i / 97;
    const double az = direction * 0.05, el = (direction % 7) * 0.04, r = 4000 + 250.0 * step;
    Point p{{static_cast<std::int32_t>(std::lround(r * std::cos(el) * std::cos(az))),
             static_cast<std::int32_t>(std::lround(r * std::cos(el) * std::sin(az))),
             static_cast<std::int32_t>(std::lround(r * std::sin(el)))},
            {}};
    p.f.ret = static_cast<std::uint8_t>(i % 3 + 1);
    p.f.returns = 3;
    p.f.classification = static_cast<std::uint8_t>(i % 19);
    p.f.flags = static_cast<std::uint8_t>(i % 16);
    p.f.user = static_cast<std::uint8_t>(i * 7);
    p.f.angle = static_cast<std::int16_t>(i % 3000 - 1500);
    p.f.source = static_cast<std::uint16_t>(i);
    p.f.amplitude = static_cast<std::uint16_t>(i * 13);
    p.f.time = 1e5 + i * 1e-3;
    p.f.deviation = static_cast<float>(i) * 0.25f;
    points.push_back(p);
  }
  return points;
}

// LAS 1.4 point format 6 with an extra-bytes VLR: "amplitude" u16, "deviation" float.
std::string LasBytes(const std::vector<Point>& points) {
  std::string vlr(54 + 2 * 192, '\0');
  std::memcpy(vlr.data() + 2, "LASF_Spec", 9);
  Put<std::uint16_t>(vlr, 18, 4);
  Put<std::uint16_t>(vlr, 20, 2 * 192);
  vlr[54 + 2] = 3;  // unsigned short
  std::memcpy(vlr.data() + 54 + 4, "amplitude", 9);
  vlr[54 + 192 + 2] = 9;  // float
  std::memcpy(vlr.data() + 54 + 192 + 4, "deviation", 9);
  std::string out(375, '\0');
  std::memcpy(out.data(), "LASF", 4);
  out[24] = 1;
  out[25] = 4;
  Put<std::uint16_t>(out, 94, 375);
  Put<std::uint32_t>(out, 96, static_cast<std::uint32_t>(375 + vlr.size()));
  Put<std::uint32_t>(out, 100, 1);
  out[104] = 6;
  Put<std::uint16_t>(out, 105, 36);
  for (int k = 0; k < 3; ++k) {
    Put<double>(out, 131 + 8 * static_cast<std::size_t>(k), 0.001);
    Put<double>(out, 179 + 16 * static_cast<std::size_t>(k), 100.0);
    Put<double>(out, 187 + 16 * static_cast<std::size_t>(k), -100.0);
  }
  Put<std::uint64_t>(out, 247, points.size());
  out += vlr;
  for (const Point& p : points) {
    std::string r(36, '\0');
    for (int k = 0; k < 3; ++k)
      Put<std::int32_t>(r, 4 * static_cast<std::size_t>(k), p.raw[k]);
    Put<std::uint16_t>(r, 12, 1000);
    r[14] = static_cast<char>(p.f.ret | (p.f.returns << 4));
    r[15] = static_cast<char>(p.f.flags);
    r[16] = static_cast<char>(p.f.classification);
    r[17] = static_cast<char>(p.f.user);
    Put<std::int16_t>(r, 18, p.f.angle);
    Put<std::uint16_t>(r, 20, p.f.source);
    Put<double>(r, 22, p.f.time);
    Put<std::uint16_t>(r, 30, p.f.amplitude);
    Put<float>(r, 32, p.f.deviation);
    out += r;
  }
  return out;
}

Result<ScanInfo> IngestOne(const std::string& archive, const std::string& file,
                           std::uint64_t memory) {
  IngestOptions options;
  options.archive = archive;
  options.files = {file};
  options.tile_size = 16;
  options.progress = ProgressMode::kNone;
  options.memory_bytes = memory;
  options.origin = std::array<double, 3>{0, 0, 0};
  options.resolution_degrees = 1;
  ASBUILT_ASSIGN_OR_RETURN(auto report, Ingest(options, nullptr));
  if (report.files.size() != 1 || report.files[0].scans.size() != 1)
    return Status::Internal("expected one scan");
  return report.files[0].scans[0];
}

Result<std::uint64_t> Export(const std::string& archive, const ScanInfo& scan,
                             PointFileFormat format, const std::string& output) {
  ASBUILT_ASSIGN_OR_RETURN(auto store, OpenArchive(archive, {.read_only = true}));
  // PCD as float64 (--pcd-double): the records below are read with double x y z.
  return ExportPoints(*store, scan,
                      {format, CoordinateFrame::kScanner, output, "points", false, true}, nullptr);
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

using Key = std::array<std::int32_t, 3>;

TEST(PointAttributes, LasFieldsAndExtraBytesGoThroughStackedCellsAndSpillsAndBackToLas) {
  TempDir dir;
  const auto points = StackedPoints(4000);
  std::ofstream(dir.Sub("in.las"), std::ios::binary) << LasBytes(points);
  std::map<Key, Fields> expected;
  for (const Point& p : points)
    expected[{p.raw[0], p.raw[1], p.raw[2]}] = p.f;
  ASSERT_EQ(expected.size(), points.size());
  // In memory, and spilled through group files (a budget below the grid).
  for (const std::uint64_t memory : {std::uint64_t{64} << 20, std::uint64_t{600} << 10}) {
    const std::string archive = dir.Sub("a" + std::to_string(memory));
    auto scan = IngestOne(archive, dir.Sub("in.las"), memory);
    ASSERT_TRUE(scan.ok()) << scan.status().ToString();
    EXPECT_EQ(scan->stats.points, points.size());
    EXPECT_GT(scan->stats.stacked, points.size() / 2);
    std::vector<std::string> names;
    for (const ScanAttribute& a : scan->attributes)
      names.push_back(a.name + ":" + std::string(ChannelTypeName(a.type)));
    EXPECT_EQ(
        names,
        (std::vector<std::string>{
            "return_number:uint8", "number_of_returns:uint8", "classification_flags:uint8",
            "scanner_channel:uint8", "scan_direction:uint8", "edge_of_flight_line:uint8",
            "classification:uint8", "user_data:uint8", "scan_angle:int16", "point_source_id:uint16",
            "gps_time:float64", "amplitude:uint16", "deviation:float32"}));
    const std::string out = dir.Sub("out.las");
    auto written = Export(archive, *scan, PointFileFormat::kLas, out);
    ASSERT_TRUE(written.ok()) << written.status().ToString();
    const testing::LasTestFile file = testing::ReadLasForTest(out);
    ASSERT_EQ(file.points.size(), points.size());
    // The extra bytes after format 6's 30 bytes, described by the VLR the LAS reader reads.
    ASSERT_EQ(file.record_length, 36);
    EXPECT_EQ(file.vlr_count, 1u);
    const std::string bytes = Slurp(out);
    for (std::size_t i = 0; i < file.points.size(); ++i) {
      const testing::LasTestPoint& p = file.points[i];
      const Key key{static_cast<std::int32_t>(std::lround(p.x * 1000)),
                    static_cast<std::int32_t>(std::lround(p.y * 1000)),
                    static_cast<std::int32_t>(std::lround(p.z * 1000))};
      const auto it = expected.find(key);
      ASSERT_NE(it, expected.end());
      const Fields& f = it->second;
      EXPECT_EQ(p.return_number, f.ret);
      EXPECT_EQ(p.number_of_returns, f.returns);
      EXPECT_EQ(p.classification, f.classification);
      EXPECT_EQ(p.flags_byte, f.flags);
      EXPECT_EQ(p.user_data, f.user);
      EXPECT_EQ(p.scan_angle, f.angle);
      EXPECT_EQ(p.point_source_id, f.source);
      EXPECT_EQ(p.gps_time, f.time);
      const char* extra = bytes.data() + file.data_offset + i * file.record_length + 30;
      std::uint16_t amplitude;
      float deviation;
      std::memcpy(&amplitude, extra, 2);
      std::memcpy(&deviation, extra + 2, 4);
      EXPECT_EQ(amplitude, f.amplitude);
      EXPECT_EQ(deviation, f.deviation);
    }
    // Ingested again, the written LAS gives the same attributes (the extra bytes by name).
    auto again = IngestOne(dir.Sub("again" + std::to_string(memory)), out, memory);
    ASSERT_TRUE(again.ok()) << again.status().ToString();
    EXPECT_EQ(again->attributes.size(), scan->attributes.size());
    for (std::size_t k = 0; k < again->attributes.size(); ++k) {
      EXPECT_EQ(again->attributes[k].name, scan->attributes[k].name);
      EXPECT_EQ(again->attributes[k].type, scan->attributes[k].type);
    }
  }
  // The spilled archive is the in-memory one, attribute tiles included.
  const auto roomy = testing::DumpDatabase(dir.Sub("a" + std::to_string(64u << 20)), Db::kTiles);
  EXPECT_EQ(
      testing::FirstDifference(
          testing::DumpDatabase(dir.Sub("a" + std::to_string(600u << 10)), Db::kTiles), roomy),
      "");
  std::size_t attribute_tiles = 0;
  for (const auto& [key, value] : roomy)
    attribute_tiles += key.size() > 5 && key[4] == 0 && key[5] == kAttributesLayer;
  EXPECT_GT(attribute_tiles, 0u);
  EXPECT_EQ(2 * attribute_tiles, roomy.size());  // one per point tile
}

// The records of a binary PCD export: x y z F8, intensity F4, then the attributes.
TEST(PointAttributes, PcdAndPlyExportsCarryEveryAttributeByNameAndType) {
  TempDir dir;
  const auto points = StackedPoints(1500);
  std::ofstream(dir.Sub("in.las"), std::ios::binary) << LasBytes(points);
  const std::string archive = dir.Sub("a");
  auto scan = IngestOne(archive, dir.Sub("in.las"), 64u << 20);
  ASSERT_TRUE(scan.ok()) << scan.status().ToString();
  ASSERT_TRUE(Export(archive, *scan, PointFileFormat::kPcd, dir.Sub("out.pcd")).ok());
  const std::string pcd = Slurp(dir.Sub("out.pcd"));
  EXPECT_NE(pcd.find("FIELDS x y z intensity return_number number_of_returns "
                     "classification_flags scanner_channel scan_direction edge_of_flight_line "
                     "classification user_data scan_angle point_source_id gps_time amplitude "
                     "deviation\n"),
            std::string::npos);
  EXPECT_NE(pcd.find("SIZE 8 8 8 4 1 1 1 1 1 1 1 1 2 2 8 2 4\n"), std::string::npos);
  EXPECT_NE(pcd.find("TYPE F F F F U U U U U U U U I U F U F\n"), std::string::npos);
  const std::size_t body = pcd.find("DATA binary\n") + 12;
  constexpr std::size_t kRecord = 28 + 8 + 2 + 2 + 8 + 2 + 4;
  ASSERT_EQ(pcd.size() - body, points.size() * kRecord);
  std::map<Key, Fields> read;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const char* r = pcd.data() + body + i * kRecord;
    double xyz[3];
    std::memcpy(xyz, r, 24);
    Fields f;
    f.ret = static_cast<std::uint8_t>(r[28]);
    f.returns = static_cast<std::uint8_t>(r[29]);
    f.flags = static_cast<std::uint8_t>(r[30]);
    f.classification = static_cast<std::uint8_t>(r[34]);
    f.user = static_cast<std::uint8_t>(r[35]);
    std::memcpy(&f.angle, r + 36, 2);
    std::memcpy(&f.source, r + 38, 2);
    std::memcpy(&f.time, r + 40, 8);
    std::memcpy(&f.amplitude, r + 48, 2);
    std::memcpy(&f.deviation, r + 50, 4);
    read[{static_cast<std::int32_t>(std::lround(xyz[0] * 1000)),
          static_cast<std::int32_t>(std::lround(xyz[1] * 1000)),
          static_cast<std::int32_t>(std::lround(xyz[2] * 1000))}] = f;
  }
  for (const Point& p : points) {
    const auto it = read.find({p.raw[0], p.raw[1], p.raw[2]});
    ASSERT_NE(it, read.end());
    EXPECT_EQ(it->second, p.f);
  }
  ASSERT_TRUE(Export(archive, *scan, PointFileFormat::kPly, dir.Sub("out.ply")).ok());
  const std::string ply = Slurp(dir.Sub("out.ply"));
  EXPECT_NE(ply.find("property short scan_angle\nproperty ushort point_source_id\nproperty "
                     "double gps_time\nproperty ushort amplitude\nproperty float deviation\n"
                     "end_header\n"),
            std::string::npos);
  EXPECT_EQ(ply.size() - (ply.find("end_header\n") + 11), points.size() * kRecord);
}

// A structured E57 whose cells hold one or two returns: returnIndex, returnCount and timeStamp
// go with each return, the second return stacked behind the first in its cell.
TEST(PointAttributes, E57ReturnsAndTimestampsGoWithEachReturnOfACell) {
  TempDir dir;
  testing::E57TestScan scan;
  scan.rows = 20;
  scan.columns = 30;
  scan.returns = true;
  scan.records = 600 + 200;
  scan.point = [](std::uint64_t i) {
    testing::E57TestPoint p;
    const std::uint64_t cell = i < 600 ? i : 3 * (i - 600);
    p.row = static_cast<std::int64_t>(cell % 20);
    p.column = static_cast<std::int64_t>(cell / 20);
    const double az = 0.01 * static_cast<double>(p.column), el = 0.01 * static_cast<double>(p.row);
    const double r = i < 600 ? 5 : 8;
    p.a = r * std::cos(el) * std::cos(az);
    p.b = r * std::cos(el) * std::sin(az);
    p.c = r * std::sin(el);
    p.intensity = 100;
    const bool two = cell % 3 == 0 && cell < 600;
    p.return_index = i < 600 ? 0 : 1;
    p.return_count = two ? 2 : 1;
    p.time_stamp = 100 + 1e-6 * static_cast<double>(i);
    return p;
  };
  testing::WriteE57File(dir.Sub("s.e57"), {scan}, {});
  auto ingested = IngestOne(dir.Sub("a"), dir.Sub("s.e57"), 64u << 20);
  ASSERT_TRUE(ingested.ok()) << ingested.status().ToString();
  EXPECT_TRUE(ingested->structured);
  EXPECT_EQ(ingested->stats.points, 800u);
  EXPECT_EQ(ingested->stats.stacked, 200u);
  ASSERT_EQ(ingested->attributes.size(), 3u);
  EXPECT_EQ(ingested->attributes[0].name, "returnIndex");
  EXPECT_EQ(ingested->attributes[0].type, ChannelType::kUint8);
  EXPECT_EQ(ingested->attributes[1].name, "returnCount");
  EXPECT_EQ(ingested->attributes[2].name, "timeStamp");
  EXPECT_EQ(ingested->attributes[2].type, ChannelType::kFloat64);
  // Out as E57 (the standard's returnIndex, returnCount, timeStamp) and in again: the same.
  ASSERT_TRUE(Export(dir.Sub("a"), *ingested, PointFileFormat::kE57, dir.Sub("t.e57")).ok());
  // The independent reader decodes the standard's fields by their prototype.
  const testing::E57TestFile written = testing::ReadE57ForTest(dir.Sub("t.e57"));
  ASSERT_EQ(written.scans.size(), 1u);
  const auto& values = written.scans[0].values;
  ASSERT_EQ(values.at("timeStamp").size(), 800u);
  std::multiset<double> times(values.at("timeStamp").begin(), values.at("timeStamp").end());
  EXPECT_EQ(times.count(100 + 1e-6 * 650), 1u);
  EXPECT_EQ(std::count(values.at("returnIndex").begin(), values.at("returnIndex").end(), 1.0), 200);
  auto again = IngestOne(dir.Sub("b"), dir.Sub("t.e57"), 64u << 20);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_EQ(again->attributes, ingested->attributes) << again->attributes.size();
  EXPECT_EQ(again->stats.stacked, 200u);
  ASSERT_TRUE(Export(dir.Sub("b"), *again, PointFileFormat::kPcd, dir.Sub("s.pcd")).ok());
  const std::string pcd = Slurp(dir.Sub("s.pcd"));
  const std::size_t body = pcd.find("DATA binary\n") + 12;
  constexpr std::size_t kRecord = 28 + 1 + 1 + 8;
  ASSERT_EQ(pcd.size() - body, 800 * kRecord);
  std::set<std::uint64_t> seen;
  for (std::size_t k = 0; k < 800; ++k) {
    const char* r = pcd.data() + body + k * kRecord;
    double xyz[3], time;
    std::memcpy(xyz, r, 24);
    std::memcpy(&time, r + 30, 8);
    const auto i = static_cast<std::uint64_t>(std::llround((time - 100) * 1e6));
    const testing::E57TestPoint want = scan.point(i);
    EXPECT_EQ(static_cast<std::uint8_t>(r[28]), want.return_index) << i;
    EXPECT_EQ(static_cast<std::uint8_t>(r[29]), want.return_count) << i;
    EXPECT_NEAR(xyz[0], want.a, 1e-3) << i;  // the time stamp went with its own point
    EXPECT_NEAR(xyz[2], want.c, 1e-3) << i;
    seen.insert(i);
  }
  EXPECT_EQ(seen.size(), 800u);
}

}  // namespace
}  // namespace asbuilt
