// E57 through the ingest driver: the real files (counts, poses, fields), structured scans that
// keep their lattice whatever the order of their points and the memory budget, several scans per
// file, images, resume of an interrupted multi-scan ingest, corrupt files refused with their page.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <set>

#include "engine/archive/archive_verify.hpp"
#include "engine/ingest/formats/e57_reader.hpp"
#include "engine/ingest/ingest.hpp"
#include "engine/ingest/pipeline/ingest_ledger.hpp"
#include "storage/point_tile.hpp"
#include "tests/support/archive_dump.hpp"
#include "tests/support/e57_writer.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::E57TestPoint;
using testing::E57TestScan;
using testing::TempDir;
const std::string kE57 = std::string(ASBUILT_SHARED_DATA_DIR) + "/real/e57";
constexpr double kPi = std::numbers::pi;

IngestOptions Options(const std::string& archive, std::vector<std::string> files,
                      std::uint64_t memory = 64u << 20) {
  IngestOptions options;
  options.archive = archive;
  options.files = std::move(files);
  options.tile_size = 16;
  options.progress = ProgressMode::kNone;
  options.memory_bytes = memory;
  return options;
}

std::vector<ScanInfo> Scans(const std::string& archive) {
  auto store = std::move(OpenArchive(archive, {.read_only = true}).value());
  auto snapshot = std::move(store->Snapshot().value());
  return std::move(ReadScans(snapshot).value());
}

using Dump = testing::ArchiveEntries;
Dump DumpDb(const std::string& archive, Db db) {
  return testing::DumpDatabase(archive, db);
}

// Every stored point of a scan by grid cell (column, row): scanner-frame position, intensity.
struct Stored {
  std::array<double, 3> xyz;
  std::uint16_t intensity;
  std::array<std::uint8_t, 3> rgb;
};
std::map<std::pair<std::uint32_t, std::uint32_t>, Stored> Cells(const std::string& archive,
                                                                const ScanInfo& scan) {
  auto store = std::move(OpenArchive(archive, {.read_only = true}).value());
  auto snapshot = std::move(store->Snapshot().value());
  std::map<std::pair<std::uint32_t, std::uint32_t>, Stored> cells;
  const std::uint8_t prefix[4] = {
      static_cast<std::uint8_t>(scan.id >> 24), static_cast<std::uint8_t>(scan.id >> 16),
      static_cast<std::uint8_t>(scan.id >> 8), static_cast<std::uint8_t>(scan.id)};
  EXPECT_TRUE(
      snapshot
          .ForEach(
              Db::kTiles, prefix,
              [&](auto, auto value) {
                auto tile = DecodePointTile(value);
                if (!tile.ok()) return tile.status();
                const TileKey& key = tile->header.key;
                for (std::size_t i = 0; i < tile->size(); ++i) {
                  const std::uint32_t c = tile->cells[i] % tile->header.width,
                                      r = tile->cells[i] / tile->header.width;
                  Stored s{tile->Position(i), tile->intensity[i], {0, 0, 0}};
                  if (!tile->rgb.empty())
                    s.rgb = {tile->rgb[3 * i], tile->rgb[3 * i + 1], tile->rgb[3 * i + 2]};
                  cells[{key.tile_col * scan.tile_size + c, key.tile_row * scan.tile_size + r}] = s;
                }
                return Status::Ok();
              })
          .ok());
  return cells;
}

// A structured scan of `columns` × `rows`: cell (c, r) looks at azimuth 0.9° per column from
// -30°, elevation 60° − 1.1° per row, at a range that varies smoothly; every 11th cell is no
// return. `order` lists the cells in file order (column-major, row-major or shuffled).
struct Lattice {
  std::uint32_t columns = 70, rows = 45;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> order;
  E57TestPoint At(std::uint32_t c, std::uint32_t r) const {
    E57TestPoint p;
    const double azimuth = (-30 + 0.9 * c) * kPi / 180, elevation = (60 - 1.1 * r) * kPi / 180;
    const double range = 3 + std::sin(0.1 * c) + 0.5 * std::cos(0.2 * r);
    p.a = range * std::cos(elevation) * std::cos(azimuth);
    p.b = range * std::cos(elevation) * std::sin(azimuth);
    p.c = range * std::sin(elevation);
    p.intensity = (7 * c + 13 * r) % 4096;
    p.rgb = {static_cast<std::uint16_t>(c * 3 % 256), static_cast<std::uint16_t>(r * 5 % 256), 77};
    p.row = r;
    p.column = c;
    p.invalid = (c * rows + r) % 11 == 0 ? 2 : 0;
    return p;
  }
  bool Returned(std::uint32_t c, std::uint32_t r) const { return (c * rows + r) % 11 != 0; }
};

