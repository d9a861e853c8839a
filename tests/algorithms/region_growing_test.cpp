// Region growing (seed 000 §4.3, Fig. 9) of the analytic scene — a pipe in front of a
// cylindrical wall above a floor, with truth per cell — over the grid mesh (GrowRegion), and the
// entry point's choice of neighbourhood (FitSurfaceFromSeed: the lattice where the scan has its
// normals, the mesh otherwise); the neighbourhoods' contract (algorithms/growth/).
#include "algorithms/region_growing.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>

#include "algorithms/grid_mesh.hpp"
#include "algorithms/growth/lattice_neighbourhood.hpp"
#include "algorithms/growth/mesh_neighbourhood.hpp"
#include "algorithms/growth/region_trace.hpp"
#include "algorithms/jobs/fit_job.hpp"
#include "algorithms/normals.hpp"
#include "engine/ingest/ingest.hpp"
#include "engine/visit/visitor_job.hpp"
#include "index/projection.hpp"
#include "tests/support/analytic_scan.hpp"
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

void RunVisitors(const std::string& archive, const std::vector<const Visitor*>& visitors) {
  VisitorJobOptions job;
  job.archive = archive;
  job.progress = ProgressMode::kNone;
  const auto run = RunVisitorJob(job, visitors, nullptr);
  EXPECT_TRUE(run.ok()) << run.status().ToString();
}

std::unique_ptr<TileStore> OpenRead(const std::string& archive) {
  StoreOptions read;
  read.read_only = true;
  return OpenArchive(archive, read).value();
}

