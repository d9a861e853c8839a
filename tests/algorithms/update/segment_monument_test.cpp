// Segmentation of the simulator's damaged monument (issue 22's scene) against its truth: the
// archive made as a user makes it (`asbuilt simulate`, `ingest`, `mesh`, `distance` as child
// processes), the sector read from it (the façade and the terrace top, the ground left out: K of
// the ground is its distance to the monument, metres, and would join the ramp), and the regions
// of the contour and of the threshold baseline scored by IoU against the true damaged cells (the
// labels file's cells of each damage object).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "algorithms/update/discrete_contour.hpp"
#include "algorithms/update/region_layer.hpp"
#include "algorithms/update/region_mesh.hpp"
#include "algorithms/update/sector_mesh.hpp"
#include "engine/tiles/scan_reader.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/temp_dir.hpp"
#include "tools/simulator/labels_file.hpp"

namespace asbuilt {
namespace {

using testing::RunCommand;
using testing::TempDir;

// The monument's lowest façade and the terrace top above it, in the world frame.
constexpr std::array<double, 6> kFacadeBox{-15, -19.5, 0.03, 15, -12.5, 2.5};

struct Damage {
  std::string name;
  std::uint32_t id = 0;
  std::set<std::uint64_t> cells;  // column · rows + row
};

struct Monument {
  TempDir dir;
  std::string archive;
  std::uint32_t columns = 0, rows = 0;
  std::vector<Damage> damage;
  std::map<std::string, double> seconds;
};

void Run(const std::vector<std::string>& args, Monument& m, const std::string& stage) {
  std::vector<std::string> argv{ASBUILT_CLI};
  argv.insert(argv.end(), args.begin(), args.end());
  const auto start = std::chrono::steady_clock::now();
  const auto result = RunCommand(argv);
  m.seconds[stage] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(result.exit_code, 0) << stage << ": " << result.err;
}

void MakeMonument(Monument& m, const std::string& grid) {
  m.archive = m.dir.Sub("a");
  const std::string ptx = m.dir.Sub("m.ptx"), truth = m.dir.Sub("t.json"),
                    labels = m.dir.Sub("l.bin"), model = m.dir.Sub("s.off");
  ASSERT_NO_FATAL_FAILURE(
      Run({"simulate", "--scene", "monument-damaged", "--stations", "1", "--grid", grid, "-o", ptx,
           "--truth", truth, "--labels", labels, "--model-out", model, "--quiet"},
          m, "simulate"));
  ASSERT_NO_FATAL_FAILURE(Run({"ingest", m.archive, ptx, "--quiet"}, m, "ingest"));
  ASSERT_NO_FATAL_FAILURE(Run({"mesh", m.archive, "--quiet"}, m, "mesh"));
  ASSERT_NO_FATAL_FAILURE(
      Run({"distance", m.archive, "--scan", "0", "--model", model, "--quiet"}, m, "distance"));
  std::ifstream in(truth);
  const nlohmann::json doc = nlohmann::json::parse(in);
  const auto scans = sim::ReadLabelsFile(labels);
  ASSERT_TRUE(scans.ok()) << scans.status().ToString();
  const sim::LabelsScan& scan = scans->at(0);
  m.columns = scan.columns;
  m.rows = scan.rows;
  for (const auto& d : doc.at("damage")) {
    Damage damage{d.at("name").get<std::string>(), d.at("id").get<std::uint32_t>(), {}};
    for (std::size_t i = 0; i < scan.labels.size(); ++i) {
      const std::int32_t label = scan.labels[i];
      if (label < 0 || (label & (1 << 30)) != 0) continue;  // no return; outlier
      if (static_cast<std::uint32_t>(label & ~(1 << 29)) == damage.id) damage.cells.insert(i);
    }
    ASSERT_EQ(damage.cells.size(), d.at("cells").at(0).get<std::size_t>()) << damage.name;
    m.damage.push_back(std::move(damage));
  }
}

SectorMesh ReadSector(const Monument& m, double* seconds) {
  auto store = OpenArchive(m.archive, {.read_only = true}).value();
  const auto scans = ReadScans(*store).value();
  SectorMeshOptions options;
  options.box = kFacadeBox;
  const auto start = std::chrono::steady_clock::now();
  auto sector = ReadSectorMesh(*store, {scans.at(0)}, options);
  *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_TRUE(sector.ok()) << sector.status().ToString();
  return std::move(sector).value();
}

// The IoU of each damage against the region that overlaps it most.
std::map<std::string, double> Score(const Monument& m, const SectorMesh& s,
                                    const Segmentation& seg) {
  std::map<std::uint32_t, std::set<std::uint64_t>> regions;
  for (std::uint32_t v = 0; v < s.size(); ++v)
    if (seg.region[v] != 0)
      regions[seg.region[v]].insert(std::uint64_t{s.cell[v].column} * m.rows + s.cell[v].row);
  std::map<std::string, double> iou;
  for (const Damage& d : m.damage) {
    double best = 0;
    for (const auto& [id, cells] : regions) {
      std::size_t both = 0;
      for (const std::uint64_t c : cells)
        both += d.cells.count(c);
      best = std::max(best, static_cast<double>(both) /
                                static_cast<double>(cells.size() + d.cells.size() - both));
    }
    iou[d.name] = best;
  }
  return iou;
}

// The contour's parameters for the simulator: its range noise is 0.5 mm + 0.1 mm/m and the scan
// is registered exactly, so the band of K that is error, not change, is 1 cm (the seed's 0.1 m
// was its data's registration and modelling error, Fig 4.5b); the baseline cuts at the same
// |K| where f_ex = 0.5.
ContourParams Params() {
  ContourParams p;
  p.band = 0.01;
  return p;
}
double Threshold() {
  return 0.546 * Params().band;
}

class SegmentMonument : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    monument_ = new Monument;
    MakeMonument(*monument_, "720x360");
  }
  static void TearDownTestSuite() {
    delete monument_;
    monument_ = nullptr;
  }
  void SetUp() override {
    if (HasFatalFailure() || monument_->damage.size() != 3) GTEST_SKIP() << "no monument";
  }
  static Monument* monument_;
};
Monument* SegmentMonument::monument_ = nullptr;