Lattice MakeLattice(const std::string& order) {
  Lattice lattice;
  for (std::uint32_t c = 0; c < lattice.columns; ++c)
    for (std::uint32_t r = 0; r < lattice.rows; ++r)
      lattice.order.push_back({c, r});
  if (order == "row-major")
    std::stable_sort(lattice.order.begin(), lattice.order.end(),
                     [](auto a, auto b) { return a.second < b.second; });
  if (order == "shuffled")
    std::shuffle(lattice.order.begin(), lattice.order.end(), std::mt19937(3));
  return lattice;
}

E57TestScan StructuredScan(const Lattice& lattice) {
  E57TestScan scan;
  scan.name = "structured";
  scan.rows = lattice.rows;
  scan.columns = lattice.columns;
  scan.invalid_state = true;
  scan.colour = true;
  scan.coordinates = testing::E57Coordinates::kScaledInteger;
  scan.records = lattice.order.size();
  scan.packet_records = 333;  // packets end mid-byte of the 1- to 21-bit streams
  scan.point = [lattice](std::uint64_t i) {
    const auto [c, r] = lattice.order[static_cast<std::size_t>(i)];
    return lattice.At(c, r);
  };
  return scan;
}

TEST(E57Ingest, RealFilesIngestWithTheirCountsPosesAndFields) {
  if (!std::filesystem::exists(kE57)) GTEST_SKIP() << kE57 << " is absent";
  TempDir dir;
  std::vector<std::string> files;
  for (const char* name :
       {"A_B.e57", "ColourRepresentation.e57", "bunnyDouble.e57", "bunnyInt32.e57",
        "testWithNormals.e57", "translationWithoutRotation.e57"})
    files.push_back(kE57 + "/" + name);
  auto report = Ingest(Options(dir.Sub("a"), files), nullptr);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  ASSERT_EQ(report->files.size(), 6u);
  EXPECT_EQ(report->files[0].scans.size(), 2u);  // the two-scan file gives two scans
  const auto scans = Scans(dir.Sub("a"));
  ASSERT_EQ(scans.size(), 7u);
  // Records each file declares (recordCount), all of them valid: stored + collisions (binned
  // unstructured clouds keep the nearest point per cell); translationWithoutRotation's point
  // (0, 0, 0) lies at its scanner's origin, has no direction and is dropped (the report says so).
  const std::uint64_t records[7] = {2, 4, 153, 30571, 30571, 2, 4 - 1};
  const char* names[7] = {"A_B-0",
                          "A_B-1",
                          "ColourRepresentation-0",
                          "bunnyDouble-0",
                          "bunnyInt32-0",
                          "testWithNormals-0",
                          "translationWithoutRotation-0"};
  const char* source_names[7] = {
      "B2 - Cloud", "A4 - Cloud", "", "bunny", "bunny", "dummyWithNormals - Cloud", "Scan 0"};
  for (std::size_t i = 0; i < 7; ++i) {
    EXPECT_EQ(scans[i].name, names[i]);
    EXPECT_EQ(scans[i].source_name, source_names[i]);
    EXPECT_FALSE(scans[i].structured) << names[i];
    EXPECT_EQ(scans[i].stats.points, records[i]) << names[i];
    EXPECT_GT(scans[i].stats.points, 0u);
  }
  bool dropped_said = false;
  for (const std::string& note : report->files[5].notes)
    dropped_said =
        dropped_said || note.find("1 point at the scanner's origin") != std::string::npos;
  EXPECT_TRUE(dropped_said);
  EXPECT_TRUE(scans[0].has_colour);
  EXPECT_TRUE(scans[2].has_colour);
  EXPECT_FALSE(scans[3].has_colour);
  // The same bunny from doubles and from 32-bit scaled integers (1 µm) gives the same cells.
  EXPECT_EQ(scans[3].stats.points, scans[4].stats.points);
  for (int k = 0; k < 6; ++k)
    EXPECT_NEAR(scans[3].stats.bbox_world[k], scans[4].stats.bbox_world[k], 1e-4);
  // What is stored lies inside the bunny's declared cartesianBounds (within the quantum).
  const double bunny[6] = {-0.094689, 0.040011, -0.061873, 0.061009, 0.187321, 0.058799};
  for (int k = 0; k < 3; ++k) {
    EXPECT_GE(scans[3].stats.bbox_world[k], bunny[k] - 0.6e-4) << k;
    EXPECT_LE(scans[3].stats.bbox_world[k + 3], bunny[k + 3] + 0.6e-4) << k;
  }
  // translationWithoutRotation: the pose is a translation by (4, 5, 6); its points (0..1, 0..1,
  // 0) in the scan's frame land in the declared world bounds 4..5, 5..6, 6.
  const ScanInfo& moved = scans[6];
  EXPECT_EQ(moved.pose[3], 4);
  EXPECT_EQ(moved.pose[7], 5);
  EXPECT_EQ(moved.pose[11], 6);
  EXPECT_EQ(moved.pose[0], 1);
  const double world[6] = {4, 5, 6, 5, 6, 6};
  for (int k = 0; k < 6; ++k)
    EXPECT_NEAR(moved.stats.bbox_world[k], world[k], 1e-4) << k;
  EXPECT_NEAR(moved.stats.bbox_scanner[3], 1, 1e-4);
  // The report says what each scan was.
  ASSERT_FALSE(report->files[0].notes.empty());
  EXPECT_NE(report->files[0].notes[0].find("E57 scan 'B2 - Cloud', unstructured"),
            std::string::npos)
      << report->files[0].notes[0];
  auto store = std::move(OpenArchive(dir.Sub("a"), {.read_only = true}).value());
  const auto verified = VerifyArchive(*store);
  EXPECT_TRUE(verified.ok() && verified->ok());

  // A_B's second scan on cells fine enough to keep all four points: intensities 0, 0, 3.53 and
  // 257.9 over intensityLimits 0..257.9.
  IngestOptions fine = Options(dir.Sub("fine"), {kE57 + "/A_B.e57"});
  fine.resolution_degrees = 0.01;
  ASSERT_TRUE(Ingest(fine, nullptr).ok());
  const ScanInfo a4 = Scans(dir.Sub("fine")).at(1);
  EXPECT_EQ(a4.stats.points, 4u);
  EXPECT_NEAR(a4.stats.intensity_max, 1.0, 1e-4);
  EXPECT_NEAR(a4.stats.intensity_min, 0.0, 1e-4);
  // Declared bounds of that scan (single floats): x -44.9522..-44.3001, z -0.6077..0.3694.
  EXPECT_NEAR(a4.stats.bbox_world[0], -44.952201843261719, 0.6e-4);
  EXPECT_NEAR(a4.stats.bbox_world[3], -44.300098419189453, 0.6e-4);
  EXPECT_NEAR(a4.stats.bbox_world[2], -0.60769999027252197, 0.6e-4);
  EXPECT_NEAR(a4.stats.bbox_world[5], 0.36939999461174011, 0.6e-4);
}

