// The library entry point of seeded fits (algorithms/region_growing.hpp FitSurfaceFromSeed) on
// the simulated pipe rack against the simulator's truth: one growth algorithm over the lattice
// (stored normals) and over the mesh (one-ring normals) gives the same surface for the same seed,
// and `auto` tells the pipes from the walls over the lattice.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>

#include "algorithms/region_growing.hpp"
#include "index/projection.hpp"
#include "storage/archive_meta.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"
#include "tools/simulator/labels_file.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::SimulateScan;

constexpr double kDegree = std::numbers::pi / 180;

double Dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// The pipe rack at 1448 × 724 with its mesh and normals, the truth, and the clean visible cells
// of each object.
struct Rack {
  testing::TempDir dir;
  nlohmann::json objects;
  std::map<int, std::vector<CellCoord>> cells;
  std::unique_ptr<TileStore> store;
  ScanInfo scan;
};

std::unique_ptr<Rack> MakeRack() {
  auto rack = std::make_unique<Rack>();
  const testing::TempDir& d = rack->dir;
  EXPECT_EQ(
      SimulateScan(d, {.scene = "pipe-rack", .grid = "1448x724", .visitors = {"mesh", "normals"}})
          .exit_code,
      0);
  std::ifstream truth_file(d.Sub("t.json"));
  rack->objects = nlohmann::json::parse(truth_file)["scene"]["objects"];
  const auto labels = sim::ReadLabelsFile(d.Sub("l.bin")).value().at(0);
  for (std::uint32_t c = 0; c < labels.columns; ++c)
    for (std::uint32_t r = 0; r < labels.rows; ++r) {
      const std::int32_t label = labels.labels[std::size_t{c} * labels.rows + r];
      if (label >= 0 && !(label & (3 << 29))) rack->cells[label].push_back({c, r});
    }
  StoreOptions read;
  read.read_only = true;
  rack->store = OpenArchive(d.Sub("a"), read).value();
  rack->scan = ReadScans(*rack->store).value().at(0);
  return rack;
}

// The object's cells within `half` cells of its middle one (the middle row of its middle column,
// away from its silhouette).
std::vector<CellCoord> MiddleSeed(const std::vector<CellCoord>& own, int half) {
  std::vector<CellCoord> column;
  for (const CellCoord& c : own)
    if (c.column == own[own.size() / 2].column) column.push_back(c);
  const CellCoord middle = column[column.size() / 2];
  std::vector<CellCoord> seed;
  for (const CellCoord& c : own)
    if (std::abs(int(c.column) - int(middle.column)) <= half &&
        std::abs(int(c.row) - int(middle.row)) <= half)
      seed.push_back(c);
  return seed;
}

Result<SurfaceFit> Fit(const Rack& rack, const std::vector<CellCoord>& seed, GrowOver over,
                       std::optional<PrimitiveType> type) {
  SurfaceFitOptions options;
  options.type = type;
  options.over = over;
  options.angle_tolerance_degrees = 20;  // as `asbuilt fit`
  return FitSurfaceFromSeed(*rack.store, rack.scan, seed, options);
}

// Distance between the axis lines of two cylinders at a's axis point.
double AxisOffset(const Primitive& a, const Primitive& b) {
  const Vec3 d{a.axis_point[0] - b.axis_point[0], a.axis_point[1] - b.axis_point[1],
               a.axis_point[2] - b.axis_point[2]};
  const double h = Dot(d, b.axis_dir);
  return std::sqrt(std::max(0.0, Dot(d, d) - h * h));
}

TEST(FitSurface, LatticeAndMeshGrowTheSamePipeCylinderFromTheSameSeed) {
  auto rack = MakeRack();
  int pipes = 0;
  for (const auto& object : rack->objects) {
    if (object.value("role", "") != "pipe") continue;
    const auto& own = rack->cells[object["id"].get<int>()];
    if (own.size() < 300) continue;
    const auto seed = MiddleSeed(own, 3);
    auto lattice = Fit(*rack, seed, GrowOver::kLattice, PrimitiveType::kCylinder);
    auto mesh = Fit(*rack, seed, GrowOver::kMesh, PrimitiveType::kCylinder);
    ASSERT_TRUE(lattice.ok()) << lattice.status().ToString();
    ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
    EXPECT_EQ(lattice->over, GrowOver::kLattice);
    EXPECT_EQ(mesh->over, GrowOver::kMesh);
    ++pipes;
    const Primitive &a = lattice->fit.primitive, &b = mesh->fit.primitive;
    // One algorithm, two neighbourhoods: the regions differ by the mesh's and the lattice's
    // notions of a usable point (one-ring against stored normals) at the region's rim only.
    const std::string name = object["name"];
    EXPECT_LE(std::abs(a.radius - b.radius), 0.00025) << name;
    EXPECT_LE(std::acos(std::min(1.0, std::abs(Dot(a.axis_dir, b.axis_dir)))), 0.1 * kDegree)
        << name;
    EXPECT_LE(AxisOffset(a, b), 0.00025) << name;
    EXPECT_NEAR(a.radius, object["radius"].get<double>(), 0.001) << name;
    EXPECT_GT(2 * mesh->vertices.size(), lattice->vertices.size()) << name;
    EXPECT_GT(2 * lattice->vertices.size(), mesh->vertices.size()) << name;
  }
  ASSERT_GE(pipes, 8);
}