void ExpectBothScore(const Monument& m, const std::string& label) {
  double read_seconds = 0;
  const SectorMesh s = ReadSector(m, &read_seconds);
  auto start = std::chrono::steady_clock::now();
  const auto baseline = SegmentByThreshold(s, Threshold(), 20);
  const double baseline_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(baseline.ok()) << baseline.status().ToString();
  start = std::chrono::steady_clock::now();
  const auto seeds = ThresholdComponents(s, Threshold(), 20, nullptr);
  const auto contour = SegmentByContour(s, seeds, Params());
  const double contour_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(contour.ok()) << contour.status().ToString();
  EXPECT_EQ(contour->regions.size(), 3u);
  EXPECT_EQ(baseline->regions.size(), 3u);
  const auto iou_contour = Score(m, s, *contour), iou_baseline = Score(m, s, *baseline);
  std::printf(
      "%s: simulate %.2f s, ingest %.2f s, mesh %.2f s, distance %.2f s; sector %zu "
      "vertices, %zu triangles, read in %.3f s; contour %.3f s, threshold %.3f s\n",
      label.c_str(), m.seconds.at("simulate"), m.seconds.at("ingest"), m.seconds.at("mesh"),
      m.seconds.at("distance"), s.size(), s.mesh.triangles.size(), read_seconds, contour_seconds,
      baseline_seconds);
  for (const auto& r : contour->regions) {
    std::printf("  contour region %u: %zu vertices, %u iterations, %s\n", r.id, r.vertices.size(),
                r.iterations, r.converged ? "converged" : "stopped at max iterations");
    EXPECT_TRUE(r.converged);
  }
  for (const Damage& d : m.damage) {
    std::printf("  %-7s %5zu cells: IoU contour %.3f, threshold %.3f\n", d.name.c_str(),
                d.cells.size(), iou_contour.at(d.name), iou_baseline.at(d.name));
    EXPECT_GE(iou_contour.at(d.name), 0.9) << d.name;
    // The baseline gains where K is clean: the simulator's damage has sharp rims and no
    // drop-outs, so a cut at the contour's own stopping |K| is all but the truth; the contour
    // must not lose more than a couple of rim cells to it.
    EXPECT_GE(iou_contour.at(d.name), iou_baseline.at(d.name) - 0.02) << d.name;
  }
}