TEST(E57Ingest, StructuredScanKeepsItsLatticeInAnyOrderAndUnderAnyBudget) {
  TempDir dir;
  struct Case {
    std::string order;
    std::uint64_t memory;
    const char* placement;
    unsigned threads = 2;
  };
  // 64 MiB holds the whole 70 x 45 grid; 200 kB holds a band of 16 columns or 16 rows but not
  // the grid, so the order decides. The whole grid is filled from every thread at once: any
  // thread count gives the same tiles.
  const Case cases[] = {
      {"column-major", 64u << 20, "whole grid"}, {"column-major", 200000, "column bands"},
      {"row-major", 200000, "row bands"},        {"shuffled", 200000, "spilled"},
      {"shuffled", 64u << 20, "whole grid"},     {"shuffled", 64u << 20, "whole grid", 1},
      {"shuffled", 64u << 20, "whole grid", 3}};
  std::optional<Dump> reference;
  for (const Case& c : cases) {
    const Lattice lattice = MakeLattice(c.order);
    const std::string file = dir.Sub(c.order + ".e57");
    testing::WriteE57File(file, {StructuredScan(lattice)});
    const std::string archive =
        dir.Sub(c.order + "-" + std::to_string(c.memory) + "-" + std::to_string(c.threads));
    IngestOptions options = Options(archive, {file}, c.memory);
    options.threads = c.threads;
    auto report = Ingest(options, nullptr);
    ASSERT_TRUE(report.ok()) << c.order << ": " << report.status().ToString();
    ASSERT_EQ(report->files[0].notes.size(), 1u);
    EXPECT_NE(report->files[0].notes[0].find(std::string("lattice kept (") + c.placement),
              std::string::npos)
        << report->files[0].notes[0];
    const auto scans = Scans(archive);
    ASSERT_EQ(scans.size(), 1u);
    const ScanInfo& scan = scans[0];
    EXPECT_TRUE(scan.structured);
    EXPECT_EQ(scan.columns, lattice.columns);
    EXPECT_EQ(scan.rows, lattice.rows);
    EXPECT_TRUE(scan.has_colour);
    // Every returned cell holds its own point, every other cell is empty.
    const auto cells = Cells(archive, scan);
    std::uint64_t returned = 0;
    for (std::uint32_t col = 0; col < lattice.columns; ++col)
      for (std::uint32_t row = 0; row < lattice.rows; ++row) {
        const auto it = cells.find({col, row});
        if (!lattice.Returned(col, row)) {
          EXPECT_EQ(it, cells.end()) << col << "," << row;
          continue;
        }
        ++returned;
        ASSERT_NE(it, cells.end()) << c.order << " cell " << col << "," << row;
        const E57TestPoint p = lattice.At(col, row);
        // Scaled integers of 0.1 mm, stored at the archive's 0.1 mm quantum.
        EXPECT_NEAR(it->second.xyz[0], p.a, 0.51e-4);
        EXPECT_NEAR(it->second.xyz[1], p.b, 0.51e-4);
        EXPECT_NEAR(it->second.xyz[2], p.c, 0.51e-4);
        EXPECT_NEAR(it->second.intensity, p.intensity / 4095.0 * 65535, 1.0);
        EXPECT_EQ(it->second.rgb[0], p.rgb[0]);
        EXPECT_EQ(it->second.rgb[1], p.rgb[1]);
      }
    EXPECT_EQ(scan.stats.points, returned);
    EXPECT_EQ(scan.stats.no_return, std::uint64_t{lattice.columns} * lattice.rows - returned);
    EXPECT_EQ(scan.stats.stacked, 0u);
    // Nominal angles: 0.9° per column from -30°, zenith 30° + 1.1° per row.
    // (Estimated from points quantised to 0.1 mm at 2-4 m: about 3e-5 rad each.)
    EXPECT_NEAR(scan.azimuth_step, 0.9 * kPi / 180, 2e-6);
    EXPECT_NEAR(scan.azimuth_start, -30 * kPi / 180, 1e-4);
    EXPECT_NEAR(scan.zenith_step, 1.1 * kPi / 180, 2e-6);
    EXPECT_NEAR(scan.zenith_start, 30 * kPi / 180, 1e-4);
    EXPECT_FALSE(scan.azimuth_wraps);
    // Whatever the order and placement, the same tiles.
    const Dump tiles = DumpDb(archive, Db::kTiles);
    if (!reference)
      reference = tiles;
    else
      EXPECT_EQ(tiles, *reference) << c.order << " " << c.placement;
    EXPECT_FALSE(std::filesystem::exists(archive + "/ingest-spill"));
  }
}

