// Ingest of PLY / PCD / XYZ through the ingest driver: binning, round trip through export,
// collisions, organized lattices, restart after an interruption, bad input, real files.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

#include "engine/archive/archive_verify.hpp"
#include "engine/ingest/ingest.hpp"
#include "engine/ingest/pipeline/ingest_ledger.hpp"
#include "engine/points/point_export.hpp"
#include "engine/tiles/decoded_points.hpp"
#include "engine/tiles/scan_reader.hpp"
#include "tests/support/archive_dump.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::TempDir;
constexpr double kPi = std::numbers::pi;
const std::string kReal = std::string(ASBUILT_SHARED_DATA_DIR) + "/real";

struct Pt {
  double x, y, z;
  float intensity;
  std::uint8_t r, g, b;
};

// One point per cell of a 40 x 30 grid of 1° cells around `origin` (jittered inside the cells,
// at ranges 2..6 m), plus `duplicates` farther points along the directions of earlier ones and
// one nearer point per 50 cells that arrives after the point it displaces.
struct Cloud {
  std::vector<Pt> points;    // in file order
  std::vector<Pt> expected;  // what the grid keeps
  std::uint64_t collisions = 0;
};

Cloud MakeCloud(std::array<double, 3> origin, int duplicates) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.35, 0.65), range(2.0, 6.0), unit(0.0, 1.0);
  Cloud cloud;
  const double step = kPi / 180;
  auto at = [&](double azimuth, double zenith, double r, const Pt& like) {
    Pt p = like;
    p.x = origin[0] + r * std::cos(azimuth) * std::sin(zenith);
    p.y = origin[1] + r * std::sin(azimuth) * std::sin(zenith);
    p.z = origin[2] + r * std::cos(zenith);
    // Six decimals, as the files are written.
    p.x = std::round(p.x * 1e6) / 1e6;
    p.y = std::round(p.y * 1e6) / 1e6;
    p.z = std::round(p.z * 1e6) / 1e6;
    return p;
  };
  std::vector<std::array<double, 3>> directions;
  for (int c = 0; c < 40; ++c)
    for (int row = 0; row < 30; ++row) {
      // The first cell's point sits at its corner so the grid starts on the cell edges.
      const double fa = c == 0 && row == 0 ? 0.3 : u(rng), fz = c == 0 && row == 0 ? 0.3 : u(rng);
      const double azimuth = -0.3 + (c + fa - 0.3) * step, zenith = 1.2 + (row + fz - 0.3) * step;
      Pt p{};
      p.intensity = static_cast<float>(std::round(unit(rng) * 1e4) / 1e4);
      p.r = static_cast<std::uint8_t>(rng());
      p.g = static_cast<std::uint8_t>(rng());
      p.b = static_cast<std::uint8_t>(rng());
      const double r = range(rng);
      cloud.points.push_back(at(azimuth, zenith, r, p));
      directions.push_back({azimuth, zenith, r});
    }
  cloud.expected = cloud.points;
  for (int i = 0; i < duplicates; ++i) {
    const std::size_t of = (static_cast<std::size_t>(i) * 37) % directions.size();
    const auto& d = directions[of];
    Pt far = cloud.points[of];
    far.intensity = 0.125f;
    cloud.points.push_back(at(d[0], d[1], d[2] * 1.5, far));
    ++cloud.collisions;
    if (i % 50 == 0) {  // a nearer one after it: it replaces the original
      const Pt near = at(d[0], d[1], d[2] * 0.5, far);
      cloud.points.push_back(near);
      cloud.expected[of] = near;
      ++cloud.collisions;
    }
  }
  return cloud;
}

void WriteXyz(const std::string& path, const std::vector<Pt>& points, char delimiter) {
  std::ofstream out(path, std::ios::binary);
  out << "x" << delimiter << "y" << delimiter << "z" << delimiter << "intensity" << delimiter << "r"
      << delimiter << "g" << delimiter << "b\n";
  char line[200];
  for (const Pt& p : points) {
    std::snprintf(line, sizeof line, "%.6f%c%.6f%c%.6f%c%.4f%c%d%c%d%c%d\n", p.x, delimiter, p.y,
                  delimiter, p.z, delimiter, p.intensity, delimiter, p.r, delimiter, p.g, delimiter,
                  p.b);
    out << line;
  }
}