TEST_F(SegmentMonument, ContourAndThresholdFindTheBreachCavityAndRamp) {
  ExpectBothScore(*monument_, "720x360");
}

// A box's sector is the whole scan's sector cropped to the triangles with three corners in the
// box — the same vertices in the same order, the same triangles, handles, cells, K and normals —
// read from fewer mesh tiles (only those near the box, not the scan's).
TEST_F(SegmentMonument, SectorOfABoxIsTheWholeSectorCroppedFromItsTilesOnly) {
  auto store = OpenArchive(monument_->archive, {.read_only = true}).value();
  const auto scans = ReadScans(*store).value();
  auto whole = ReadSectorMesh(*store, {scans.at(0)}, {});
  ASSERT_TRUE(whole.ok()) << whole.status().ToString();
  SectorMeshOptions options;
  options.box = kFacadeBox;
  auto boxed = ReadSectorMesh(*store, {scans.at(0)}, options);
  ASSERT_TRUE(boxed.ok()) << boxed.status().ToString();
  const auto& b = kFacadeBox;
  auto inside = [&](const std::array<double, 3>& p) {
    return p[0] >= b[0] && p[1] >= b[1] && p[2] >= b[2] && p[0] <= b[3] && p[1] <= b[4] &&
           p[2] <= b[5];
  };
  std::vector<std::array<std::uint32_t, 3>> kept;
  std::vector<char> used(whole->size(), 0);
  for (const auto& t : whole->mesh.triangles)
    if (inside(whole->mesh.vertices[t[0]]) && inside(whole->mesh.vertices[t[1]]) &&
        inside(whole->mesh.vertices[t[2]])) {
      kept.push_back(t);
      used[t[0]] = used[t[1]] = used[t[2]] = 1;
    }
  std::vector<std::uint32_t> number(whole->size(), UINT32_MAX);
  std::vector<std::uint32_t> order;
  for (std::uint32_t v = 0; v < whole->size(); ++v)
    if (used[v]) {
      number[v] = static_cast<std::uint32_t>(order.size());
      order.push_back(v);
    }
  for (auto& t : kept)
    for (auto& v : t)
      v = number[v];
  ASSERT_EQ(boxed->size(), order.size());
  EXPECT_EQ(boxed->mesh.triangles, kept);
  std::size_t differ = 0;
  for (std::uint32_t i = 0; i < order.size(); ++i) {
    const std::uint32_t v = order[i];
    differ += boxed->mesh.vertices[i] != whole->mesh.vertices[v] ||
              !(boxed->handle[i] == whole->handle[v]) || boxed->cell[i] != whole->cell[v] ||
              boxed->k[i] != whole->k[v] || boxed->scan[i] != whole->scan[v];
  }
  EXPECT_EQ(differ, 0u);
  TriangleMesh cropped;
  cropped.triangles = kept;
  for (const std::uint32_t v : order)
    cropped.vertices.push_back(whole->mesh.vertices[v]);
  EXPECT_EQ(boxed->normal, VertexNormals(cropped));
  EXPECT_GT(boxed->mesh.triangles.size(), 1000u);
  EXPECT_LT(boxed->mesh_tiles_read, whole->mesh_tiles_read / 2)
      << "the box read " << boxed->mesh_tiles_read << " of " << whole->mesh_tiles_read
      << " mesh tiles";
  std::printf("sector: whole %zu triangles from %llu mesh tiles, box %zu from %llu\n",
              whole->mesh.triangles.size(), static_cast<unsigned long long>(whole->mesh_tiles_read),
              boxed->mesh.triangles.size(),
              static_cast<unsigned long long>(boxed->mesh_tiles_read));
}