TEST(FitSurface, AutoOverTheLatticeTakesPipesForCylindersAndWallsForPlanes) {
  auto rack = MakeRack();
  int pipes = 0, walls = 0;
  for (const auto& object : rack->objects) {
    const std::string role = object.value("role", "");
    if (role != "pipe" && role != "wall" && role != "floor") continue;
    const auto& own = rack->cells[object["id"].get<int>()];
    if (own.size() < 300) continue;
    auto fit = Fit(*rack, MiddleSeed(own, 3), GrowOver::kAuto, std::nullopt);
    ASSERT_TRUE(fit.ok()) << fit.status().ToString();
    EXPECT_EQ(fit->over, GrowOver::kLattice);
    // Every pipe a cylinder and every wall a plane: the type whose region keeps growing.
    if (role == "pipe") {
      ++pipes;
      EXPECT_EQ(fit->fit.primitive.type, PrimitiveType::kCylinder) << object["name"];
    } else {
      ++walls;
      EXPECT_EQ(fit->fit.primitive.type, PrimitiveType::kPlane) << object["name"];
    }
  }
  ASSERT_GE(pipes, 8);
  ASSERT_GE(walls, 3);
}

// A 0.6 m pipe 0.8 m in front of the scanner (bench/detect_pipe.json at a quarter of its cells).
constexpr const char* kNearPipe = R"({
  "name": "near-pipe",
  "scanner": {"grid": [2150, 1075]},
  "stations": [{"position": [0, 0, 1.6]}],
  "objects": [
    {"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "albedo": 0.3},
    {"type": "rectangle", "corner": [-20, 4, 0], "u": [40, 0, 0], "v": [0, 0, 6], "albedo": 0.5},
    {"type": "cylinder", "start": [-15, 1.4, 1.6], "end": [15, 1.4, 1.6], "radius": 0.6}
  ]
})";

TEST(FitSurface, AutoTakesALargePipeNearbyForACylinderNotForAPlaneStripAlongIt) {
  // A plane strip as wide as the sagitta allows runs the pipe's whole length: it reaches the
  // trial size as the cylinder does, and only its residual scale gives it away.
  testing::TempDir d;
  std::ofstream(d.Sub("scene.json")) << kNearPipe;
  ASSERT_EQ(
      SimulateScan(
          d, {.scene = d.Sub("scene.json"), .simulate = {"--seed", "3"}, .visitors = {"normals"}})
          .exit_code,
      0);
  StoreOptions read;
  read.read_only = true;
  auto store = OpenArchive(d.Sub("a"), read).value();
  const ScanInfo scan = ReadScans(*store).value().at(0);
  // A 2° disc straight at the pipe (azimuth 90°, zenith 90°), as the benchmark seeds it.
  const ScanLattice lattice = ScanLattice::FromScan(scan).value();
  const CellPos centre = lattice.CellAt({90 * kDegree, 90 * kDegree});
  const double radius = 2 * kDegree / std::abs(scan.azimuth_step);
  std::vector<CellCoord> seed;
  for (long dc = -long(radius); dc <= long(radius); ++dc)
    for (long dr = -long(radius); dr <= long(radius); ++dr)
      if (double(dc * dc + dr * dr) <= radius * radius)
        if (auto c = lattice.Cell(std::lround(centre.column) + dc, std::lround(centre.row) + dr))
          seed.push_back(*c);
  SurfaceFitOptions options;
  auto fit = FitSurfaceFromSeed(*store, scan, seed, options);
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  EXPECT_EQ(fit->over, GrowOver::kLattice);
  ASSERT_EQ(fit->fit.primitive.type, PrimitiveType::kCylinder);
  EXPECT_NEAR(fit->fit.primitive.radius, 0.6, 0.001);
  EXPECT_GT(fit->vertices.size(), 40000u);  // past the trial size: grown in full
}

}  // namespace
}  // namespace asbuilt
