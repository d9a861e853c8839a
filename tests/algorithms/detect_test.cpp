// Lattice growth, automatic detection and the labels layer (algorithms/surface_tiles.hpp,
// lattice_growth.hpp, detect.hpp, labels_layer.hpp) on the analytic scene: a pipe (radius 0.4 m)
// in front of a cylindrical wall (radius 6 m) above a floor, with truth per cell.
#include "algorithms/detect.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include "algorithms/labels_layer.hpp"
#include "algorithms/lattice_growth.hpp"
#include "algorithms/normals.hpp"
#include "engine/formats/e57_file_writer.hpp"
#include "engine/ingest/ingest.hpp"
#include "engine/visit/visitor_job.hpp"
#include "tests/support/analytic_scan.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

struct Scene {
  testing::TempDir dir;
  testing::AnalyticScanSpec spec;
  std::vector<testing::AnalyticCell> truth;
  std::string archive;
  const testing::AnalyticCell& At(CellCoord c) const {
    return truth[std::size_t{c.column} * spec.rows + c.row];
  }
};

// The analytic scan at 720 × 240, tile 32, with its normals layer.
std::unique_ptr<Scene> MakeScene() {
  auto scene = std::make_unique<Scene>();
  scene->spec.columns = 720;
  scene->spec.rows = 240;
  scene->truth = testing::MakeAnalyticScan(scene->spec);
  scene->archive = scene->dir.Sub("a");
  testing::IngestAnalyticScan(scene->dir.Sub("s.ptx"), scene->archive, scene->spec, scene->truth,
                              32);
  NormalsVisitor normals(5);
  VisitorJobOptions job;
  job.archive = scene->archive;
  job.progress = ProgressMode::kNone;
  EXPECT_TRUE(RunVisitorJob(job, {&normals}, nullptr).ok());
  return scene;
}

std::unique_ptr<TileStore> OpenRead(const std::string& archive) {
  StoreOptions read;
  read.read_only = true;
  return OpenArchive(archive, read).value();
}

TEST(SurfaceTiles, ReadsTheStoredNormalsAndWrapsNeighboursAcrossTheAzimuthSeam) {
  auto s = MakeScene();
  auto store = OpenRead(s->archive);
  const ScanInfo scan = ReadScans(*store).value().at(0);
  auto tiles = SurfaceTiles::Open(*store, scan, 16u << 20).value();
  const auto stored = testing::ReadLayerCells(s->archive, "normals", "normal");
  const TileGrid& grid = tiles->grid();
  // Column 0, the horizon row: its left neighbour is in the last column.
  const CellCoord cell{0, 120};
  const TileCoord t = grid.TileOf(cell);
  const std::uint32_t index = std::uint32_t{t.row} * grid.tile_cols() + t.col;
  const auto tile = tiles->Tile(index).value();
  ASSERT_TRUE(tile);
  const std::int32_t p = tile->point_at[grid.CellIndexInTile(cell)];
  ASSERT_GE(p, 0);
  for (int k = 0; k < 3; ++k)
    EXPECT_EQ(tile->normals[p][k],
              stored.values[3 * (std::size_t{cell.column} * 240 + cell.row) + k]);
  std::shared_ptr<const SurfaceTile> other;
  const auto left = tiles->LatticeNeighbour(*tile, p, -1, 0, other).value();
  ASSERT_TRUE(left && other);
  EXPECT_EQ(grid.CellAt(other->coord, other->cells[left->point]), (CellCoord{719, 120}));
  const auto right = tiles->LatticeNeighbour(*tile, p, 1, 1, other).value();
  ASSERT_TRUE(right);
  EXPECT_FALSE(other);  // the same tile
  EXPECT_EQ(grid.CellAt(tile->coord, tile->cells[right->point]), (CellCoord{1, 121}));
}