void WritePly(const std::string& path, const std::vector<Pt>& points, bool big) {
  std::ofstream out(path, std::ios::binary);
  out << "ply\nformat " << (big ? "binary_big_endian" : "binary_little_endian")
      << " 1.0\nelement vertex " << points.size()
      << "\nproperty double x\nproperty double y\nproperty double z\nproperty float "
         "scalar_intensity\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
         "end_header\n";
  auto put = [&](auto value) {
    char bytes[sizeof value];
    std::memcpy(bytes, &value, sizeof value);
    if (big) std::reverse(bytes, bytes + sizeof value);
    out.write(bytes, sizeof value);
  };
  for (const Pt& p : points) {
    put(p.x);
    put(p.y);
    put(p.z);
    put(p.intensity);
    put(p.r);
    put(p.g);
    put(p.b);
  }
}

void WritePcdBinary(const std::string& path, const std::vector<Pt>& points,
                    const std::array<double, 3>& viewpoint) {
  std::ofstream out(path, std::ios::binary);
  out << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z intensity rgb\nSIZE 8 8 8 4 4\nTYPE F F F F U\n"
         "COUNT 1 1 1 1 1\nWIDTH "
      << points.size() << "\nHEIGHT 1\nVIEWPOINT " << viewpoint[0] << " " << viewpoint[1] << " "
      << viewpoint[2] << " 1 0 0 0\nPOINTS " << points.size() << "\nDATA binary\n";
  for (const Pt& p : points) {
    out.write(reinterpret_cast<const char*>(&p.x), 24);
    out.write(reinterpret_cast<const char*>(&p.intensity), 4);
    const std::uint32_t rgb = (std::uint32_t{p.r} << 16) | (std::uint32_t{p.g} << 8) | p.b;
    out.write(reinterpret_cast<const char*>(&rgb), 4);
  }
}

IngestOptions Options(const std::string& archive, std::vector<std::string> files) {
  IngestOptions options;
  options.archive = archive;
  options.files = std::move(files);
  options.tile_size = 16;
  options.progress = ProgressMode::kNone;
  options.memory_bytes = 64u << 20;
  options.resolution_degrees = 1.0;
  return options;
}

std::vector<ScanInfo> Scans(const std::string& archive) {
  auto store = std::move(OpenArchive(archive, {.read_only = true}).value());
  auto snapshot = std::move(store->Snapshot().value());
  return std::move(ReadScans(snapshot).value());
}

using Row = std::array<double, 4>;

// x y z intensity of the next line of an XYZ export (a coloured scan's r g b follow).
bool ReadRow(std::istream& in, Row& p) {
  for (std::string line; std::getline(in, line);) {
    std::istringstream fields(line);
    if (fields >> p[0] >> p[1] >> p[2] >> p[3]) return true;
  }
  return false;
}

std::vector<Row> Exported(const std::string& archive, const ScanInfo& scan, const TempDir& dir) {
  auto store = std::move(OpenArchive(archive, {.read_only = true}).value());
  const std::string path = dir.Sub("out.xyz");
  auto written =
      ExportPoints(*store, scan, {PointFileFormat::kXyz, CoordinateFrame::kWorld, path}, nullptr);
  EXPECT_TRUE(written.ok()) << written.status().ToString();
  std::ifstream in(path);
  std::vector<Row> rows;
  for (Row p; ReadRow(in, p);)
    rows.push_back(p);
  std::sort(rows.begin(), rows.end());
  return rows;
}

// Every expected point has its own exported point within the quantum (matched nearest first;
// sorting would not do: rounding may swap points whose coordinates nearly agree).
void ExpectSamePoints(const std::vector<Row>& exported, const std::vector<Pt>& expected,
                      const std::string& what) {
  ASSERT_EQ(exported.size(), expected.size()) << what;
  std::vector<bool> used(exported.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const Pt& p = expected[i];
    std::size_t best = 0;
    double best_d = 1e300;
    for (std::size_t j = 0; j < exported.size(); ++j) {
      const double d = std::max({std::abs(exported[j][0] - p.x), std::abs(exported[j][1] - p.y),
                                 std::abs(exported[j][2] - p.z)});
      if (d < best_d) {
        best_d = d;
        best = j;
      }
    }
    ASSERT_LE(best_d, 0.5e-4 + 1e-5) << what << " point " << i;
    ASSERT_FALSE(used[best]) << what << " point " << i << " matched twice";
    used[best] = true;
    EXPECT_NEAR(exported[best][3], p.intensity, 2e-5) << what << " point " << i;
  }
}

