// Fitting and snapping the pipes of the simulated pipe rack (seed 000 §5.2) against the
// simulator's truth: each pipe's visible cells (from the labels file) seed a cylinder fit on the
// archive's mesh; the truth gives radius, axis and standard size (in the pipe's name).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>

#include "algorithms/grid_mesh.hpp"
#include "algorithms/region_growing.hpp"
#include "storage/archive_meta.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"
#include "tools/simulator/labels_file.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::SimulateScan;

TEST(PipeFit, SimulatedPipeRackPipesFitWithinAMillimetreAndSnapToTheirSizes) {
  testing::TempDir dir;
  ASSERT_EQ(SimulateScan(dir, {.scene = "pipe-rack", .grid = "2048x1024", .visitors = {"mesh"}})
                .exit_code,
            0);
  std::ifstream truth_file(dir.Sub("t.json"));
  const auto truth = nlohmann::json::parse(truth_file);
  const auto labels = sim::ReadLabelsFile(dir.Sub("l.bin")).value().at(0);
  // Visible, clean cells of each object.
  std::map<int, std::vector<CellCoord>> cells;
  for (std::uint32_t c = 0; c < labels.columns; ++c)
    for (std::uint32_t r = 0; r < labels.rows; ++r) {
      const std::int32_t label = labels.labels[std::size_t{c} * labels.rows + r];
      if (label < 0 || (label & (3 << 29))) continue;
      cells[label].push_back({c, r});
    }
  StoreOptions read;
  read.read_only = true;
  auto store = OpenArchive(dir.Sub("a"), read).value();
  const ScanInfo scan = ReadScans(*store).value().at(0);
  auto view = MeshView::Open(*store, scan, "mesh", 256u << 20).value();
  // World ← scanner of the station (the truth is in the world frame).
  const auto& m = scan.pose;
  int pipes = 0, radius_ok = 0, axis_ok = 0, snapped_right = 0;
  double free_error = 0, snapped_error = 0;  // summed axis angles where the snap is right
  for (const auto& object : truth["scene"]["objects"]) {
    if (object.value("role", "") != "pipe") continue;
    const int id = object["id"];
    if (cells[id].size() < 300) continue;  // too little of it in view to judge
    const std::string name = object["name"];
    const bool jis = name.find("A pipe") != std::string::npos;
    GrowOptions options;
    options.type = PrimitiveType::kCylinder;
    options.grow = false;
    options.snap = SnapOptions{jis ? PipeFamily::kJis : PipeFamily::kAsme, 0.003};
    auto fit = GrowRegion(*view, cells[id], options);
    ASSERT_TRUE(fit.ok()) << name << ": " << fit.status().ToString();
    ++pipes;
    const double radius = object["radius"];
    std::array<double, 3> s = object["start"], e = object["end"];
    std::array<double, 3> axis{e[0] - s[0], e[1] - s[1], e[2] - s[2]};
    const double length = std::hypot(axis[0], axis[1], axis[2]);
    for (double& a : axis)
      a /= length;
    auto angle_to_truth = [&](const Primitive& p) {
      const auto& d = p.axis_dir;  // scanner frame → world by the pose's rotation
      const double w[3] = {m[0] * d[0] + m[1] * d[1] + m[2] * d[2],
                           m[4] * d[0] + m[5] * d[1] + m[6] * d[2],
                           m[8] * d[0] + m[9] * d[1] + m[10] * d[2]};
      return std::acos(std::min(1.0, std::abs(w[0] * axis[0] + w[1] * axis[1] + w[2] * axis[2])));
    };
    ASSERT_TRUE(fit->snapped.has_value()) << name;
    const SnappedFit& snapped = *fit->snapped;
    radius_ok += std::abs(snapped.free.primitive.radius - radius) <= 0.001;
    const double free_angle = angle_to_truth(snapped.free.primitive);
    axis_ok += free_angle <= 0.5 * std::numbers::pi / 180;
    // The true size: the catalogue's diameter the scene was built with (branch pipes do not
    // carry the size in their names).
    if (snapped.standard && std::abs(snapped.standard->outer_diameter / 2 - radius) < 0.0005) {
      ++snapped_right;
      free_error += free_angle;
      snapped_error += angle_to_truth(snapped.snapped->primitive);
    }
  }
  ASSERT_GE(pipes, 8);
  EXPECT_GE(radius_ok * 100, pipes * 95) << radius_ok << " of " << pipes;
  EXPECT_GE(axis_ok * 100, pipes * 95) << axis_ok << " of " << pipes;
  EXPECT_GE(snapped_right * 100, pipes * 95) << snapped_right << " of " << pipes;
  EXPECT_LT(snapped_error, free_error) << "the constrained refit should improve the axes";
}

}  // namespace
}  // namespace asbuilt
