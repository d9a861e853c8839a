// Region growing (seed 000 §4.3, Fig. 9) over the grid mesh of the analytic scene: a pipe in
// front of a cylindrical wall above a floor, with truth per cell.
#include "algorithms/region_growing.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>

#include "algorithms/grid_mesh.hpp"
#include "engine/visitor_job.hpp"
#include "tests/algorithms/analytic_scan.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

constexpr double kDegree = std::numbers::pi / 180;

struct Scene {
  testing::TempDir dir;
  testing::AnalyticScanSpec spec;
  std::vector<testing::AnalyticCell> truth;
  std::unique_ptr<TileStore> store;
  std::unique_ptr<MeshView> view;
  const testing::AnalyticCell& At(CellCoord c) const {
    return truth[std::size_t{c.column} * spec.rows + c.row];
  }
};

std::unique_ptr<Scene> MakeScene(std::uint32_t tile) {
  auto scene = std::make_unique<Scene>();
  scene->spec.columns = 720;
  scene->spec.rows = 240;
  scene->truth = testing::MakeAnalyticScan(scene->spec);
  const std::string archive = scene->dir.Sub("a");
  testing::IngestAnalyticScan(scene->dir.Sub("s.ptx"), archive, scene->spec, scene->truth, tile);
  GridMeshVisitor mesher{MeshFilterOptions{}};
  VisitorJobOptions job;
  job.archive = archive;
  job.progress = ProgressMode::kNone;
  EXPECT_TRUE(RunVisitorJob(job, {&mesher}, nullptr).ok());
  StoreOptions read;
  read.read_only = true;
  scene->store = OpenArchive(archive, read).value();
  const ScanInfo scan = ReadScans(*scene->store).value().at(0);
  scene->view = MeshView::Open(*scene->store, scan, "mesh", 64u << 20).value();
  return scene;
}

// Seed cells: a square of `half` cells around the first cell whose truth is `surface`, searching
// from (column, row).
std::vector<CellCoord> Seed(const Scene& s, int surface, std::uint32_t column, std::uint32_t row,
                            std::uint32_t half) {
  std::vector<CellCoord> cells;
  for (std::uint32_t c = column - half; c <= column + half; ++c)
    for (std::uint32_t r = row - half; r <= row + half; ++r)
      if (s.At({c, r}).surface == surface) cells.push_back({c, r});
  return cells;
}

TEST(RegionGrowing, PipeGrowsOverThePipeOnlyAndFitsItsAxis) {
  auto s = MakeScene(32);
  // The pipe (axis along y at x = −3, z = 0, radius 0.4) faces the scanner at azimuth π: column
  // 0 / 719, around the horizon row.
  const auto seed = Seed(*s, testing::kPipe, 10, 120, 4);
  ASSERT_GT(seed.size(), 40u);
  GrowOptions options;
  options.type = PrimitiveType::kCylinder;
  auto grown = GrowRegion(*s->view, seed, options);
  ASSERT_TRUE(grown.ok()) << grown.status().ToString();
  std::size_t off_pipe = 0;
  for (const VertexHandle& v : grown->vertices)
    off_pipe += s->At(s->view->CellOf(v).value()).surface != testing::kPipe;
  EXPECT_EQ(off_pipe, 0u) << "the region leaked off the pipe";
  std::size_t pipe_cells = 0;
  for (const auto& cell : s->truth)
    pipe_cells += cell.returned && cell.surface == testing::kPipe;
  EXPECT_GT(grown->vertices.size(), pipe_cells * 8 / 10);  // most of it, silhouettes aside
  EXPECT_NEAR(grown->fit.primitive.radius, 0.4, 0.001);
  const auto& a = grown->fit.primitive.axis_dir;
  EXPECT_LT(std::acos(std::min(1.0, std::abs(a[1]))), 0.5 * kDegree);
  EXPECT_GT(grown->refits, 0);
  // Tiles decoded: those holding the region, plus at most their first ring.
  std::set<std::pair<int, int>> region_tiles;
  for (const VertexHandle& v : grown->vertices)
    region_tiles.insert({v.tile.row, v.tile.col});
  const int tile_cols = s->view->grid().tile_cols();
  for (const TileCoord& t : grown->tiles) {
    bool near = false;
    for (const auto& [r, c] : region_tiles) {
      const int dc = std::abs(c - t.col), wrapped = std::min(dc, tile_cols - dc);
      near = near || (std::abs(r - t.row) <= 1 && wrapped <= 1);
    }
    EXPECT_TRUE(near) << "tile (" << t.row << ", " << t.col << ") is far from the region";
  }
  for (const auto& [r, c] : region_tiles) {
    const TileCoord t{static_cast<std::uint16_t>(r), static_cast<std::uint16_t>(c)};
    EXPECT_TRUE(std::find(grown->tiles.begin(), grown->tiles.end(), t) != grown->tiles.end());
  }
  EXPECT_LT(grown->tiles.size(), std::size_t{s->view->grid().tile_count()} / 2);
}

TEST(RegionGrowing, FloorGrowsAsAPlaneAndStopsAtTheWall) {
  auto s = MakeScene(64);
  const auto seed = Seed(*s, testing::kFloor, 360, 200, 5);
  ASSERT_GT(seed.size(), 100u);
  GrowOptions options;  // auto: the floor must come out a plane
  auto grown = GrowRegion(*s->view, seed, options);
  ASSERT_TRUE(grown.ok()) << grown.status().ToString();
  EXPECT_EQ(grown->fit.primitive.type, PrimitiveType::kPlane);
  const auto& n = grown->fit.primitive.normal;
  EXPECT_LT(std::acos(std::min(1.0, n[2])), 0.2 * kDegree);  // facing up, to the scanner
  EXPECT_NEAR(grown->fit.primitive.offset, 1.5, 0.001);      // z = −1.5
  std::size_t off_floor = 0;
  for (const VertexHandle& v : grown->vertices)
    off_floor += s->At(s->view->CellOf(v).value()).surface != testing::kFloor;
  EXPECT_LE(off_floor, grown->vertices.size() / 1000);  // at most crease cells
  EXPECT_GT(grown->vertices.size(), 50000u);
}

TEST(RegionGrowing, SeedOnlyFitsWithoutGrowingAndRefusesAnEmptySeed) {
  auto s = MakeScene(64);
  const auto seed = Seed(*s, testing::kWall, 360, 60, 12);
  GrowOptions options;
  options.type = PrimitiveType::kCylinder;
  options.grow = false;
  auto fitted = GrowRegion(*s->view, seed, options);
  ASSERT_TRUE(fitted.ok()) << fitted.status().ToString();
  EXPECT_EQ(fitted->vertices.size(), seed.size());
  EXPECT_NEAR(fitted->fit.primitive.radius, 6.0, 0.05);  // the wall, from a small patch
  EXPECT_EQ(GrowRegion(*s->view, {}, options).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace asbuilt