// Each cell's first point — what the lattice algorithms see — is the nearest of its points, and
// the cell's other points follow it farther away.
void ExpectLatticePoints(const std::string& archive, const ScanInfo& scan,
                         const std::vector<Pt>& nearest, const std::string& what) {
  auto store = std::move(OpenArchive(archive, {.read_only = true}).value());
  auto reader = std::move(ScanReader::Open(*store, scan, {}).value());
  std::vector<Pt> first;
  const TileGrid& grid = reader->grid();
  for (std::uint16_t r = 0; r < grid.tile_rows(); ++r)
    for (std::uint16_t c = 0; c < grid.tile_cols(); ++c) {
      auto points = std::move(reader->ReadPoints({r, c}).value());
      if (!points) continue;
      const DecodedPoints decoded(std::move(*points));
      const PointTile& tile = decoded.tile();
      for (std::size_t i = 0; i < tile.size(); ++i) {
        const auto p = tile.Position(i);
        if (decoded.IsLatticePoint(i)) {
          Pt pt{};
          const auto& m = scan.pose;
          pt.x = m[0] * p[0] + m[1] * p[1] + m[2] * p[2] + m[3];
          pt.y = m[4] * p[0] + m[5] * p[1] + m[6] * p[2] + m[7];
          pt.z = m[8] * p[0] + m[9] * p[1] + m[10] * p[2] + m[11];
          first.push_back(pt);
          continue;
        }
        const auto q = tile.Position(i - 1);
        EXPECT_GE(p[0] * p[0] + p[1] * p[1] + p[2] * p[2], q[0] * q[0] + q[1] * q[1] + q[2] * q[2])
            << what << ": a stacked point nearer than the one before it";
      }
    }
  ASSERT_EQ(first.size(), nearest.size()) << what;
  std::vector<Row> rows;
  for (const Pt& p : first)
    rows.push_back({p.x, p.y, p.z, 0});
  // Positions only (intensities are checked by the export).
  std::vector<Pt> expected = nearest;
  for (Pt& p : expected)
    p.intensity = 0;
  ExpectSamePoints(rows, expected, what + " (lattice points)");
}

using Dump = testing::ArchiveEntries;
Dump DumpDb(const std::string& archive, Db db) {
  return testing::DumpDatabase(archive, db);
}

TEST(DetectFormat, RecognisesEachFormatByContent) {
  EXPECT_EQ(DetectFormat("ply\nformat ascii 1.0\n", "f").value(), InputFormat::kPly);
  EXPECT_EQ(DetectFormat("ply\r\nformat ascii 1.0\r\n", "f").value(), InputFormat::kPly);
  EXPECT_EQ(DetectFormat("# .PCD v0.7\nVERSION 0.7\n", "f").value(), InputFormat::kPcd);
  EXPECT_EQ(DetectFormat("VERSION .7\nFIELDS x y z\n", "f").value(), InputFormat::kPcd);
  EXPECT_EQ(DetectFormat("10\n20\n0 0 0\n", "f").value(), InputFormat::kPtx);
  EXPECT_EQ(DetectFormat(std::string("ASTM-E57\x01\0\0\0\0\0\0\0", 16), "f").value(),
            InputFormat::kE57);
  EXPECT_EQ(DetectFormat("1.5 2 3\n", "f").value(), InputFormat::kXyz);
  EXPECT_EQ(DetectFormat("x;y;z\n1;2;3\n", "f").value(), InputFormat::kXyz);
  EXPECT_EQ(DetectFormat("# made by hand\n1,2,3,4\n", "f").value(), InputFormat::kXyz);
  EXPECT_EQ(DetectFormat("hello world\nthis is text\n", "f").status().code(),
            StatusCode::kUnsupported);
  EXPECT_EQ(DetectFormat("\n \n", "f").status().code(), StatusCode::kBadInput);
}

