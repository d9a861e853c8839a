// QueryPointsInBox against a brute-force pass over every stored point: the tile pruning never
// loses a point, and step, limit and order are as documented.
#include "engine/points/point_query.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "engine/imaging/pick.hpp"
#include "engine/ingest/ingest.hpp"
#include "index/tile_grid.hpp"
#include "storage/point_tile.hpp"
#include "storage/tile_key.hpp"
#include "tests/support/ptx_fixture.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::TempDir;

struct Found {
  std::uint32_t scan;
  double x, y, z;
  float intensity;
};

// Every stored point inside the box, in the documented order.
std::vector<Found> BruteForce(const TileStore& store, const WorldBox& box) {
  std::vector<Found> found;
  const ReadSnapshot snapshot = store.Snapshot().value();
  for (const ScanInfo& scan : ReadScans(snapshot).value()) {
    const TileGrid grid =
        TileGrid::Create(scan.columns, scan.rows, scan.tile_size, scan.azimuth_wraps).value();
    for (std::uint16_t row = 0; row < grid.tile_rows(); ++row)
      for (std::uint16_t col = 0; col < grid.tile_cols(); ++col) {
        const auto blob =
            snapshot.Get(Db::kTiles, EncodeTileKey({scan.id, kPointsLayer, row, col})).value();
        if (!blob) continue;
        const PointTile tile = DecodePointTile(*blob).value();
        for (std::size_t i = 0; i < tile.size(); ++i) {
          const Vec3 w = ToWorld(scan, tile.Position(i));
          if (box.Contains(w))
            found.push_back(
                {scan.id, w[0], w[1], w[2], static_cast<float>(tile.intensity[i]) / 65535.0f});
        }
      }
  }
  return found;
}

std::vector<Found> Flatten(const PointQueryResult& result) {
  std::vector<Found> found;
  for (const ScanPointSet& set : result.scans)
    for (std::size_t i = 0; i < set.size(); ++i)
      found.push_back({set.scan, set.x[i], set.y[i], set.z[i], set.intensity[i]});
  return found;
}

void ExpectSame(const std::vector<Found>& got, const std::vector<Found>& want,
                const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(got[i].scan, want[i].scan) << what << " point " << i;
    EXPECT_EQ(got[i].x, want[i].x) << what << " point " << i;
    EXPECT_EQ(got[i].y, want[i].y) << what << " point " << i;
    EXPECT_EQ(got[i].z, want[i].z) << what << " point " << i;
    EXPECT_EQ(got[i].intensity, want[i].intensity) << what << " point " << i;
  }
}

// Two lattice scans (one rotated and moved) and a binned cloud around another origin.
class PointQueryTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    testing::PtxScanSpec a;
    a.columns = 120;
    a.rows = 60;
    a.seed = 3;
    testing::PtxScanSpec b = a;
    b.seed = 4;
    const double c = std::cos(2.1), s = std::sin(2.1);
    // Rotated about z and tilted about x, then moved.
    b.pose = {c, -s, 0, 2.0, s * 0.8, c * 0.8, -0.6, -1.5, s * 0.6, c * 0.6, 0.8, 0.5, 0, 0, 0, 1};
    testing::WritePtxFile(dir_->Sub("scans.ptx"), {a, b});
    std::ofstream xyz(dir_->Sub("cloud.xyz"));
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int i = 0; i < 4000; ++i) {
      const double x = 6 + 3 * u(rng), y = -4 + 2 * u(rng), z = 1 + 2 * u(rng);
      xyz << x << ' ' << y << ' ' << z << ' ' << 0.5 + 0.4 * u(rng) << '\n';
    }
    xyz.close();
    IngestOptions options;
    options.archive = dir_->Sub("a");
    options.files = {dir_->Sub("scans.ptx"), dir_->Sub("cloud.xyz")};
    options.tile_size = 16;
    options.progress = ProgressMode::kNone;
    options.origin = std::array<double, 3>{4, -4, 0};
    const auto report = Ingest(options, nullptr);
    ASSERT_TRUE(report.ok()) << report.status().ToString();
  }
  static void TearDownTestSuite() { delete dir_; }

  std::unique_ptr<TileStore> Open() {
    StoreOptions options;
    options.read_only = true;
    return OpenArchive(dir_->Sub("a"), options).value();
  }

  static TempDir* dir_;
};