TEST(SurfaceTiles, RefusesAnArchiveWithoutNormals) {
  testing::TempDir dir;
  testing::AnalyticScanSpec spec;
  const auto truth = testing::MakeAnalyticScan(spec);
  testing::IngestAnalyticScan(dir.Sub("s.ptx"), dir.Sub("a"), spec, truth, 32);
  auto store = OpenRead(dir.Sub("a"));
  const ScanInfo scan = ReadScans(*store).value().at(0);
  EXPECT_EQ(SurfaceTiles::Open(*store, scan, 16u << 20).status().code(), StatusCode::kNotFound);
}

TEST(FitSample, StaysAnEvenSampleWithinItsCapAndTruncatesByMember) {
  FitSample sample;
  sample.cap = 1000;
  for (std::uint64_t m = 0; m < 100000; ++m)
    sample.Add(m, {double(m), 0, 0}, {0, 0, 1});
  EXPECT_LT(sample.points.size(), 1000u);
  EXPECT_GT(sample.points.size(), 300u);
  for (std::size_t i = 0; i < sample.members.size(); ++i) {
    EXPECT_EQ(sample.members[i] % sample.stride, 0u);
    EXPECT_EQ(sample.points[i][0], double(sample.members[i]));
  }
  sample.Truncate(50000);
  ASSERT_FALSE(sample.members.empty());
  EXPECT_LT(sample.members.back(), 50000u);
  EXPECT_EQ(sample.points.size(), sample.members.size());
}

TEST(LatticeGrowth, PipeSeedGrowsOverThePipeOnlyAndFitsItsRadiusAndAxis) {
  auto s = MakeScene();
  auto store = OpenRead(s->archive);
  const ScanInfo scan = ReadScans(*store).value().at(0);
  auto tiles = SurfaceTiles::Open(*store, scan, 16u << 20).value();
  // The pipe faces the scanner at azimuth π (column 0 / 719) around the horizon row.
  std::vector<CellCoord> seed;
  for (std::uint32_t c = 6; c <= 14; ++c)
    for (std::uint32_t r = 116; r <= 124; ++r)
      if (s->At({c, r}).surface == testing::kPipe) seed.push_back({c, r});
  ASSERT_GT(seed.size(), 40u);
  auto grown = GrowSurfaceFromSeed(*tiles, seed, PrimitiveType::kCylinder, {});
  ASSERT_TRUE(grown.ok()) << grown.status().ToString();
  std::size_t off = 0;
  std::set<std::uint32_t> region_tiles;
  for (const SurfacePoint& p : grown->points) {
    const auto tile = tiles->Tile(p.tile).value();
    off += s->At(tiles->grid().CellAt(tile->coord, tile->cells[p.point])).surface != testing::kPipe;
    region_tiles.insert(p.tile);
  }
  EXPECT_LE(off, grown->points.size() / 500) << "the region leaked off the pipe";
  std::size_t pipe_cells = 0;
  for (const auto& cell : s->truth)
    pipe_cells += cell.returned && cell.surface == testing::kPipe;
  EXPECT_GT(grown->points.size(), pipe_cells * 8 / 10);
  EXPECT_NEAR(grown->fit.primitive.radius, 0.4, 0.001);
  EXPECT_LT(std::acos(std::min(1.0, std::abs(grown->fit.primitive.axis_dir[1]))),
            0.5 * std::numbers::pi / 180);
  // Decoded: the region's tiles, each of them, and at most their first ring.
  const int cols = tiles->grid().tile_cols();
  for (std::uint32_t t : grown->tiles) {
    bool near = false;
    for (std::uint32_t r : region_tiles) {
      const int dc = std::abs(int(r % cols) - int(t % cols));
      near = near || (std::abs(int(r / cols) - int(t / cols)) <= 1 && std::min(dc, cols - dc) <= 1);
    }
    EXPECT_TRUE(near) << "tile " << t << " is far from the region";
  }
  for (std::uint32_t r : region_tiles)
    EXPECT_TRUE(std::find(grown->tiles.begin(), grown->tiles.end(), r) != grown->tiles.end());
}