TEST(UnstructuredIngest, EveryFormatKeepsEveryPointAndItsCountsReconcile) {
  TempDir dir;
  const std::array<double, 3> origin = {10.0, -20.0, 1.5};
  const Cloud cloud = MakeCloud(origin, 120);
  WriteXyz(dir.Sub("comma.csv"), cloud.points, ',');
  WriteXyz(dir.Sub("tab.txt"), cloud.points, '\t');
  WriteXyz(dir.Sub("space.xyz"), cloud.points, ' ');
  WritePly(dir.Sub("le.ply"), cloud.points, false);
  WritePly(dir.Sub("be.ply"), cloud.points, true);
  WritePcdBinary(dir.Sub("view.pcd"), cloud.points, origin);  // origin from VIEWPOINT
  for (const std::string name :
       {"comma.csv", "tab.txt", "space.xyz", "le.ply", "be.ply", "view.pcd"}) {
    const std::string archive = dir.Sub("a-" + name);
    IngestOptions options = Options(archive, {dir.Sub(name)});
    if (!name.ends_with(".pcd")) options.origin = origin;
    auto report = Ingest(options, nullptr);
    ASSERT_TRUE(report.ok()) << name << ": " << report.status().ToString();
    const auto scans = Scans(archive);
    ASSERT_EQ(scans.size(), 1u);
    const ScanInfo& scan = scans[0];
    EXPECT_EQ(scan.name, std::filesystem::path(name).stem().string() + "-0");
    EXPECT_FALSE(scan.structured);
    EXPECT_TRUE(scan.has_colour);
    EXPECT_EQ(scan.columns, 40u) << name;
    EXPECT_EQ(scan.rows, 30u) << name;
    // Every record is a point and every point is stored: 1200 lattice points, the rest stacked.
    EXPECT_EQ(scan.stats.records, cloud.points.size()) << name;
    EXPECT_TRUE(scan.stats.invalid.empty()) << name;
    EXPECT_EQ(scan.stats.points, cloud.points.size()) << name;
    EXPECT_EQ(scan.stats.no_return, 0u) << name;
    EXPECT_EQ(scan.stats.stacked, cloud.collisions) << name;
    EXPECT_NEAR(scan.pose[3], origin[0], 1e-12);
    EXPECT_NEAR(scan.azimuth_step, kPi / 180, 1e-12);
    EXPECT_NEAR(scan.azimuth_start, -0.3 + 0.5 * kPi / 180, 1e-4);
    ExpectSamePoints(Exported(archive, scan, dir), cloud.points, name);
    ExpectLatticePoints(archive, scan, cloud.expected, name);
    auto store = std::move(OpenArchive(archive, {.read_only = true}).value());
    const auto verified = VerifyArchive(*store);
    ASSERT_TRUE(verified.ok());
    EXPECT_TRUE(verified->ok());
  }
}

TEST(UnstructuredIngest, SpillingGroupsUnderASmallBudgetGivesTheSameTiles) {
  TempDir dir;
  const std::array<double, 3> origin = {0, 0, 0};
  const Cloud cloud = MakeCloud(origin, 300);
  WritePly(dir.Sub("c.ply"), cloud.points, false);
  IngestOptions roomy = Options(dir.Sub("roomy"), {dir.Sub("c.ply")});
  ASSERT_TRUE(Ingest(roomy, nullptr).ok());
  // A band of 16 columns x 30 rows is 15 KB of cells and, at most, 24 KB of stacked points (its
  // share of the 1506 points, 48 bytes each): a 128 KB budget gives the grid 48 KB, one band a
  // group, so the 40 columns go through three spill files.
  IngestOptions tight = Options(dir.Sub("tight"), {dir.Sub("c.ply")});
  tight.memory_bytes = 128u << 10;
  auto report = Ingest(tight, nullptr);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  EXPECT_EQ(DumpDb(dir.Sub("tight"), Db::kTiles), DumpDb(dir.Sub("roomy"), Db::kTiles));
  EXPECT_EQ(Scans(dir.Sub("tight"))[0].stats.stacked, cloud.collisions);
  EXPECT_FALSE(std::filesystem::exists(dir.Sub("tight") + "/ingest-spill"));
}