TempDir* PointQueryTest::dir_ = nullptr;

TEST_F(PointQueryTest, EveryPointInTheBoxIsFoundForBoxesAllAroundTheScanners) {
  auto store = Open();
  ASSERT_EQ(ReadScans(*store).value().size(), 3u);
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> centre(-8, 10), half(0.05, 4);
  std::uint64_t tiles_read = 0, tiles_stored = 0, nonempty = 0;
  for (const ScanInfo& scan : ReadScans(*store).value())
    tiles_stored += TileGrid::Create(scan.columns, scan.rows, scan.tile_size, scan.azimuth_wraps)
                        .value()
                        .tile_count();
  for (int trial = 0; trial < 150; ++trial) {
    WorldBox box;
    for (int r = 0; r < 3; ++r) {
      const double c = centre(rng), h = half(rng);
      box.min[r] = c - h;
      box.max[r] = c + h;
    }
    PointQuery query;
    query.box = box;
    const auto result = QueryPointsInBox(*store, query);
    ASSERT_TRUE(result.ok()) << result.status().ToString();
    const auto want = BruteForce(*store, box);
    ExpectSame(Flatten(*result), want, "trial " + std::to_string(trial));
    EXPECT_FALSE(result->truncated);
    tiles_read += result->tiles_read;
    nonempty += !want.empty();
  }
  EXPECT_GT(nonempty, 40u);
  // Small boxes read a small part of the archive.
  EXPECT_LT(tiles_read, 150 * tiles_stored / 3);
}

TEST_F(PointQueryTest, StepKeepsEveryStepthPointAndLimitStopsWithTruncated) {
  auto store = Open();
  WorldBox box{{-20, -20, -20}, {20, 20, 20}};
  const auto all = BruteForce(*store, box);
  ASSERT_GT(all.size(), 10000u);
  PointQuery query;
  query.box = box;
  query.step = 7;
  std::vector<Found> every7;
  for (std::size_t i = 0; i < all.size(); i += 7)
    every7.push_back(all[i]);
  const auto stepped = QueryPointsInBox(*store, query).value();
  ExpectSame(Flatten(stepped), every7, "step 7");
  EXPECT_FALSE(stepped.truncated);
  query.limit = 1000;
  const auto limited = QueryPointsInBox(*store, query).value();
  ExpectSame(Flatten(limited), {every7.begin(), every7.begin() + 1000}, "step 7 limit 1000");
  EXPECT_TRUE(limited.truncated);
  // A limit equal to what is there is not a truncation.
  query.limit = every7.size();
  EXPECT_FALSE(QueryPointsInBox(*store, query).value().truncated);
  // Only the named scans, in id order whatever the order asked.
  query = {};
  query.box = box;
  query.scans = {"2", "0"};
  const auto some = QueryPointsInBox(*store, query).value();
  ASSERT_EQ(some.scans.size(), 2u);
  EXPECT_EQ(some.scans[0].scan, 0u);
  EXPECT_EQ(some.scans[1].scan, 2u);
}

TEST_F(PointQueryTest, BadQueriesAreRefused) {
  auto store = Open();
  PointQuery query;
  query.box = {{1, 0, 0}, {0, 1, 1}};
  EXPECT_EQ(QueryPointsInBox(*store, query).status().code(), StatusCode::kInvalidArgument);
  query.box = {{0, 0, 0}, {1, 1, NAN}};
  EXPECT_EQ(QueryPointsInBox(*store, query).status().code(), StatusCode::kInvalidArgument);
  query.box = {{0, 0, 0}, {1, 1, 1}};
  query.step = 0;
  EXPECT_EQ(QueryPointsInBox(*store, query).status().code(), StatusCode::kInvalidArgument);
  query.step = 1;
  query.scans = {"no such scan"};
  EXPECT_EQ(QueryPointsInBox(*store, query).status().code(), StatusCode::kNotFound);
  std::atomic<bool> cancel{true};
  query.scans = {};
  query.box = {{-20, -20, -20}, {20, 20, 20}};
  EXPECT_EQ(QueryPointsInBox(*store, query, &cancel).status().code(), StatusCode::kCancelled);
}

}  // namespace
}  // namespace asbuilt