// The analytic scan at 720 × 240 in tiles of `tile`, with its mesh (and view) when asked.
std::unique_ptr<Scene> MakeScene(std::uint32_t tile, bool mesh = true) {
  auto scene = std::make_unique<Scene>();
  scene->spec.columns = 720;
  scene->spec.rows = 240;
  scene->truth = testing::MakeAnalyticScan(scene->spec);
  const std::string archive = scene->dir.Sub("a");
  testing::IngestAnalyticScan(scene->dir.Sub("s.ptx"), archive, scene->spec, scene->truth, tile);
  GridMeshVisitor mesher{MeshFilterOptions{}};
  if (mesh) RunVisitors(archive, {&mesher});
  scene->store = OpenRead(archive);
  const ScanInfo scan = ReadScans(*scene->store).value().at(0);
  if (mesh) scene->view = MeshView::Open(*scene->store, scan, "mesh", 64u << 20).value();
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

// The pipe seed of the analytic scene: it faces the scanner at azimuth π (column 0 / 719) around
// the horizon row.
std::vector<CellCoord> PipeSeed(const Scene& s) {
  return Seed(s, testing::kPipe, 10, 120, 4);
}

TEST(FitSurfaceFromSeed, GrowsOverTheMeshUntilTheScanHasNormalsThenOverTheLattice) {
  auto s = MakeScene(32);
  const auto seed = PipeSeed(*s);
  ScanInfo scan = ReadScans(*s->store).value().at(0);
  SurfaceFitOptions options;
  options.type = PrimitiveType::kCylinder;
  auto mesh = FitSurfaceFromSeed(*s->store, scan, seed, options);
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  EXPECT_EQ(mesh->over, GrowOver::kMesh);
  EXPECT_NEAR(mesh->fit.primitive.radius, 0.4, 0.001);
  options.over = GrowOver::kLattice;
  EXPECT_EQ(FitSurfaceFromSeed(*s->store, scan, seed, options).status().code(),
            StatusCode::kNotFound);
  // With the normals layer the same call grows over the lattice, to the same pipe.
  s->view.reset();
  s->store.reset();
  NormalsVisitor normals(5);
  RunVisitors(s->dir.Sub("a"), {&normals});
  s->store = OpenRead(s->dir.Sub("a"));
  scan = ReadScans(*s->store).value().at(0);
  options.over = GrowOver::kAuto;
  auto lattice = FitSurfaceFromSeed(*s->store, scan, seed, options);
  ASSERT_TRUE(lattice.ok()) << lattice.status().ToString();
  EXPECT_EQ(lattice->over, GrowOver::kLattice);
  EXPECT_NEAR(lattice->fit.primitive.radius, mesh->fit.primitive.radius, 0.00025);
  s->view = MeshView::Open(*s->store, scan, "mesh", 16u << 20).value();
  std::size_t off_pipe = 0;
  for (const VertexHandle& v : lattice->vertices)
    off_pipe += s->At(s->view->CellOf(v).value()).surface != testing::kPipe;
  EXPECT_LE(off_pipe, lattice->vertices.size() / 500);
  EXPECT_GT(2 * lattice->vertices.size(), mesh->vertices.size());
  // `over` still forces the mesh.
  options.over = GrowOver::kMesh;
  auto forced = FitSurfaceFromSeed(*s->store, scan, seed, options);
  ASSERT_TRUE(forced.ok()) << forced.status().ToString();
  EXPECT_EQ(forced->over, GrowOver::kMesh);
  EXPECT_EQ(forced->vertices.size(), mesh->vertices.size());
}

TEST(FitSurfaceFromSeed, RefusesAScanWithNeitherNormalsNorAMesh) {
  auto s = MakeScene(32, false);
  const ScanInfo scan = ReadScans(*s->store).value().at(0);
  const auto fit = FitSurfaceFromSeed(*s->store, scan, PipeSeed(*s), {});
  EXPECT_EQ(fit.status().code(), StatusCode::kNotFound);
  EXPECT_NE(fit.status().message().find("asbuilt normals"), std::string::npos);
  EXPECT_NE(fit.status().message().find("asbuilt mesh"), std::string::npos);
}

TEST(FitSurfaceFromSeed, GrowsABinnedCloudOverItsMeshEvenWithNormals) {
  // The analytic points as an unstructured cloud: binned into an angular grid, meshed by
  // Delaunay, normals over the bins.
  const auto s = MakeScene(32, false);
  const testing::TempDir& dir = s->dir;
  {
    std::ofstream out(dir.Sub("s.xyz"));
    for (const auto& cell : s->truth)
      if (cell.returned)
        out << cell.measured[0] << ' ' << cell.measured[1] << ' ' << cell.measured[2] << '\n';
  }
  IngestOptions ingest;
  ingest.archive = dir.Sub("binned");
  ingest.files = {dir.Sub("s.xyz")};
  ingest.tile_size = 32;
  ingest.progress = ProgressMode::kNone;
  ingest.memory_bytes = 64u << 20;
  ASSERT_TRUE(Ingest(ingest, nullptr).ok());
  GridMeshVisitor mesher{MeshFilterOptions{}};
  NormalsVisitor normals(5);
  RunVisitors(dir.Sub("binned"), {&normals, &mesher});
  auto store = OpenRead(dir.Sub("binned"));
  const ScanInfo scan = ReadScans(*store).value().at(0);
  ASSERT_FALSE(scan.structured);
  // 7 × 7 cells on the pipe, 10° in azimuth off its middle (near x = −2.6, y = 0.46).
  const ScanLattice lattice = ScanLattice::FromScan(scan).value();
  const CellPos centre = lattice.CellAt({170 * std::numbers::pi / 180, std::numbers::pi / 2});
  std::vector<CellCoord> seed;
  for (int dc = -3; dc <= 3; ++dc)
    for (int dr = -3; dr <= 3; ++dr)
      if (auto c = lattice.Cell(std::lround(centre.column) + dc, std::lround(centre.row) + dr))
        seed.push_back(*c);
  SurfaceFitOptions options;
  options.type = PrimitiveType::kCylinder;
  auto fit = FitSurfaceFromSeed(*store, scan, seed, options);
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  EXPECT_EQ(fit->over, GrowOver::kMesh);
  EXPECT_NEAR(fit->fit.primitive.radius, 0.4, 0.002);
  EXPECT_LT(std::acos(std::min(1.0, std::abs(fit->fit.primitive.axis_dir[1]))), 0.5 * kDegree);
  EXPECT_GT(fit->vertices.size(), 1000u);
}

TEST(GrowthNeighbourhood, LatticeAndMeshGiveEachFreeNeighbourOncePerAttempt) {
  auto s = MakeScene(32);
  s->view.reset();
  s->store.reset();
  NormalsVisitor normals(5);
  RunVisitors(s->dir.Sub("a"), {&normals});
  s->store = OpenRead(s->dir.Sub("a"));
  const ScanInfo scan = ReadScans(*s->store).value().at(0);
  auto view = MeshView::Open(*s->store, scan, "mesh", 16u << 20).value();
  auto tiles = SurfaceTiles::Open(*s->store, scan, 16u << 20).value();
  PointMaps maps(tiles->grid().tile_count());
  LatticeNeighbourhood lattice(*tiles, maps, {});
  MeshNeighbourhood mesh(*view);
  // A floor cell well inside a tile and away from the pipe.
  const std::vector<CellCoord> cell{{360, 200}};
  for (GrowthNeighbourhood* n : std::initializer_list<GrowthNeighbourhood*>{&lattice, &mesh}) {
    GrowthSeed seed;
    ASSERT_TRUE(n->SeedPoints(cell, seed).ok());
    ASSERT_EQ(seed.members.size(), 1u);
    EXPECT_NEAR(seed.points[0][2], -1.5, 0.005);
    EXPECT_GT(std::abs(seed.normals[0][2]), 0.99);  // the floor's normal
    n->BeginAttempt();
    std::vector<GrowthPoint> out;
    ASSERT_TRUE(n->Expand(seed.members[0], out).ok());
    // All of them on the floor: the 8 cells around it, or its mesh one-ring.
    std::size_t expected = 8;
    if (n == &mesh) {
      std::vector<VertexHandle> ring;
      ASSERT_TRUE(view->Neighbours(mesh.VertexOf(seed.members[0]), ring).ok());
      expected = ring.size();
    }
    ASSERT_EQ(out.size(), expected) << (n == &mesh ? "mesh" : "lattice");
    for (const GrowthPoint& q : out) {
      EXPECT_NEAR(q.position[2], -1.5, 0.005);
      EXPECT_NEAR(std::hypot(q.normal[0], q.normal[1], q.normal[2]), 1.0, 1e-6);
    }
    // Looked at once per attempt; a labelled point is not given out again.
    std::vector<GrowthPoint> again;
    ASSERT_TRUE(n->Expand(seed.members[0], again).ok());
    EXPECT_TRUE(again.empty());
    n->SetLabel(out[0].point, 7);
    EXPECT_EQ(n->Label(out[0].point), 7u);
    n->BeginAttempt();
    ASSERT_TRUE(n->Expand(seed.members[0], again).ok());
    EXPECT_EQ(again.size(), out.size() - 1);
    n->SetLabel(out[0].point, 0);
    EXPECT_EQ(n->Label(out[0].point), 0u);
    EXPECT_FALSE(n->TouchedTiles().empty());
    GrowthSeed outside;
    EXPECT_EQ(n->SeedPoints(std::vector<CellCoord>{{720, 0}}, outside).code(),
              StatusCode::kInvalidArgument);
  }
}

// The scene with its normals (the fits grow over the lattice) and the mesh view (for cells),
// made once for the tests that only read it.
Scene* LatticeScene() {
  static std::unique_ptr<Scene> scene = [] {
    auto s = MakeScene(32);
    s->view.reset();
    s->store.reset();
    NormalsVisitor normals(5);
    RunVisitors(s->dir.Sub("a"), {&normals});
    s->store = OpenRead(s->dir.Sub("a"));
    const ScanInfo scan = ReadScans(*s->store).value().at(0);
    s->view = MeshView::Open(*s->store, scan, "mesh", 16u << 20).value();
    return s;
  }();
  return scene.get();
}

struct Told {
  std::vector<GrowthStep> steps;                            // cells not kept
  std::set<std::pair<std::uint32_t, std::uint32_t>> shown;  // the region as the steps draw it
  std::set<std::pair<std::uint32_t, std::uint32_t>> final;  // the final step's cells
};

TEST(GrowthObserver, IsToldTheRegionAsItGrowsAndTheFinalRegionWithoutChangingTheFit) {
  Scene* s = LatticeScene();
  const ScanInfo scan = ReadScans(*s->store).value().at(0);
  const auto seed = Seed(*s, testing::kFloor, 360, 200, 5);
  SurfaceFitOptions options;  // auto: plane, cylinder, sphere and cone trials, then the plane
  const auto plain = FitSurfaceFromSeed(*s->store, scan, seed, options);
  ASSERT_TRUE(plain.ok()) << plain.status().ToString();
  Told told;
  GrowthObserver observer;
  observer.every = 1000;
  observer.grown = [&](const GrowthStep& step) {
    if (step.restart && !step.final) told.shown.clear();
    for (const CellCoord& c : step.cells)
      (step.final ? told.final : told.shown).insert({c.column, c.row});
    GrowthStep kept = step;
    kept.cells = {};
    told.steps.push_back(kept);
    return true;
  };
  options.observer = &observer;
  const auto watched = FitSurfaceFromSeed(*s->store, scan, seed, options);
  ASSERT_TRUE(watched.ok()) << watched.status().ToString();
  // The same fit and region as nobody watching.
  EXPECT_EQ(watched->fit.primitive.type, PrimitiveType::kPlane);
  EXPECT_EQ(watched->fit.primitive.offset, plain->fit.primitive.offset);
  EXPECT_EQ(watched->fit.primitive.normal, plain->fit.primitive.normal);
  ASSERT_EQ(watched->vertices.size(), plain->vertices.size());
  EXPECT_TRUE(watched->vertices == plain->vertices);
  // Steps: a restart per trial type, growth in steps of about `every`, one final step last.
  ASSERT_GT(told.steps.size(), 10u);
  EXPECT_TRUE(told.steps.front().restart);
  EXPECT_TRUE(told.steps.back().final);
  std::size_t restarts = 0, growing = 0;
  for (std::size_t i = 0; i + 1 < told.steps.size(); ++i) {
    EXPECT_FALSE(told.steps[i].final);
    restarts += told.steps[i].restart;
    if (!told.steps[i].restart) {
      ++growing;
      EXPECT_GT(told.steps[i].members, told.steps[i - 1].members);
    }
  }
  EXPECT_GE(restarts, 2u);  // the trials of `auto`
  EXPECT_GT(growing, 10u);
  // The final step is the region returned, cell for cell.
  std::set<std::pair<std::uint32_t, std::uint32_t>> region;
  for (const VertexHandle& v : watched->vertices) {
    const CellCoord c = s->view->CellOf(v).value();
    region.insert({c.column, c.row});
  }
  EXPECT_EQ(told.final, region);
  // The plane reached the trial size and was grown again in full: the steps of that growth,
  // added up, are the region too.
  EXPECT_EQ(told.shown, region);
  EXPECT_EQ(told.steps.back().members, watched->vertices.size());
}

TEST(GrowthObserver, StopsTheFitWhenItSaysSo) {
  Scene* s = LatticeScene();
  const ScanInfo scan = ReadScans(*s->store).value().at(0);
  SurfaceFitOptions options;
  options.type = PrimitiveType::kPlane;
  int steps = 0;
  GrowthObserver observer;
  observer.every = 500;
  observer.grown = [&](const GrowthStep&) { return ++steps < 3; };
  options.observer = &observer;
  const auto fit =
      FitSurfaceFromSeed(*s->store, scan, Seed(*s, testing::kFloor, 360, 200, 5), options);
  EXPECT_EQ(fit.status().code(), StatusCode::kCancelled) << fit.status().ToString();
  EXPECT_EQ(steps, 3);
}

TEST(RegionTrace, KeepsBlocksOfTheCellsAsRunsAndClearsOnARestart) {
  RegionTrace trace(5000, 100);  // 5 cells a block: 1000 blocks across
  EXPECT_EQ(trace.block(), 5u);
  const std::vector<CellCoord> first{{0, 0}, {4, 0}, {5, 1}, {20, 1}, {24, 3}, {5000, 0}};
  trace.Apply({PrimitiveType::kCylinder, first, true, false, 5});
  nlohmann::json j = trace.Json();
  EXPECT_EQ(j["type"], "cylinder");
  EXPECT_EQ(j["points"], 5);
  EXPECT_EQ(j["block"], 5);
  EXPECT_EQ(j["runs"], nlohmann::json::parse("[[0, 0, 2, 4, 5]]"));
  EXPECT_EQ(trace.outside(), 1u);
  const std::vector<CellCoord> more{{10, 7}, {14, 9}};
  trace.Apply({PrimitiveType::kCylinder, more, false, false, 7});
  EXPECT_EQ(trace.Json()["runs"], nlohmann::json::parse("[[0, 0, 2, 4, 5], [1, 2, 3]]"));
  const std::vector<CellCoord> again{{99, 99}};
  trace.Apply({PrimitiveType::kPlane, again, true, true, 1});
  j = trace.Json();
  EXPECT_EQ(j["runs"], nlohmann::json::parse("[[19, 19, 20]]"));
  EXPECT_EQ(j["final"], true);
  EXPECT_EQ(RegionTrace(1440, 600).block(), 2u);
  EXPECT_EQ(RegionTrace(1024, 600).block(), 1u);
}

TEST(FitJob, TellsTheRegionAsItGrowsEndingWithTheFittedRegionAndStopsWhenCancelled) {
  Scene* s = LatticeScene();
  ParameterTexts texts;
  texts.Set("seed_rect", "355,195,366,206");
  texts.Set("type", "plane");
  JobOptions options;
  const ScanInfo scan = ReadScans(*s->store).value().at(0);
  options.scan = std::to_string(scan.id);
  options.progress = ProgressMode::kNone;
  std::vector<nlohmann::json> partials;
  JobObserver observer;
  observer.partial = [&](std::string text) { partials.push_back(nlohmann::json::parse(text)); };
  const auto plain = RunJob(*s->store, FitJobEntry(), texts, options, nullptr, nullptr);
  ASSERT_TRUE(plain.ok()) << plain.status().ToString();
  const auto watched = RunJob(*s->store, FitJobEntry(), texts, options, nullptr, &observer);
  ASSERT_TRUE(watched.ok()) << watched.status().ToString();
  EXPECT_EQ(watched->json, plain->json);  // what `asbuilt fit --json` prints, watched or not
  ASSERT_GE(partials.size(), 2u);
  const nlohmann::json result = nlohmann::json::parse(watched->json);
  const nlohmann::json& last = partials.back();
  EXPECT_EQ(last["scan"], scan.id);
  EXPECT_EQ(last["region"]["final"], true);
  EXPECT_EQ(last["region"]["points"], result["vertices"]);
  EXPECT_EQ(last["region"]["type"], "plane");
  EXPECT_FALSE(last["region"]["runs"].empty());
  EXPECT_LT(partials.front()["region"]["points"].get<std::uint64_t>(),
            last["region"]["points"].get<std::uint64_t>());
  std::atomic<bool> cancel{true};
  EXPECT_EQ(RunJob(*s->store, FitJobEntry(), texts, options, &cancel, &observer).status().code(),
            StatusCode::kCancelled);
}

}  // namespace
}  // namespace asbuilt