TEST(E57Ingest, SphericalScanWithPoseAndImagesIsStoredInItsOwnFrame) {
  TempDir dir;
  // Two scans: a spherical unstructured one rotated 90° about z and moved, and a structured one.
  E57TestScan spherical;
  spherical.name = "sphere";
  spherical.coordinates = testing::E57Coordinates::kSpherical;
  spherical.rotation = {std::cos(kPi / 4), 0, 0, std::sin(kPi / 4)};
  spherical.translation = {10, 20, 1.5};
  spherical.float_intensity = true;  // no limits: 0..1000 is scaled as a 16-bit value would be
  spherical.records = 900;
  spherical.point = [](std::uint64_t i) {
    E57TestPoint p;
    p.a = 2 + 0.001 * static_cast<double>(i);
    p.b = (static_cast<double>(i % 30) - 15) * kPi / 180;
    p.c = (static_cast<double>(i / 30) - 15) * kPi / 180;
    p.intensity = static_cast<double>(i) * 1000 / 899;
    return p;
  };
  const Lattice lattice = MakeLattice("column-major");
  E57TestScan structured = StructuredScan(lattice);
  structured.guid = "{lattice}";
  structured.one_stream_per_packet = true;  // streams laid out unevenly across packets
  testing::E57TestImage photo{"photo", "spherical",           "jpeg", "{lattice}", 4000,
                              2000,    std::string(5000, 'j')};
  testing::E57TestImage loose{"loose", "pinhole", "png", "", 640, 480, std::string(300, 'p')};
  testing::WriteE57File(dir.Sub("two.e57"), {spherical, structured}, {photo, loose});
  auto report = Ingest(Options(dir.Sub("a"), {dir.Sub("two.e57")}), nullptr);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  const auto scans = Scans(dir.Sub("a"));
  ASSERT_EQ(scans.size(), 2u);
  EXPECT_EQ(scans[0].name, "two-0");
  EXPECT_EQ(scans[1].name, "two-1");
  EXPECT_EQ(scans[0].source_name, "sphere");
  // Pose: R = rotation by 90° about z, t = (10, 20, 1.5).
  EXPECT_NEAR(scans[0].pose[0], 0, 1e-12);
  EXPECT_NEAR(scans[0].pose[1], -1, 1e-12);
  EXPECT_NEAR(scans[0].pose[4], 1, 1e-12);
  EXPECT_EQ(scans[0].pose[3], 10);
  EXPECT_EQ(scans[0].pose[11], 1.5);
  // Points stay in the scan's frame (x forward: all x > 0), the world box is rotated and moved.
  EXPECT_GT(scans[0].stats.bbox_scanner[0], 1.5);
  EXPECT_LT(scans[0].stats.bbox_world[3], 10 + 1e-9 + 3 * std::sin(16 * kPi / 180));
  EXPECT_GT(scans[0].stats.bbox_world[1], 20 + 1.5);
  // Float intensities up to 1000 without limits are read as 16-bit values (not clamped to 1).
  EXPECT_LE(scans[0].stats.intensity_max, 1000.0 / 65535 + 1e-6);
  EXPECT_GT(scans[0].stats.intensity_max, 0.9 * 1000.0 / 65535);
  EXPECT_EQ(scans[0].stats.points, 900u);
  // Images: the associated one with its scan, the loose one with the file's first scan.
  ASSERT_EQ(scans[1].images.size(), 1u);
  EXPECT_EQ(scans[1].images[0].name, "photo");
  EXPECT_EQ(scans[1].images[0].representation, "spherical");
  EXPECT_EQ(scans[1].images[0].encoding, "jpeg");
  EXPECT_EQ(scans[1].images[0].width, 4000u);
  EXPECT_EQ(scans[1].images[0].height, 2000u);
  EXPECT_EQ(scans[1].images[0].bytes, 5000u);
  EXPECT_TRUE(scans[1].images[0].stored);
  ASSERT_EQ(scans[0].images.size(), 1u);
  EXPECT_EQ(scans[0].images[0].name, "loose");
  EXPECT_EQ(scans[0].images[0].encoding, "png");
  bool listed = false;
  for (const std::string& note : report->files[0].notes)
    listed = listed || note.find("image 'photo', spherical 4000 x 2000 jpeg, 5000 bytes") !=
                           std::string::npos;
  EXPECT_TRUE(listed);
  // The unevenly laid-out structured scan reads like the even one.
  const auto cells = Cells(dir.Sub("a"), scans[1]);
  const E57TestPoint p = lattice.At(33, 17);
  ASSERT_TRUE(cells.count({33, 17}));
  EXPECT_NEAR(cells.at({33, 17}).xyz[2], p.c, 0.51e-4);
}