// The binned path runs its passes on several threads (per-thread extents, concurrent offers
// into the grid, bands encoded in parallel): the archive must not depend on how many threads,
// how large the chunks (the budget sets them) or whether the grid is spilled.
TEST(UnstructuredIngest, BinnedArchiveIsByteIdenticalAtAnyThreadCountChunkSizeAndBudget) {
  TempDir dir;
  // 60 000 points over a partial sphere (several 256 KB chunks), with a fitted resolution, and
  // farther, nearer and equally far duplicates (ties broken by the points' data).
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> azimuth(-1.2, 2.2), zenith(0.6, 2.3), range(1.0, 25.0),
      unit(0.0, 1.0);
  std::vector<Pt> points;
  for (int i = 0; i < 60000; ++i) {
    const double t = azimuth(rng), p = zenith(rng), r = range(rng);
    Pt pt{};
    pt.x = std::round(r * std::cos(t) * std::sin(p) * 1e6) / 1e6;
    pt.y = std::round(r * std::sin(t) * std::sin(p) * 1e6) / 1e6;
    pt.z = std::round(r * std::cos(p) * 1e6) / 1e6;
    pt.intensity = static_cast<float>(unit(rng));
    pt.r = static_cast<std::uint8_t>(rng());
    points.push_back(pt);
    if (i % 9 == 0) {
      Pt same = pt;  // the same place, another intensity: a tie
      same.intensity = static_cast<float>(unit(rng));
      points.push_back(same);
    }
    if (i % 13 == 0) {
      Pt far = pt;
      far.x *= 1.5;
      far.y *= 1.5;
      far.z *= 1.5;
      points.push_back(far);
    }
  }
  WritePly(dir.Sub("c.ply"), points, false);
  struct Run {
    unsigned threads;
    std::uint64_t memory;
  };
  // 256 MB: one 4 MB chunk, the grid in memory; 16 MB: 256 KB chunks; 2 MB: spilled groups.
  const Run runs[] = {
      {1, 256u << 20}, {2, 256u << 20}, {3, 16u << 20}, {1, 2u << 20}, {2, 2u << 20}};
  Dump tiles, meta;
  for (const Run& run : runs) {
    const std::string archive =
        dir.Sub("a" + std::to_string(run.threads) + "-" + std::to_string(run.memory));
    IngestOptions options = Options(archive, {dir.Sub("c.ply")});
    options.resolution_degrees = 0;
    options.origin = std::array<double, 3>{0, 0, 0};
    options.threads = run.threads;
    options.memory_bytes = run.memory;
    auto report = Ingest(options, nullptr);
    ASSERT_TRUE(report.ok()) << report.status().ToString();
    const ScanInfo scan = Scans(archive)[0];
    EXPECT_EQ(scan.stats.points, points.size());
    EXPECT_GT(scan.stats.stacked, 60000u / 9);
    if (tiles.empty()) {
      tiles = DumpDb(archive, Db::kTiles);
      meta = DumpDb(archive, Db::kMeta);
      EXPECT_GT(tiles.size(), 4u);
      continue;
    }
    EXPECT_EQ(DumpDb(archive, Db::kTiles), tiles) << run.threads << " " << run.memory;
    EXPECT_EQ(DumpDb(archive, Db::kMeta), meta) << run.threads << " " << run.memory;
  }
}

TEST(UnstructuredIngest, FittedResolutionHoldsAboutOneCellPerPoint) {
  TempDir dir;
  const Cloud cloud = MakeCloud({0, 0, 0}, 0);
  WriteXyz(dir.Sub("c.xyz"), cloud.points, ' ');
  IngestOptions options = Options(dir.Sub("a"), {dir.Sub("c.xyz")});
  options.resolution_degrees = 0;
  ASSERT_TRUE(Ingest(options, nullptr).ok());
  const ScanInfo scan = Scans(dir.Sub("a"))[0];
  const double cells = double{1} * scan.columns * scan.rows;
  EXPECT_GT(cells, 0.7 * 1200);
  EXPECT_LT(cells, 1.5 * 1200);
  EXPECT_EQ(scan.stats.points, 1200u);
  EXPECT_EQ(scan.stats.points - scan.stats.stacked + scan.stats.no_return,
            scan.columns * scan.rows);
}