// Lobregt & Viergever's own filter h = (−0.5, 1, −0.5) (sum 0: a circle feels no internal force)
// in place of the seed's printed (−0.5, 1, 0.5): the same regions.
TEST_F(SegmentMonument, ContourWithLobregtViergeversFilter) {
  const Monument& m = *monument_;
  double seconds = 0;
  const SectorMesh s = ReadSector(m, &seconds);
  ContourParams params = Params();
  params.filter = {-0.5, 1, -0.5};
  const auto contour =
      SegmentByContour(s, ThresholdComponents(s, Threshold(), 20, nullptr), params);
  ASSERT_TRUE(contour.ok()) << contour.status().ToString();
  const auto iou = Score(m, s, *contour);
  for (const Damage& d : m.damage) {
    std::printf("  %-7s L&V filter: IoU %.3f\n", d.name.c_str(), iou.at(d.name));
    EXPECT_GE(iou.at(d.name), 0.9) << d.name;
  }
}

// One seed pixel per damage (the middle of its true cells, as a pick on the image gives).
TEST_F(SegmentMonument, ContourFromOnePixelPerDamage) {
  const Monument& m = *monument_;
  double seconds = 0;
  const SectorMesh s = ReadSector(m, &seconds);
  std::vector<std::vector<std::uint32_t>> seeds;
  for (const Damage& d : m.damage) {
    double column = 0, row = 0;
    for (const std::uint64_t c : d.cells) {
      column += static_cast<double>(c / m.rows);
      row += static_cast<double>(c % m.rows);
    }
    const auto n = static_cast<double>(d.cells.size());
    const CellRect pixel{
        static_cast<std::uint32_t>(column / n), static_cast<std::uint32_t>(row / n),
        static_cast<std::uint32_t>(column / n) + 1, static_cast<std::uint32_t>(row / n) + 1};
    seeds.push_back(VerticesInCells(s, 0, pixel));
    ASSERT_EQ(seeds.back().size(), 1u) << d.name;
  }
  const auto contour = SegmentByContour(s, seeds, Params());
  ASSERT_TRUE(contour.ok()) << contour.status().ToString();
  const auto iou = Score(m, s, *contour);
  for (const Damage& d : m.damage) {
    std::printf("  %-7s from one pixel: IoU %.3f\n", d.name.c_str(), iou.at(d.name));
    EXPECT_GE(iou.at(d.name), 0.9) << d.name;
  }
  const auto patches = ExtractRegionMesh(s, contour->region);
  ASSERT_TRUE(patches.ok()) << patches.status().ToString();
  ASSERT_EQ(patches->size(), 3u);
  // Seeds in truth order: breach, cavity (removed), ramp (added).
  EXPECT_EQ((*patches)[0].side, RegionSide::kRemoved);
  EXPECT_EQ((*patches)[1].side, RegionSide::kRemoved);
  EXPECT_EQ((*patches)[2].side, RegionSide::kAdded);
  EXPECT_LT((*patches)[0].peak_k, -0.5);  // the notch is 1.6 m deep (the top of terrace 1 nearer)
  EXPECT_NEAR((*patches)[1].peak_k, -0.6, 0.05);  // the hemisphere's radius
  // The cavity's patch: the hemisphere's area seen, 2πr² at most.
  EXPECT_GT((*patches)[1].area, 1.5);
  EXPECT_LT((*patches)[1].area, 2 * M_PI * 0.36 * 1.05);
  // A pixel on the intact façade next to the cavity: nothing to segment.
  const CellRect facade{seeds[1].empty() ? 0 : s.cell[seeds[1][0]].column + 25,
                        s.cell[seeds[1][0]].row, s.cell[seeds[1][0]].column + 26,
                        s.cell[seeds[1][0]].row + 1};
  const auto flat = SegmentByContour(s, {VerticesInCells(s, 0, facade)}, Params());
  EXPECT_EQ(flat.status().code(), StatusCode::kBadInput) << flat.status().ToString();
}