// The state an ingest killed in the middle of `file` leaves: scans from `published` on not
// published, the scan at `published` half written (when `partial`), the ledger saying so.
void SimulateKill(const std::string& archive, const std::string& file, std::size_t published,
                  bool partial) {
  auto store = std::move(OpenArchive(archive, {}).value());
  const auto scans = Scans(archive);
  const std::string key = LedgerKey(std::filesystem::absolute(file).lexically_normal());
  WriteBatch batch;
  {
    auto snapshot = std::move(store->Snapshot().value());
    for (std::size_t s = published; s < scans.size(); ++s) {
      DeleteScanRecord(batch, scans[s].id);
      const std::uint8_t prefix[4] = {0, 0, 0, static_cast<std::uint8_t>(scans[s].id)};
      std::size_t n = 0;
      ASSERT_TRUE(snapshot
                      .ForEach(Db::kTiles, prefix,
                               [&](auto tile, auto) {
                                 // The partial scan keeps its first tiles, later scans none.
                                 if (!(partial && s == published && n++ < 3))
                                   batch.Delete(Db::kTiles, tile);
                                 return Status::Ok();
                               })
                      .ok());
    }
    auto blob = snapshot.Get(Db::kLedger, key);
    ASSERT_TRUE(blob.ok() && *blob);
    SourceProgress progress = std::move(DecodeSourceProgress(**blob).value());
    progress.done = false;
    progress.in_scan = partial;
    progress.scans.resize(published);
    progress.next_scan_index = static_cast<std::uint32_t>(published);
    progress.scan_id = scans[published].id;
    batch.Put(Db::kLedger, key, EncodeSourceProgress(progress));
  }
  const std::uint32_t next = scans[published].id + (partial ? 1 : 0);
  PutNextScanId(batch, next);
  ASSERT_TRUE(store->Apply(batch).ok());
}