TEST(UnstructuredIngest, OrganizedPcdKeepsItsLatticeRowByRow) {
  TempDir dir;
  // 37 columns x 21 rows, bands of 16 rows with a shorter last band; every 7th point NaN.
  const std::uint32_t width = 37, height = 21;
  std::string text =
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\n"
      "WIDTH 37\nHEIGHT 21\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 777\nDATA ascii\n";
  std::vector<std::array<double, 3>> expected;  // in grid order, column by column
  std::vector<std::array<double, 3>> by_cell(width * height);
  std::vector<bool> valid(width * height);
  for (std::uint32_t row = 0; row < height; ++row)
    for (std::uint32_t column = 0; column < width; ++column) {
      const std::uint32_t i = row * width + column;
      valid[i] = i % 7 != 3;
      by_cell[i] = {0.01 * column, 1.0 + 0.02 * row, 2.0 + 0.001 * i};
      char line[160];
      if (valid[i])
        std::snprintf(line, sizeof line, "%.4f %.4f %.4f %.9g\n", by_cell[i][0], by_cell[i][1],
                      by_cell[i][2], std::bit_cast<float>(0x00102030u));
      else
        std::snprintf(line, sizeof line, "nan nan nan 0\n");
      text += line;
    }
  for (std::uint32_t column = 0; column < width; ++column)
    for (std::uint32_t row = 0; row < height; ++row)
      if (valid[row * width + column]) expected.push_back(by_cell[row * width + column]);
  std::ofstream(dir.Sub("o.pcd"), std::ios::binary) << text;
  auto report = Ingest(Options(dir.Sub("a"), {dir.Sub("o.pcd")}), nullptr);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  const ScanInfo scan = Scans(dir.Sub("a"))[0];
  EXPECT_TRUE(scan.structured);
  EXPECT_EQ(scan.columns, width);
  EXPECT_EQ(scan.rows, height);
  EXPECT_EQ(scan.stats.points, expected.size());
  EXPECT_EQ(scan.stats.no_return, width * height - expected.size());
  EXPECT_EQ(scan.stats.stacked, 0u);
  // Export walks the grid column by column: the order itself shows cell = (PCD column, row).
  auto store = std::move(OpenArchive(dir.Sub("a"), {.read_only = true}).value());
  const std::string out = dir.Sub("o.xyz");
  ASSERT_TRUE(
      ExportPoints(*store, scan, {PointFileFormat::kXyz, CoordinateFrame::kScanner, out}, nullptr)
          .ok());
  std::ifstream in(out);
  Row p;
  std::size_t n = 0;
  while (ReadRow(in, p)) {
    ASSERT_LT(n, expected.size());
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(p[k], expected[n][k], 1e-4) << n;
    ++n;
  }
  EXPECT_EQ(n, expected.size());
}

TEST(UnstructuredIngest, InterruptedIngestRestartsToTheSameArchive) {
  TempDir dir;
  const Cloud cloud = MakeCloud({0, 0, 0}, 40);
  WritePly(dir.Sub("first.ply"), cloud.points, false);
  WriteXyz(dir.Sub("second.xyz"), cloud.points, ' ');
  const std::vector<std::string> files = {dir.Sub("first.ply"), dir.Sub("second.xyz")};
  ASSERT_TRUE(Ingest(Options(dir.Sub("reference"), files), nullptr).ok());

  // Cancelled before anything: a rerun does the whole work.
  std::atomic<bool> cancel{true};
  auto cancelled = Ingest(Options(dir.Sub("a"), files), &cancel);
  ASSERT_EQ(cancelled.status().code(), StatusCode::kCancelled);
  // Killed in the middle of the second file: its first bands are committed, its scan record is
  // not, and the ledger says the scan is in progress. Recreate that state from a finished one.
  ASSERT_TRUE(Ingest(Options(dir.Sub("a"), {files[0]}), nullptr).ok());
  ASSERT_TRUE(Ingest(Options(dir.Sub("a"), files), nullptr).ok());
  {
    auto store = std::move(OpenArchive(dir.Sub("a"), {}).value());
    const auto scans = Scans(dir.Sub("a"));
    ASSERT_EQ(scans.size(), 2u);
    WriteBatch batch;
    DeleteScanRecord(batch, scans[1].id);
    auto snapshot = std::move(store->Snapshot().value());
    const std::string key = LedgerKey(std::filesystem::absolute(files[1]).lexically_normal());
    auto blob = snapshot.Get(Db::kLedger, key);
    ASSERT_TRUE(blob.ok() && *blob);
    SourceProgress progress = std::move(DecodeSourceProgress(**blob).value());
    progress.done = false;
    progress.in_scan = true;
    progress.scans.clear();
    batch.Put(Db::kLedger, key, EncodeSourceProgress(progress));
    ASSERT_TRUE(store->Apply(batch).ok());
  }
  ASSERT_EQ(Scans(dir.Sub("a")).size(), 1u);  // the partial scan is invisible
  auto resumed = Ingest(Options(dir.Sub("a"), files), nullptr);
  ASSERT_TRUE(resumed.ok()) << resumed.status().ToString();
  EXPECT_TRUE(resumed->files[0].skipped);
  EXPECT_TRUE(resumed->files[1].resumed);
  EXPECT_EQ(DumpDb(dir.Sub("a"), Db::kTiles), DumpDb(dir.Sub("reference"), Db::kTiles));
  EXPECT_EQ(DumpDb(dir.Sub("a"), Db::kMeta), DumpDb(dir.Sub("reference"), Db::kMeta));
}

