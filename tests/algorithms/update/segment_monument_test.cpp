// Segmentation of the simulator's damaged monument (issue 22's scene) against its truth: the
// archive made as a user makes it (`asbuilt simulate`, `ingest`, `mesh`, `distance` as child
// processes), the sector read from it (the façade and the terrace top, the ground left out: K of
// the ground is its distance to the monument, metres, and would join the ramp), and the regions
// of the contour and of the threshold baseline scored by IoU against the true damaged cells (the
// labels file's cells of each damage object).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "algorithms/update/discrete_contour.hpp"
#include "algorithms/update/region_layer.hpp"
#include "algorithms/update/region_mesh.hpp"
#include "algorithms/update/sector_mesh.hpp"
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
  m.seconds[stage] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(result.exit_code, 0) << stage << ": " << result.err;
}

void MakeMonument(Monument& m, const std::string& grid) {
  m.archive = m.dir.Sub("a");
  const std::string ptx = m.dir.Sub("m.ptx"), truth = m.dir.Sub("t.json"),
                    labels = m.dir.Sub("l.bin"), model = m.dir.Sub("s.off");
  ASSERT_NO_FATAL_FAILURE(Run({"simulate", "--scene", "monument-damaged", "--stations", "1",
                               "--grid", grid, "-o", ptx, "--truth", truth, "--labels", labels,
                               "--model-out", model, "--quiet"},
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

TEST(SegmentMonument, ContourAndThresholdFindTheBreachCavityAndRamp) {
  Monument m;
  ASSERT_NO_FATAL_FAILURE(MakeMonument(m, "720x360"));
  double read_seconds = 0;
  const SectorMesh s = ReadSector(m, &read_seconds);
  ContourParams params;
  params.band = getenv("BAND") ? atof(getenv("BAND")) : 0.01;
  const double threshold = 0.546 * params.band;
  auto start = std::chrono::steady_clock::now();
  const auto baseline = SegmentByThreshold(s, threshold, 20);
  const double baseline_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(baseline.ok()) << baseline.status().ToString();
  start = std::chrono::steady_clock::now();
  const auto seeds = ThresholdComponents(s, threshold, 20, nullptr);
  const auto contour = SegmentByContour(s, seeds, params);
  const double contour_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(contour.ok()) << contour.status().ToString();
  const auto iou_contour = Score(m, s, *contour), iou_baseline = Score(m, s, *baseline);
  std::printf("sector: %zu vertices, %zu triangles, read in %.3f s; regions: contour %zu "
              "(%.3f s), threshold %zu (%.3f s)\n",
              s.size(), s.mesh.triangles.size(), read_seconds, contour->regions.size(),
              contour_seconds, baseline->regions.size(), baseline_seconds);
  for (const auto& r : contour->regions)
    std::printf("  contour region %u: %zu vertices, %u iterations, converged %d\n", r.id,
                r.vertices.size(), r.iterations, r.converged);
  if (getenv("PICTURE")) {
    std::map<std::uint64_t, std::pair<std::uint32_t,double>> found;
    const auto& seg = getenv("BASE") ? *baseline : *contour;
    for (std::uint32_t v = 0; v < s.size(); ++v)
      found[std::uint64_t{s.cell[v].column} * m.rows + s.cell[v].row] = {seg.region[v], s.k[v]};
    for (const Damage& d : m.damage) {
      std::uint32_t c0 = 1u << 30, c1 = 0, r0 = 1u << 30, r1 = 0;
      for (auto c : d.cells) { std::uint32_t col = c / m.rows, row = c % m.rows; c0 = std::min(c0, col); c1 = std::max(c1, col); r0 = std::min(r0, row); r1 = std::max(r1, row);} 
      std::printf("%s\n", d.name.c_str());
      for (std::uint32_t row = r0 - 2; row <= r1 + 2; ++row) {
        for (std::uint32_t col = c0 - 2; col <= c1 + 2; ++col) {
          const std::uint64_t c = std::uint64_t{col} * m.rows + row;
          const bool t = d.cells.count(c); auto it = found.find(c);
          const bool r = it != found.end() && it->second.first != 0;
          char ch = t && r ? '#' : t ? 'o' : r ? '+' : it == found.end() ? ' ' : '.';
          std::printf("%c", ch);
        }
        std::printf("   ");
        for (std::uint32_t col = c0 - 2; col <= c1 + 2; ++col) {
          auto it = found.find(std::uint64_t{col} * m.rows + row);
          double k = it == found.end() ? 0 : std::abs(it->second.second);
          std::printf("%c", it == found.end() ? ' ' : k < 0.01 ? '.' : k < 0.0546 ? ':' : k < 0.2 ? 'x' : 'X');
        }
        std::printf("\n");
      }
    }
  }
  for (const Damage& d : m.damage) {
    std::printf("  %-7s %4zu cells: IoU contour %.3f, threshold %.3f\n", d.name.c_str(),
                d.cells.size(), iou_contour.at(d.name), iou_baseline.at(d.name));
    EXPECT_GE(iou_contour.at(d.name), 0.9) << d.name;
    EXPECT_GE(iou_contour.at(d.name), iou_baseline.at(d.name) - 0.02) << d.name;
  }
}

}  // namespace
}  // namespace asbuilt