TEST(Detect, AnalyticSceneGivesThePipeTheWallAndTheFloorWithTheirPointsLabelled) {
  auto s = MakeScene();
  DetectResult result;
  {
    auto store = OpenRead(s->archive);
    const ScanInfo scan = ReadScans(*store).value().at(0);
    auto tiles = SurfaceTiles::Open(*store, scan, 16u << 20).value();
    auto detected = DetectPrimitives(*tiles, {}, 64u << 20);
    ASSERT_TRUE(detected.ok()) << detected.status().ToString();
    result = std::move(detected).value();
  }
  // The three largest: the floor (plane z = −1.5), the wall (cylinder r = 6), the pipe (r 0.4).
  ASSERT_GE(result.primitives.size(), 3u);
  std::map<int, std::uint32_t> id_of;  // surface → primitive id
  for (const DetectedPrimitive& p : result.primitives) {
    const Primitive& f = p.fit.primitive;
    if (f.type == PrimitiveType::kPlane && std::abs(f.normal[2]) > 0.9999 &&
        std::abs(std::abs(f.offset) - 1.5) < 0.002 && !id_of.count(testing::kFloor))
      id_of[testing::kFloor] = p.id;
    if (f.type == PrimitiveType::kCylinder && std::abs(f.radius - 6) < 0.01 &&
        !id_of.count(testing::kWall))
      id_of[testing::kWall] = p.id;
    if (f.type == PrimitiveType::kCylinder && std::abs(f.radius - 0.4) < 0.001 &&
        !id_of.count(testing::kPipe))
      id_of[testing::kPipe] = p.id;
  }
  ASSERT_EQ(id_of.size(), 3u) << "floor, wall and pipe not all found";
  EXPECT_EQ(result.primitives[id_of[testing::kFloor] - 1].id, id_of[testing::kFloor]);
  // Labels agree with the truth: of each surface's returned cells most carry its id, and of the
  // points labelled with its id nearly all lie on it.
  testing::TempDir write_dir;
  {
    auto store = OpenArchive(s->archive, StoreOptions{}).value();
    const ScanInfo scan = ReadScans(*store).value().at(0);
    ASSERT_TRUE(WriteLabelsLayer(*store, scan, result.labels, "test").ok());
    EXPECT_TRUE(LabelsLayerComplete(*store, scan).value());
  }
  const auto labels = testing::ReadLayerCells(s->archive, kLabelsLayer, kLabelsChannel);
  std::map<int, std::uint64_t> cells, right;
  std::map<std::uint32_t, std::uint64_t> labelled, on;
  for (std::size_t i = 0; i < s->truth.size(); ++i) {
    if (!labels.present[i] || s->truth[i].outlier || s->truth[i].mixed) continue;
    const int surface = s->truth[i].surface;
    const auto id = static_cast<std::uint32_t>(labels.values[i]);
    ++cells[surface];
    if (id_of.count(surface) && id == id_of[surface]) ++right[surface];
    ++labelled[id];
    if (id_of.count(surface) && id == id_of[surface]) ++on[id];
  }
  for (const auto& [surface, id] : id_of) {
    EXPECT_GT(right[surface] * 10, cells[surface] * 8) << "surface " << surface;
    EXPECT_GT(on[id] * 100, labelled[id] * 99) << "surface " << surface;
  }
}

// The analytic scan as a structured E57 in which every returned cell has a second return 0.3 mm
// behind its first (the same surface) and every fifth one a third 2 m behind (a surface seen
// through a gap): cells holding several points, nearest first.
std::string WriteStackedE57(const std::string& path, const testing::AnalyticScanSpec& spec,
                            const std::vector<testing::AnalyticCell>& cells) {
  auto out = std::move(OutputFile::Open(path).value());
  E57FileWriter writer(*out);
  EXPECT_TRUE(writer.Begin().ok());
  E57ScanFields fields;
  fields.name = "stacked";
  fields.rows = spec.rows;
  fields.columns = spec.columns;
  fields.bounds = {-20, -20, -20, 20, 20, 20};
  EXPECT_TRUE(writer.BeginScan(fields).ok());
  for (std::uint32_t c = 0; c < spec.columns; ++c)
    for (std::uint32_t r = 0; r < spec.rows; ++r) {
      const testing::AnalyticCell& cell = cells[std::size_t{c} * spec.rows + r];
      if (!cell.returned) continue;
      const auto& m = cell.measured;
      const double range = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
      for (const double behind : {0.0, 0.0003, (c + r) % 5 == 0 ? 2.0 : -1.0}) {
        if (behind < 0) continue;
        E57Point p;
        for (int k = 0; k < 3; ++k)
          p.position[k] = m[k] * (range + behind) / range;
        p.intensity = 30000;
        p.row = r;
        p.column = c;
        EXPECT_TRUE(writer.Point(p).ok());
      }
    }
  EXPECT_TRUE(writer.EndScan().ok());
  EXPECT_TRUE(writer.Finish().ok());
  EXPECT_TRUE(out->Commit().ok());
  return path;
}