TEST(UnstructuredIngest, BadInputLeavesEarlierScansAndNoPartialScan) {
  TempDir dir;
  const Cloud cloud = MakeCloud({0, 0, 0}, 0);
  WriteXyz(dir.Sub("good.xyz"), cloud.points, ' ');
  ASSERT_TRUE(Ingest(Options(dir.Sub("a"), {dir.Sub("good.xyz")}), nullptr).ok());
  const auto tiles_before = DumpDb(dir.Sub("a"), Db::kTiles);
  WritePly(dir.Sub("ply.tmp"), cloud.points, false);
  std::string ply;
  {
    std::ifstream in(dir.Sub("ply.tmp"), std::ios::binary);
    ply.assign(std::istreambuf_iterator<char>(in), {});
  }
  std::string xyz;
  {
    std::ifstream in(dir.Sub("good.xyz"), std::ios::binary);
    xyz.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::size_t late = xyz.find('\n', xyz.size() * 9 / 10) + 1;
  struct Case {
    std::string name, text, expected;
  };
  const Case cases[] = {
      {"truncated.ply", ply.substr(0, ply.size() - 100),
       "truncated.ply: line 3: the header declares 1200 'vertex' elements"},
      {"huge.ply",
       "ply\nformat binary_little_endian 1.0\nelement vertex 10000000000\nproperty float x\n"
       "property float y\nproperty float z\nend_header\n\x01\x02",
       "huge.ply: line 3: the header declares 10000000000"},
      {"header.ply", "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nend_header\n",
       "header.ply: line 3"},
      {"token.xyz", xyz.substr(0, late) + "1 2 three 0.5 1 2 3\n" + xyz.substr(late),
       "token.xyz: line " +
           std::to_string(
               std::count(xyz.begin(), xyz.begin() + static_cast<std::ptrdiff_t>(late), '\n') + 1) +
           ": 'three'"},
      {"nan.xyz", xyz.substr(0, late) + "1 2 nan 0.5 1 2 3\n", "nan.xyz: line"},
      {"count.pcd",
       "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 5\nHEIGHT 1\n"
       "POINTS 5\nDATA ascii\n1 2 3\n4 5 6\n",
       "count.pcd: line 12: file ends after 2 of the 5 points"},
      {"garbage.pcd",
       "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1000\nHEIGHT 1\nDATA "
       "binary_compressed\n" +
           std::string(300, '\x7f'),
       "garbage.pcd: byte"},
      {"names.csv", "a,b,c\n1,2,3\n", "names.csv: line 1"},
  };
  for (const Case& c : cases) {
    const std::string path = dir.Sub(c.name);
    std::ofstream(path, std::ios::binary) << c.text;
    auto report = Ingest(Options(dir.Sub("a"), {path}), nullptr);
    ASSERT_FALSE(report.ok()) << c.name;
    EXPECT_EQ(report.status().code(), StatusCode::kBadInput) << report.status().ToString();
    EXPECT_NE(report.status().message().find(c.expected), std::string::npos)
        << c.name << ": " << report.status().message();
    EXPECT_EQ(Scans(dir.Sub("a")).size(), 1u) << c.name;
    EXPECT_EQ(DumpDb(dir.Sub("a"), Db::kTiles), tiles_before) << c.name << ": tiles left behind";
  }
}

TEST(UnstructuredIngest, RealPcdAndPlyRangeScansIngestWithTheirDeclaredCounts) {
  if (!std::filesystem::exists(kReal + "/pcd") || !std::filesystem::exists(kReal + "/ply-range"))
    GTEST_SKIP() << kReal << "/pcd or /ply-range is absent";
  TempDir dir;
  IngestOptions options =
      Options(dir.Sub("a"),
              {kReal + "/pcd/room_scan1.pcd", kReal + "/pcd/table_scene_mug_stereo_textured.pcd",
               kReal + "/ply-range/bun000.ply", kReal + "/ply-range/bun045.ply"});
  options.resolution_degrees = 0;
  auto report = Ingest(options, nullptr);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  const auto scans = Scans(dir.Sub("a"));
  ASSERT_EQ(scans.size(), 4u);
  // Every point is stored or counted as a collision (these clouds have no NaN points).
  EXPECT_EQ(scans[0].name, "room_scan1-0");
  EXPECT_EQ(scans[0].stats.points, 112586u);
  EXPECT_FALSE(scans[0].structured);
  // room_scan1.pcd stores each of its 56 k points twice: the grid has about one cell per distinct
  // point (a grid fitted to the written count was twice as fine, half its cells holes).
  const double cells = static_cast<double>(scans[0].columns) * scans[0].rows;
  EXPECT_LT(cells, 0.6 * 112586);
  EXPECT_GT(cells, 0.4 * 112586);
  // Its profile scanner's rows stand at 0.972° of zenith (its sweeps at uneven azimuths): the
  // grid keeps that step, so few cells are holes (square cells of the density's side left whole
  // columns empty, 13 % of the cells).
  EXPECT_NEAR(scans[0].zenith_step * 180 / std::numbers::pi, 0.972, 0.002);
  EXPECT_LT(static_cast<double>(scans[0].stats.no_return), 0.08 * cells);
  EXPECT_EQ(scans[1].columns, 640u);
  EXPECT_EQ(scans[1].rows, 480u);
  EXPECT_TRUE(scans[1].structured);
  EXPECT_TRUE(scans[1].has_colour);
  EXPECT_EQ(scans[1].stats.points + scans[1].stats.no_return, 640u * 480u);
  EXPECT_GT(scans[1].stats.no_return, 0u);  // NaN cells
  EXPECT_EQ(scans[2].stats.points, 40256u);
  EXPECT_GT(scans[3].stats.points, 10000u);
  auto store = std::move(OpenArchive(dir.Sub("a"), {.read_only = true}).value());
  const auto verified = VerifyArchive(*store);
  ASSERT_TRUE(verified.ok());
  EXPECT_TRUE(verified->ok());
}

}  // namespace
}  // namespace asbuilt