// The regions layer: one id per point, the sector's regions; an interrupted write resumes.
TEST_F(SegmentMonument, RegionLayerHoldsTheRegionsAndResumes) {
  const Monument& m = *monument_;
  double seconds = 0;
  const SectorMesh s = ReadSector(m, &seconds);
  const auto seg = SegmentByContour(s, ThresholdComponents(s, Threshold(), 20, nullptr), Params());
  ASSERT_TRUE(seg.ok());
  std::uint64_t labelled = 0;
  for (const std::uint32_t r : seg->region)
    labelled += r != 0 ? 1 : 0;
  auto store = OpenArchive(m.archive, {}).value();
  const ScanInfo scan = ReadScans(*store).value().at(0);
  std::atomic<bool> cancel{false};
  RegionLayerOptions options;
  options.parameters = "test regions";
  options.cancel = &cancel;
  options.progress = [&](std::uint64_t done, std::uint64_t) {
    if (done == 4) cancel = true;
  };
  EXPECT_EQ(WriteRegionLayer(*store, scan, s, seg->region, options).status().code(),
            StatusCode::kCancelled);
  cancel = false;
  options.progress = nullptr;
  const auto resumed = WriteRegionLayer(*store, scan, s, seg->region, options);
  ASSERT_TRUE(resumed.ok()) << resumed.status().ToString();
  EXPECT_GE(resumed->tiles_resumed, 1u);
  EXPECT_LT(resumed->tiles_resumed, resumed->tiles);
  // Read back: every point's id is its vertex's region.
  auto reader = ScanReader::Open(*store, scan, {}).value();
  const LayerInfo layer = reader->RequireLayer(kRegionsLayer, LayerKind::kValues).value();
  std::map<std::uint64_t, std::uint32_t> stored;
  std::uint64_t nonzero = 0;
  for (std::uint16_t row = 0; row < reader->grid().tile_rows(); ++row)
    for (std::uint16_t col = 0; col < reader->grid().tile_cols(); ++col) {
      const auto points = reader->ReadPoints({row, col}).value();
      if (!points) continue;
      const auto tile =
          reader->ReadValues(layer, {row, col}, static_cast<std::uint32_t>(points->size()));
      ASSERT_TRUE(tile.ok()) << tile.status().ToString();
      const auto& ids = std::get<std::vector<std::uint32_t>>(tile->Find(kRegionChannel)->values);
      for (std::uint32_t i = 0; i < ids.size(); ++i) {
        nonzero += ids[i] != 0 ? 1 : 0;
        stored[VertexHandle{{row, col}, i}.Key()] = ids[i];
      }
    }
  EXPECT_EQ(nonzero, labelled);
  for (std::uint32_t v = 0; v < s.size(); ++v)
    ASSERT_EQ(stored.at(s.handle[v].Key()), seg->region[v]) << v;
}

// The same at four times the cells (1440 × 720).
TEST(SlowSegmentMonument, ContourAndThresholdAtALargerGrid) {
  Monument m;
  ASSERT_NO_FATAL_FAILURE(MakeMonument(m, "1440x720"));
  ExpectBothScore(m, "1440x720");
}

}  // namespace
}  // namespace asbuilt