TEST(Detect, StackedPointsTakeTheirCellsPrimitiveOnlyWhenTheyLieOnIt) {
  testing::TempDir dir;
  testing::AnalyticScanSpec spec;  // 360 x 120
  const auto truth = testing::MakeAnalyticScan(spec);
  IngestOptions ingest;
  ingest.archive = dir.Sub("a");
  ingest.files = {WriteStackedE57(dir.Sub("s.e57"), spec, truth)};
  ingest.tile_size = 32;
  ingest.progress = ProgressMode::kNone;
  ASSERT_TRUE(Ingest(ingest, nullptr).ok());
  NormalsVisitor normals(5);
  VisitorJobOptions job;
  job.archive = ingest.archive;
  job.progress = ProgressMode::kNone;
  ASSERT_TRUE(RunVisitorJob(job, {&normals}, nullptr).ok());
  auto store = OpenRead(ingest.archive);
  const ScanInfo scan = ReadScans(*store).value().at(0);
  ASSERT_GT(scan.stats.stacked, 0u);
  auto tiles = SurfaceTiles::Open(*store, scan, 16u << 20).value();
  auto detected = DetectPrimitives(*tiles, {}, 64u << 20);
  ASSERT_TRUE(detected.ok()) << detected.status().ToString();
  std::uint64_t near_labelled = 0, near = 0, far_labelled = 0, far = 0;
  for (std::uint32_t t = 0; t < detected->labels.tile_count(); ++t) {
    const auto labels = detected->labels.Tile(t).value();
    if (labels.empty()) continue;
    const auto tile = tiles->Tile(t).value();
    for (std::size_t i = 1; i < tile->size(); ++i) {
      if (tile->cells[i] != tile->cells[i - 1]) continue;
      std::size_t first = i;
      while (first > 0 && tile->cells[first - 1] == tile->cells[i])
        --first;
      if (labels[first] == 0) continue;
      const auto norm = [](const Vec3& v) { return std::hypot(v[0], v[1], v[2]); };
      const double gap = norm(tile->positions[i]) - norm(tile->positions[first]);
      const bool is_far = gap > 1;
      (is_far ? far : near) += 1;
      if (labels[i] == labels[first]) (is_far ? far_labelled : near_labelled) += 1;
    }
  }
  ASSERT_GT(near, 1000u);
  ASSERT_GT(far, 100u);
  EXPECT_GT(near_labelled * 100, near * 95) << near_labelled << " of " << near;
  EXPECT_EQ(far_labelled, 0u);
}