TEST(E57Ingest, InterruptedMultiScanIngestResumesToTheSameArchive) {
  TempDir dir;
  std::vector<E57TestScan> three;
  for (const char* order : {"column-major", "shuffled", "row-major"}) {
    three.push_back(StructuredScan(MakeLattice(order)));
    three.back().name = order;
  }
  three[1].rotation = {0, 1, 0, 0};  // 180° about x
  testing::WriteE57File(dir.Sub("three.e57"), three);
  const std::string file = dir.Sub("three.e57");
  ASSERT_TRUE(Ingest(Options(dir.Sub("reference"), {file}), nullptr).ok());
  ASSERT_EQ(Scans(dir.Sub("reference")).size(), 3u);

  struct Case {
    std::size_t published;
    bool partial;
  };
  for (const Case c : {Case{0, true}, Case{1, true}, Case{1, false}, Case{2, true}}) {
    const std::string archive = dir.Sub("a" + std::to_string(c.published) + (c.partial ? "p" : ""));
    ASSERT_TRUE(Ingest(Options(archive, {file}), nullptr).ok());
    SimulateKill(archive, file, c.published, c.partial);
    ASSERT_EQ(Scans(archive).size(), c.published);  // the partial scan is invisible
    auto resumed = Ingest(Options(archive, {file}), nullptr);
    ASSERT_TRUE(resumed.ok()) << resumed.status().ToString();
    EXPECT_TRUE(resumed->files[0].resumed);
    EXPECT_EQ(resumed->files[0].scans.size(), 3 - c.published);
    EXPECT_EQ(DumpDb(archive, Db::kTiles), DumpDb(dir.Sub("reference"), Db::kTiles))
        << c.published << (c.partial ? " partial" : "");
    EXPECT_EQ(DumpDb(archive, Db::kMeta), DumpDb(dir.Sub("reference"), Db::kMeta))
        << c.published << (c.partial ? " partial" : "");
    // Finished: a rerun is a no-op, --replace ingests it again.
    auto again = Ingest(Options(archive, {file}), nullptr);
    ASSERT_TRUE(again.ok());
    EXPECT_TRUE(again->files[0].skipped);
  }
  // Cancelled before anything: nothing visible, a rerun does it all.
  std::atomic<bool> cancel{true};
  auto cancelled = Ingest(Options(dir.Sub("c"), {file}), &cancel);
  EXPECT_EQ(cancelled.status().code(), StatusCode::kCancelled);
  ASSERT_TRUE(Ingest(Options(dir.Sub("c"), {file}), nullptr).ok());
  EXPECT_EQ(DumpDb(dir.Sub("c"), Db::kTiles), DumpDb(dir.Sub("reference"), Db::kTiles));
}