namespace asbuilt {
namespace {

TEST(UnstructuredIngest, ACloudFarFromTheOriginIsBinnedAroundItsCentreAndKeepsEveryPoint) {
  // World coordinates (a projected survey): seen from 0,0,0 the cloud would be one direction.
  TempDir dir;
  const std::array<double, 3> site = {512345.0, 4012345.0, 120.0};
  const Cloud cloud = MakeCloud(site, 60);
  WriteXyz(dir.Sub("world.xyz"), cloud.points, ' ');
  IngestOptions options = Options(dir.Sub("a"), {dir.Sub("world.xyz")});
  options.resolution_degrees = 0;
  auto report = Ingest(options, nullptr);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  const ScanInfo scan = Scans(dir.Sub("a"))[0];
  EXPECT_EQ(scan.stats.records, cloud.points.size());
  EXPECT_EQ(scan.stats.points, cloud.points.size());
  // Binned around the box centre, which lies within the cloud's few metres of the site.
  EXPECT_NEAR(scan.pose[3], site[0], 10);
  EXPECT_NEAR(scan.pose[7], site[1], 10);
  EXPECT_GT(scan.columns * scan.rows, 100u);  // many cells, not a sliver
  bool noted = false;
  for (const std::string& note : report->files[0].notes)
    noted = noted || note.find("bounding box") != std::string::npos;
  EXPECT_TRUE(noted);
  ExpectSamePoints(Exported(dir.Sub("a"), scan, dir), cloud.points, "world.xyz");
}

}  // namespace
}  // namespace asbuilt