TEST(Detect, RefusesABudgetBelowTheMapsOfATileAndItsNeighbours) {
  auto s = MakeScene();
  auto store = OpenRead(s->archive);
  const ScanInfo scan = ReadScans(*store).value().at(0);
  auto tiles = SurfaceTiles::Open(*store, scan, 16u << 20).value();
  const auto refused = DetectPrimitives(*tiles, {}, 9 * 8 * 32 * 32 - 1);
  EXPECT_EQ(refused.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(refused.status().message().find("a tile and its eight neighbours"), std::string::npos)
      << refused.status().message();
  EXPECT_NE(refused.status().message().find("--memory"), std::string::npos);
}

// The label and visit maps of the whole scan (8 bytes a point: 1.4 MB) do not fit a budget of a
// sixth of that: the tiles used least recently are packed, and the result is the same, primitive
// for primitive and label for label, as with room for all.
TEST(Detect, ABudgetTooSmallForTheWholeScansMapsGivesTheSameResult) {
  auto s = MakeScene();
  auto store = OpenRead(s->archive);
  const ScanInfo scan = ReadScans(*store).value().at(0);
  auto detect = [&](std::uint64_t budget) {
    auto tiles = SurfaceTiles::Open(*store, scan, 16u << 20).value();
    return DetectPrimitives(*tiles, {}, budget);
  };
  const auto roomy = detect(64u << 20);
  ASSERT_TRUE(roomy.ok()) << roomy.status().ToString();
  constexpr std::uint64_t kSmall = 240u << 10;
  ASSERT_LT(kSmall * 5, 8 * scan.stats.points);
  const auto small = detect(kSmall);
  ASSERT_TRUE(small.ok()) << small.status().ToString();
  EXPECT_EQ(roomy->stats.maps_packs, 0u);
  EXPECT_GT(small->stats.maps_packs, 0u);
  EXPECT_LE(small->stats.maps_peak_bytes, kSmall);
  EXPECT_GE(roomy->stats.maps_peak_bytes, 8 * scan.stats.points * 9 / 10);
  ASSERT_EQ(small->primitives.size(), roomy->primitives.size());
  for (std::size_t i = 0; i < roomy->primitives.size(); ++i) {
    const DetectedPrimitive &a = roomy->primitives[i], &b = small->primitives[i];
    EXPECT_EQ(a.points, b.points) << i;
    EXPECT_EQ(a.fit.primitive.type, b.fit.primitive.type) << i;
    EXPECT_EQ(a.fit.primitive.radius, b.fit.primitive.radius) << i;
    EXPECT_EQ(a.fit.primitive.offset, b.fit.primitive.offset) << i;
    EXPECT_EQ(a.fit.rms, b.fit.rms) << i;
  }
  ASSERT_EQ(small->labels.tile_count(), roomy->labels.tile_count());
  for (std::uint32_t t = 0; t < roomy->labels.tile_count(); ++t)
    EXPECT_EQ(small->labels.Tile(t).value(), roomy->labels.Tile(t).value()) << "tile " << t;
  EXPECT_LT(roomy->labels.packed_bytes(), 4 * scan.stats.points / 10);
}

// The floor, wall and pipe of the analytic scene among `primitives`, by surface: the primitive's
// index, or -1.
std::map<int, int> FindFloorWallPipe(const std::vector<DetectedPrimitive>& primitives) {
  std::map<int, int> found{{testing::kFloor, -1}, {testing::kWall, -1}, {testing::kPipe, -1}};
  for (std::size_t i = 0; i < primitives.size(); ++i) {
    const Primitive& f = primitives[i].fit.primitive;
    auto take = [&](int surface) {
      if (found[surface] < 0) found[surface] = static_cast<int>(i);
    };
    if (f.type == PrimitiveType::kPlane && std::abs(f.normal[2]) > 0.9999 &&
        std::abs(std::abs(f.offset) - 1.5) < 0.002)
      take(testing::kFloor);
    if (f.type == PrimitiveType::kCylinder && std::abs(f.radius - 6) < 0.01) take(testing::kWall);
    if (f.type == PrimitiveType::kCylinder && std::abs(f.radius - 0.4) < 0.001)
      take(testing::kPipe);
  }
  return found;
}

// Strips of 30 000 points (5 of the scene's 23 tile columns: growth stops at the end of their
// halos, the merge joins the pieces and deduplicates the halos' labels) run on 1 and on 2 threads
// give the same result, primitive for primitive and label for label; and the same surfaces as one
// strip over the whole scan, labelling as many of their points within 2 %.
TEST(Detect, StripsGiveTheSameResultOnOneAndTwoThreadsAndTheSameSurfacesAsOneStrip) {
  auto s = MakeScene();
  auto store = OpenRead(s->archive);
  const ScanInfo scan = ReadScans(*store).value().at(0);
  DetectOptions strips;
  strips.strip_points = 30'000;
  const DetectMemory memory{16u << 20, 8u << 20};
  const auto one = DetectPrimitives(*store, scan, strips, memory, 1);
  ASSERT_TRUE(one.ok()) << one.status().ToString();
  const auto two = DetectPrimitives(*store, scan, strips, memory, 2);
  ASSERT_TRUE(two.ok()) << two.status().ToString();
  const auto whole = DetectPrimitives(*store, scan, DetectOptions{}, memory, 2);
  ASSERT_TRUE(whole.ok()) << whole.status().ToString();
  EXPECT_GT(one->stats.regions, whole->stats.regions);  // the strips cut regions
  ASSERT_EQ(one->primitives.size(), two->primitives.size());
  for (std::size_t i = 0; i < one->primitives.size(); ++i) {
    const DetectedPrimitive &a = one->primitives[i], &b = two->primitives[i];
    EXPECT_EQ(a.points, b.points) << i;
    EXPECT_EQ(a.pieces.size(), b.pieces.size()) << i;
    EXPECT_EQ(a.fit.primitive.type, b.fit.primitive.type) << i;
    EXPECT_EQ(a.fit.primitive.radius, b.fit.primitive.radius) << i;
    EXPECT_EQ(a.fit.primitive.offset, b.fit.primitive.offset) << i;
  }
  for (std::uint32_t t = 0; t < one->labels.tile_count(); ++t)
    EXPECT_EQ(one->labels.Tile(t).value(), two->labels.Tile(t).value()) << "tile " << t;
  const auto in_strips = FindFloorWallPipe(one->primitives);
  const auto in_whole = FindFloorWallPipe(whole->primitives);
  for (const auto& [surface, index] : in_whole) {
    ASSERT_GE(index, 0) << "surface " << surface << " not found in one strip";
    ASSERT_GE(in_strips.at(surface), 0) << "surface " << surface << " not found in strips";
    const DetectedPrimitive& a = whole->primitives[index];
    const DetectedPrimitive& b = one->primitives[in_strips.at(surface)];
    EXPECT_NEAR(double(b.points), double(a.points), 0.02 * double(a.points)) << surface;
    EXPECT_GE(b.pieces.size(), a.pieces.size()) << surface;
  }
}

// Per primitive id: its labelled cells by the truth surface they lie on (outliers and mixed
// pixels left out), read back through the labels layer.
std::map<std::uint32_t, std::map<int, std::uint64_t>> CellsBySurface(const Scene& s,
                                                                     const DetectLabels& labels) {
  {
    auto store = OpenArchive(s.archive, StoreOptions{}).value();
    const ScanInfo scan = ReadScans(*store).value().at(0);
    EXPECT_TRUE(WriteLabelsLayer(*store, scan, labels, "test").ok());
  }
  const auto cells = testing::ReadLayerCells(s.archive, kLabelsLayer, kLabelsChannel);
  std::map<std::uint32_t, std::map<int, std::uint64_t>> by_surface;
  for (std::size_t i = 0; i < s.truth.size(); ++i) {
    if (!cells.present[i] || s.truth[i].outlier || s.truth[i].mixed || cells.values[i] == 0)
      continue;
    ++by_surface[static_cast<std::uint32_t>(cells.values[i])][s.truth[i].surface];
  }
  return by_surface;
}

// How many primitives lie mostly on each truth surface.
std::map<int, int> PrimitivesPerSurface(
    const std::map<std::uint32_t, std::map<int, std::uint64_t>>& by_surface) {
  std::map<int, int> count;
  for (const auto& [id, surfaces] : by_surface) {
    const auto most = std::max_element(surfaces.begin(), surfaces.end(),
                                       [](auto& a, auto& b) { return a.second < b.second; });
    ++count[most->first];
  }
  return count;
}

// Strips of 15 000 points (about two of the scene's 23 tile columns each, so the floor, the wall
// and the pipe each cross several borders): each strip grows into a tile column of its
// neighbours and the merge deduplicates the labels there, so each surface is one primitive, as
// in one strip, with no duplicate or false pieces beside it, and labels as many of its cells
// within 2 %.
TEST(Detect, ASurfaceAcrossStripBordersIsOnePrimitiveWithNoDuplicatePieces) {
  auto s = MakeScene();
  DetectOptions small;
  small.strip_points = 15'000;
  const DetectMemory memory{16u << 20, 8u << 20};
  DetectResult whole, strips;
  {
    auto store = OpenRead(s->archive);
    const ScanInfo scan = ReadScans(*store).value().at(0);
    ASSERT_GE(scan.stats.points / small.strip_points, 8u);
    auto one = DetectPrimitives(*store, scan, DetectOptions{}, memory, 2);
    ASSERT_TRUE(one.ok()) << one.status().ToString();
    auto cut = DetectPrimitives(*store, scan, small, memory, 2);
    ASSERT_TRUE(cut.ok()) << cut.status().ToString();
    whole = std::move(one).value();
    strips = std::move(cut).value();
  }
  const auto in_whole = CellsBySurface(*s, whole.labels);
  const auto in_strips = CellsBySurface(*s, strips.labels);
  EXPECT_EQ(PrimitivesPerSurface(in_strips), PrimitivesPerSurface(in_whole));
  EXPECT_EQ(strips.primitives.size(), whole.primitives.size());
  const auto a = FindFloorWallPipe(whole.primitives), b = FindFloorWallPipe(strips.primitives);
  for (const auto& [surface, index] : a) {
    ASSERT_GE(index, 0) << "surface " << surface;
    ASSERT_GE(b.at(surface), 0) << "surface " << surface << " not found in strips";
    const std::uint32_t id_whole = whole.primitives[index].id,
                        id_strips = strips.primitives[b.at(surface)].id;
    const double cells_whole = double(in_whole.at(id_whole).at(surface));
    EXPECT_NEAR(double(in_strips.at(id_strips).at(surface)), cells_whole, 0.02 * cells_whole)
        << "surface " << surface;
  }
  std::uint64_t pieces = 0;
  for (const DetectedPrimitive& p : strips.primitives)
    for (const DetectedPiece& piece : p.pieces) {
      EXPECT_GT(piece.points, 0u);
      pieces += piece.points;
    }
  EXPECT_EQ(pieces, strips.stats.points_labelled);  // no point counted twice
}

TEST(LabelsLayer, ARewriteReplacesTheTilesAndStaysComplete) {
  auto s = MakeScene();
  auto store = OpenArchive(s->archive, StoreOptions{}).value();
  const ScanInfo scan = ReadScans(*store).value().at(0);
  DetectLabels labels;
  std::vector<std::size_t> tile_sizes;
  {
    auto tiles = SurfaceTiles::Open(*store, scan, 16u << 20).value();
    labels = DetectLabels(tiles->grid().tile_count());
    for (std::uint32_t t = 0; t < tiles->grid().tile_count(); ++t) {
      const auto tile = tiles->Tile(t).value();
      tile_sizes.push_back(tile ? tile->size() : 0);
      labels.Set(t, std::vector<std::uint32_t>(tile_sizes.back(), 7u));
    }
  }
  EXPECT_FALSE(LabelsLayerComplete(*store, scan).value());
  ASSERT_TRUE(WriteLabelsLayer(*store, scan, labels, "first").ok());
  for (std::uint32_t t = 0; t < labels.tile_count(); ++t)
    labels.Set(t, std::vector<std::uint32_t>(tile_sizes[t], 3u));
  ASSERT_TRUE(WriteLabelsLayer(*store, scan, labels, "second").ok());
  EXPECT_TRUE(LabelsLayerComplete(*store, scan).value());
  store.reset();
  const auto read = testing::ReadLayerCells(s->archive, kLabelsLayer, kLabelsChannel);
  std::size_t present = 0;
  for (std::size_t i = 0; i < read.present.size(); ++i)
    if (read.present[i]) {
      ++present;
      EXPECT_EQ(read.values[i], 3.0f);
    }
  EXPECT_EQ(present, scan.stats.points);
  const DetectLabels wrong(1);
  auto again = OpenArchive(s->archive, StoreOptions{}).value();
  EXPECT_EQ(WriteLabelsLayer(*again, scan, wrong, "x").code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace asbuilt