TEST(E57Ingest, CorruptFilesAreRefusedNamingThePageAndLeaveNoPartialScan) {
  TempDir dir;
  // An archive with one scan already, then bad copies of a two-scan file.
  testing::WriteE57File(dir.Sub("good.e57"), {StructuredScan(MakeLattice("column-major"))});
  ASSERT_TRUE(Ingest(Options(dir.Sub("a"), {dir.Sub("good.e57")}), nullptr).ok());
  E57TestScan first = StructuredScan(MakeLattice("row-major"));
  E57TestScan second = StructuredScan(MakeLattice("shuffled"));
  testing::WriteE57File(dir.Sub("two.e57"), {first, second});
  std::string bytes;
  {
    std::ifstream in(dir.Sub("two.e57"), std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto layout = E57File::Open(dir.Sub("two.e57"), "two.e57", 1u << 20);
  ASSERT_TRUE(layout.ok());
  const std::size_t second_scan_page =
      static_cast<std::size_t>((*layout)->document().scans[1].points_offset / 1024 + 2);
  const std::size_t xml_page =
      static_cast<std::size_t>((*layout)->pages().header().xml_physical_offset / 1024);
  auto Tiles = [&] { return DumpDb(dir.Sub("a"), Db::kTiles); };
  const Dump before = Tiles();
  struct Case {
    std::string name, bytes, expected;
    std::size_t scans_after;  // visible scans afterwards
  };
  auto flip = [&](std::size_t at) {
    std::string b = bytes;
    b[at] = static_cast<char>(b[at] ^ 0x01);
    return b;
  };
  // Page 2 is in the first scan's points.
  const Case cases[] = {
      {"points.e57", flip(2 * 1024 + 500),
       "points.e57: page 2 (bytes 2048..3071): checksum mismatch", 1},
      {"xml.e57", flip(xml_page * 1024 + 1010),
       "xml.e57: page " + std::to_string(xml_page) + " (bytes", 1},
      {"truncated.e57", bytes.substr(0, bytes.size() - 3000),
       "truncated.e57: page " + std::to_string((bytes.size() - 3000) / 1024) + ": truncated", 1},
      {"late.e57", flip(second_scan_page * 1024 + 7),
       "late.e57: page " + std::to_string(second_scan_page) + " (bytes", 2},
  };
  for (const Case& c : cases) {
    std::ofstream(dir.Sub(c.name), std::ios::binary) << c.bytes;
    auto report = Ingest(Options(dir.Sub("a"), {dir.Sub(c.name)}), nullptr);
    ASSERT_FALSE(report.ok()) << c.name;
    EXPECT_EQ(report.status().code(), StatusCode::kBadInput) << report.status().ToString();
    EXPECT_NE(report.status().message().find(c.expected), std::string::npos)
        << c.name << ": " << report.status().message();
    const auto scans = Scans(dir.Sub("a"));
    // A scan of the file that was complete before the damaged one stays, as PTX scans do; the
    // damaged scan leaves no tile.
    EXPECT_EQ(scans.size(), c.scans_after) << c.name;
    Dump tiles = Tiles();
    if (c.scans_after == 1) {
      EXPECT_EQ(tiles, before) << c.name << ": tiles left behind";
    }
    std::set<std::uint32_t> ids;
    for (const auto& [key, value] : tiles)
      ids.insert(key[3]);
    EXPECT_EQ(ids.size(), scans.size()) << c.name << ": tiles of an unpublished scan";
    auto store = std::move(OpenArchive(dir.Sub("a"), {.read_only = true}).value());
    const auto verified = VerifyArchive(*store);
    EXPECT_TRUE(verified.ok() && verified->ok()) << c.name;
  }
}

}  // namespace
}  // namespace asbuilt
