// Tests of the scanner simulator (tools/simulator): station layouts, PTX well-formedness,
// determinism, the noise model's statistics, no-return cells, scene JSON errors and the truth
// round trip, the labels file and the CLI command. Its geometry: simulator_geometry_test.cpp.
#include "tools/simulator/simulator.hpp"

#include <gtest/gtest.h>
#include <oneapi/tbb/task_arena.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tools/simulator/builtin_scenes.hpp"
#include "tools/simulator/labels_file.hpp"
#include "tools/simulator/ptx_format.hpp"
#include "tools/simulator/scene_json.hpp"

namespace asbuilt::sim {
namespace {

constexpr double kDeg = kPi / 180.0;

// ---- helpers --------------------------------------------------------------------------------

struct PtxScan {
  std::uint32_t columns = 0, rows = 0;
  Vec3 position;
  Mat3 axes;  // rows as written: axis x, y, z
  double matrix[4][4];
  std::vector<std::array<double, 4>> points;
  std::vector<bool> no_return;
};

// An independent PTX reader: strict about the layout the simulator promises.
std::vector<PtxScan> ParsePtx(const std::string& text, std::string* error) {
  std::vector<PtxScan> scans;
  std::istringstream in(text);
  std::string line;
  auto numbers = [](const std::string& l) {
    std::vector<double> v;
    std::istringstream s(l);
    double x;
    while (s >> x)
      v.push_back(x);
    return v;
  };
  while (std::getline(in, line)) {
    PtxScan scan;
    scan.columns = static_cast<std::uint32_t>(std::stoul(line));
    if (!std::getline(in, line)) return *error = "missing rows", scans;
    scan.rows = static_cast<std::uint32_t>(std::stoul(line));
    std::vector<std::vector<double>> header;
    for (int k = 0; k < 8; ++k) {
      if (!std::getline(in, line)) return *error = "short header", scans;
      header.push_back(numbers(line));
    }
    for (int k = 0; k < 4; ++k)
      if (header[k].size() != 3) return *error = "header line " + std::to_string(k + 3), scans;
    for (int k = 4; k < 8; ++k)
      if (header[k].size() != 4) return *error = "matrix row " + std::to_string(k - 3), scans;
    scan.position = Vec3(header[0][0], header[0][1], header[0][2]);
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < 3; ++i)
        scan.axes(k, i) = header[1 + k][i];
    for (int k = 0; k < 4; ++k)
      for (int i = 0; i < 4; ++i)
        scan.matrix[k][i] = header[4 + k][i];
    const std::uint64_t cells = std::uint64_t{scan.columns} * scan.rows;
    for (std::uint64_t c = 0; c < cells; ++c) {
      if (!std::getline(in, line)) return *error = "only " + std::to_string(c) + " points", scans;
      const auto v = numbers(line);
      if (v.size() != 4) return *error = "point line '" + line + "'", scans;
      scan.points.push_back({v[0], v[1], v[2], v[3]});
      scan.no_return.push_back(line == "0 0 0 0.5");
    }
    scans.push_back(std::move(scan));
  }
  return scans;
}

struct SimRun {
  std::string ptx;
  std::string labels;
  std::vector<StationStats> stats;
};

SimRun Simulate(const Scene& scene, const std::vector<Station>& stations, std::uint64_t seed,
                int threads = 2, std::size_t block_cells = std::size_t{1} << 17) {
  SimRun run;
  StringSink ptx, labels;
  SimulationOptions options;
  options.seed = seed;
  options.block_cells = block_cells;
  oneapi::tbb::task_arena arena(threads);
  arena.execute([&] {
    auto stats = sim::Simulate(scene, stations, options, ptx, &labels);
    EXPECT_TRUE(stats.ok()) << stats.status().ToString();
    if (stats.ok()) run.stats = *stats;
  });
  run.ptx = ptx.data();
  run.labels = labels.data();
  return run;
}

Scene Builtin(const std::string& name) {
  auto scene = BuiltinScene(name);
  EXPECT_TRUE(scene.ok()) << scene.status().ToString();
  return std::move(scene).value();
}

std::vector<Station> Stations(const Scene& scene, int n, std::uint32_t columns, std::uint32_t rows,
                              ScannerSettings settings = {}) {
  settings.columns = columns;
  settings.rows = rows;
  auto stations = PlaceStations(scene, n, settings);
  EXPECT_TRUE(stations.ok()) << stations.status().ToString();
  return std::move(stations).value();
}

// The monument's stations all round it: on one circle about its box's centre, outside the
// box, the first on the −y side, 360°/N apart; a scene of planes alone has nothing to go round.
TEST(SimulatorStations, AroundStandOnACircleOutsideTheObjectsFromTheFront) {
  const Scene scene = Builtin("monument");
  ScannerSettings settings;
  auto stations = PlaceStationsAround(scene, 8, settings);
  ASSERT_TRUE(stations.ok()) << stations.status().ToString();
  ASSERT_EQ(stations->size(), 8u);
  // The terraces span x, y in [−15, 15], the steps reach y = −18.2: centre near (0, −1.6).
  Vec2 centre = Vec2::Zero();
  for (const Station& s : *stations)
    centre += s.position.head<2>() / 8.0;
  EXPECT_NEAR(centre.x(), 0, 0.2);
  EXPECT_NEAR(centre.y(), -1.6, 0.2);
  const double radius = ((*stations)[0].position.head<2>() - centre).norm();
  EXPECT_GT(radius, 0.5 * std::hypot(30.0, 33.2));
  for (std::size_t k = 0; k < stations->size(); ++k) {
    const Vec3& p = (*stations)[k].position;
    EXPECT_NEAR((p.head<2>() - centre).norm(), radius, 1e-9) << k;
    EXPECT_DOUBLE_EQ(p.z(), 1.6);
    EXPECT_FALSE(std::abs(p.x()) < 15 && p.y() > -18.2 && p.y() < 15) << k;  // outside
    const double angle = std::atan2(p.y() - centre.y(), p.x() - centre.x()) * 180 / kPi;
    EXPECT_NEAR(std::remainder(angle - (-90.0 + 45.0 * k), 360.0), 0, 1e-9) << k;
  }
  Scene planes;
  planes.name = "planes";
  planes.objects.push_back({});
  planes.objects.back().shape = PlaneShape{};
  EXPECT_FALSE(PlaceStationsAround(planes, 4, settings).ok());
  EXPECT_FALSE(PlaceStationsAround(scene, 0, settings).ok());
}

// ---- PTX ------------------------------------------------------------------------------------

TEST(SimulatorPtx, FixedFormattingRoundsAndNeverWritesNegativeZero) {
  char buffer[64];
  auto format = [&](double v, int decimals) {
    return std::string(buffer, AppendFixed(buffer, v, decimals));
  };
  EXPECT_EQ(format(1.234567, 5), "1.23457");
  EXPECT_EQ(format(1.234564, 5), "1.23456");
  EXPECT_EQ(format(-12.5, 5), "-12.50000");
  EXPECT_EQ(format(-0.000001, 5), "0.00000");
  EXPECT_EQ(format(0.99999, 4), "1.0000");
  EXPECT_EQ(format(79.99999999, 5), "80.00000");
  EXPECT_EQ(format(3e12, 5), "3e+12");  // beyond the fixed range: shortest round-trip form
  EXPECT_EQ(format(0.5, 0), "1");
}

TEST(SimulatorPtx, ScansHaveLeicaHeadersCountsAndMatrix) {
  const Scene scene = Builtin("targets");
  const auto stations = Stations(scene, 2, 180, 75);
  const SimRun run = Simulate(scene, stations, 3);
  std::string error;
  const auto scans = ParsePtx(run.ptx, &error);
  ASSERT_TRUE(error.empty()) << error;
  ASSERT_EQ(scans.size(), 2u);
  for (std::size_t s = 0; s < scans.size(); ++s) {
    const PtxScan& scan = scans[s];
    const Station& station = stations[s];
    EXPECT_EQ(scan.columns, 180u);
    EXPECT_EQ(scan.rows, 75u);
    EXPECT_EQ(scan.points.size(), 180u * 75u);
    EXPECT_LT((scan.position - station.position).norm(), 1e-9);
    for (int k = 0; k < 3; ++k) {
      for (int i = 0; i < 3; ++i) {
        // Axis rows and the matrix's first three rows are the scanner axes in the world.
        EXPECT_NEAR(scan.axes(k, i), station.rotation(i, k), 1e-9);
        EXPECT_NEAR(scan.matrix[k][i], station.rotation(i, k), 1e-9);
      }
      EXPECT_EQ(scan.matrix[k][3], 0.0);
      EXPECT_NEAR(scan.matrix[3][k], station.position[k], 1e-9);
    }
    EXPECT_EQ(scan.matrix[3][3], 1.0);
    // Points are in the scanner frame: cell (c, r) lies along that cell's beam direction.
    const StationGrid grid(station);
    std::size_t returns = 0;
    for (std::uint32_t c = 0; c < scan.columns; c += 7) {
      for (std::uint32_t r = 0; r < scan.rows; ++r) {
        const std::size_t i = std::size_t{c} * scan.rows + r;
        if (scan.no_return[i]) continue;
        ++returns;
        const Vec3 p(scan.points[i][0], scan.points[i][1], scan.points[i][2]);
        EXPECT_GT(p.normalized().dot(grid.ScannerDirection(c, r)), 1 - 1e-8);
        EXPECT_GE(scan.points[i][3], 0.0);
        EXPECT_LE(scan.points[i][3], 1.0);
      }
    }
    EXPECT_GT(returns, 500u);
  }
  EXPECT_EQ(run.stats[0].cells + run.stats[1].cells, 2u * 180u * 75u);
}

// ---- determinism ----------------------------------------------------------------------------

TEST(SimulatorDeterminism, SameSeedGivesSameBytesWhateverThreadsOrBlocks) {
  const Scene scene = Builtin("hall");
  const auto stations = Stations(scene, 2, 240, 100);
  const SimRun a = Simulate(scene, stations, 42, 1, 2000);
  const SimRun b = Simulate(scene, stations, 42, 2, std::size_t{1} << 17);
  const SimRun c = Simulate(scene, stations, 42, 2, 150);  // one column per block
  ASSERT_FALSE(a.ptx.empty());
  EXPECT_TRUE(a.ptx == b.ptx);
  EXPECT_TRUE(a.ptx == c.ptx);
  EXPECT_TRUE(a.labels == c.labels);
  const SimRun other = Simulate(scene, stations, 43, 2);
  EXPECT_EQ(other.ptx.size() > 0, true);
  EXPECT_FALSE(a.ptx == other.ptx);
  // A different seed changes noise, not geometry: the same cells return.
  EXPECT_EQ(a.stats[0].counters.returns, other.stats[0].counters.returns);
}

// ---- noise model ----------------------------------------------------------------------------

TEST(SimulatorNoise, RangeResidualsOnSpheresAndPlanesHaveTheStatedSigma) {
  const Scene scene = Builtin("targets");
  ScannerSettings settings;
  settings.outlier_probability = 0;
  settings.mixed_pixel_probability = 0;
  settings.range_noise_a_m = 0.002;  // large enough to dwarf the 0.01 mm print resolution
  settings.range_noise_b = 0.0003;
  auto stations = Stations(scene, 1, 720, 300, settings);
  // A tilted, turned scanner: the check below goes to the world through the PTX matrix only.
  stations[0].rotation =
      AxisAngleRotation(Vec3::UnitZ(), 40 * kDeg) * AxisAngleRotation(Vec3(1, 1, 0), 3 * kDeg);
  const SimRun run = Simulate(scene, stations, 5);
  std::string error;
  const auto scans = ParsePtx(run.ptx, &error);
  ASSERT_TRUE(error.empty()) << error;
  const PtxScan& scan = scans[0];
  auto labels = [&] {
    const std::string path = testing::TempDir() + "sim_noise_labels.bin";
    std::ofstream(path, std::ios::binary) << run.labels;
    return ReadLabelsFile(path);
  }();
  ASSERT_TRUE(labels.ok()) << labels.status().ToString();
  double sum = 0, sum2 = 0;
  std::size_t n = 0, spheres = 0;
  for (std::size_t i = 0; i < scans[0].points.size(); ++i) {
    const std::int32_t label = (*labels)[0].labels[i];
    if (label < 0) continue;
    ASSERT_EQ(label & (kLabelOutlierBit | kLabelMixedBit), 0);
    const SceneObject& object = scene.objects[static_cast<std::size_t>(label)];
    const Vec3 p(scans[0].points[i][0], scans[0].points[i][1], scans[0].points[i][2]);
    const double measured = p.norm();
    // World point = [p 1]·M (Leica's row-vector convention); the beam starts at row 4.
    const Vec3 o(scan.matrix[3][0], scan.matrix[3][1], scan.matrix[3][2]);
    Vec3 world = o;
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        world[j] += p[k] * scan.matrix[k][j];
    const Vec3 d = (world - o) / measured;
    double truth;
    // True range by the test's own closed forms (not the simulator's code).
    if (const auto* sphere = std::get_if<SphereShape>(&object.shape)) {
      const Vec3 f = o - sphere->center;
      const double b = f.dot(d), c = f.squaredNorm() - sphere->radius * sphere->radius;
      truth = -b - std::sqrt(b * b - c);
      ++spheres;
    } else if (const auto* rect = std::get_if<RectangleShape>(&object.shape)) {
      const Vec3 normal = rect->u.cross(rect->v).normalized();
      truth = (rect->corner - o).dot(normal) / d.dot(normal);
    } else {
      continue;
    }
    const double z =
        (measured - truth) / (settings.range_noise_a_m + settings.range_noise_b * truth);
    sum += z;
    sum2 += z * z;
    ++n;
  }
  ASSERT_GT(n, 20000u);
  ASSERT_GT(spheres, 50u);
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 5.0 / std::sqrt(static_cast<double>(n)));
  EXPECT_NEAR(sd, 1.0, 0.03);
}

TEST(SimulatorNoise, OutlierAndMixedPixelFractionsFollowTheSettings) {
  const Scene scene = Builtin("pipe-rack");
  ScannerSettings settings;
  settings.outlier_probability = 0.01;
  settings.mixed_pixel_probability = 0.4;
  const auto stations = Stations(scene, 1, 720, 300, settings);
  const SimRun run = Simulate(scene, stations, 9);
  const BeamCounters& c = run.stats[0].counters;
  ASSERT_GT(c.edge_cells, 3000u);
  auto within = [](double count, double trials, double p) {
    const double sigma = std::sqrt(trials * p * (1 - p));
    return std::abs(count - trials * p) < 5 * sigma;
  };
  EXPECT_TRUE(within(c.mixed_pixels, c.edge_cells, 0.4))
      << c.mixed_pixels << " of " << c.edge_cells;
  EXPECT_TRUE(within(c.outliers, c.returns - c.mixed_pixels, 0.01)) << c.outliers;

  // The labels carry the same flags, and every mixed point lies between the surfaces around it.
  std::string error;
  const auto scans = ParsePtx(run.ptx, &error);
  ASSERT_TRUE(error.empty()) << error;
  const std::string path = testing::TempDir() + "sim_mixed_labels.bin";
  std::ofstream(path, std::ios::binary) << run.labels;
  const auto labels = ReadLabelsFile(path);
  ASSERT_TRUE(labels.ok());
  const auto& cells = (*labels)[0].labels;
  const RayCaster caster(scene.objects);
  const StationGrid grid(stations[0]);
  const std::uint32_t rows = stations[0].scanner.rows;
  std::uint64_t mixed = 0, outliers = 0;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (cells[i] < 0) continue;
    if (cells[i] & kLabelOutlierBit) ++outliers;
    if (!(cells[i] & kLabelMixedBit)) continue;
    ++mixed;
    if (mixed % 10 != 0) continue;  // check a sample: the truth re-cast is the slow part
    const auto column = static_cast<std::uint32_t>(i / rows),
               row = static_cast<std::uint32_t>(i % rows);
    const double range =
        Vec3(scans[0].points[i][0], scans[0].points[i][1], scans[0].points[i][2]).norm();
    double lo = kInfinity, hi = 0;
    const std::pair<int, int> around[] = {{0, 0}, {-1, 0}, {1, 0}, {0, -1}, {0, 1}};
    for (auto [dc, dr] : around) {
      const std::int64_t cc = (static_cast<std::int64_t>(column) + dc + 720) % 720;
      const std::int64_t rr = static_cast<std::int64_t>(row) + dr;
      if (rr < 0 || rr >= rows) continue;
      const GeoSample g = CastBeam(caster, stations[0], grid, static_cast<std::uint32_t>(cc),
                                   static_cast<std::uint32_t>(rr));
      if (g.object < 0) continue;
      lo = std::min(lo, g.range);
      hi = std::max(hi, g.range);
    }
    const double slack = 5 * (0.0005 + 0.0001 * hi);
    EXPECT_GE(range, lo - slack);
    EXPECT_LE(range, hi + slack);
  }
  EXPECT_EQ(mixed, c.mixed_pixels);
  EXPECT_EQ(outliers, c.outliers);
}

TEST(SimulatorNoReturn, SkyAndBeyondRangeCellsReportNoReturn) {
  const Scene scene = Builtin("targets");  // walls 5 m high, open to the sky
  ScannerSettings settings;
  settings.max_range_m = 12;
  settings.outlier_probability = 0;
  const auto stations = Stations(scene, 1, 360, 150, settings);
  const SimRun run = Simulate(scene, stations, 1);
  std::string error;
  const auto scans = ParsePtx(run.ptx, &error);
  ASSERT_TRUE(error.empty()) << error;
  const StationGrid grid(stations[0]);
  Station far_seeing = stations[0];
  far_seeing.scanner.max_range_m = 1000;
  const RayCaster caster(scene.objects);
  std::size_t sky = 0, beyond = 0;
  for (std::uint32_t c = 0; c < 360; ++c) {
    for (std::uint32_t r = 0; r < 150; ++r) {
      const std::size_t i = std::size_t{c} * 150 + r;
      const GeoSample truth = CastBeam(caster, far_seeing, grid, c, r);
      const bool expect_return = truth.object >= 0 && truth.range < 12;
      EXPECT_EQ(!scans[0].no_return[i], expect_return) << "cell " << c << "," << r;
      if (truth.object < 0)
        ++sky;
      else if (truth.range >= 12)
        ++beyond;
      if (!scans[0].no_return[i]) {
        const Vec3 p(scans[0].points[i][0], scans[0].points[i][1], scans[0].points[i][2]);
        EXPECT_LT(p.norm(), 12.1);
      }
    }
    // Looking up (zenith < 70°) the scanner sees only sky over this roofless scene.
    for (std::uint32_t r = 0; grid.Zenith(r) < 70 * kDeg; ++r)
      EXPECT_TRUE(scans[0].no_return[std::size_t{c} * 150 + r]);
  }
  EXPECT_GT(sky, 10000u);
  EXPECT_GT(beyond, 1000u);
  EXPECT_EQ(run.stats[0].counters.no_returns,
            static_cast<std::uint64_t>(
                std::count(scans[0].no_return.begin(), scans[0].no_return.end(), true)));
}

// ---- scene JSON -----------------------------------------------------------------------------

TEST(SimulatorScene, BadJsonNamesTheFileAndThePath) {
  auto error_of = [](const std::string& text) {
    auto scene = ParseSceneText(text, "rack.json");
    return scene.ok() ? std::string("ok") : scene.status().message();
  };
  EXPECT_EQ(error_of(R"({"objects": [{"type": "sphere", "center": [0,0,0], "radius": -1}]})"),
            "rack.json: /objects/0/radius: must be a positive number");
  EXPECT_EQ(error_of(R"({"objects": [{"type": "sphere", "center": [0,0], "radius": 1}]})"),
            "rack.json: /objects/0/center: must be an array of 3 numbers");
  EXPECT_NE(error_of(R"({"objects": [{"type": "cylindre"}]})")
                .find("/objects/0/type: unknown type 'cylindre'"),
            std::string::npos);
  EXPECT_NE(
      error_of(R"({"objects": [{"type": "box", "center": [0,0,0], "size": [1,1,1], "colour": 1}]})")
          .find("rack.json: /objects/0/colour: unknown key for a box"),
      std::string::npos);
  EXPECT_EQ(
      error_of(
          R"({"scanner": {"grid": [10, 0]}, "objects": [{"type": "sphere", "center": [0,0,0], "radius": 1}]})"),
      "rack.json: /scanner: grid needs at least 1 column and 1 row");
  EXPECT_EQ(
      error_of(
          R"({"objects": [{"type": "cylinder", "start": [0,0,0], "end": [0,0,0], "radius": 1}]})"),
      "rack.json: /objects/0: start and end must differ");
  const std::string syntax = error_of("{\"objects\": [\n  {\"type\": \"sphere\",, }]}");
  EXPECT_NE(syntax.find("rack.json: not valid JSON: line 2, column"), std::string::npos) << syntax;
  auto stations = ParseStationsText(R"({"stations": [{"position": [0, 0, "high"]}]})", "st.json",
                                    ScannerSettings{});
  ASSERT_FALSE(stations.ok());
  EXPECT_EQ(stations.status().message(), "st.json: /stations/0/position/2: must be a number");
}

TEST(SimulatorScene, ScannerSettingsLayerSceneThenFileThenStation) {
  auto scene = ParseSceneText(R"({"scanner": {"max_range_m": 50},
      "stations": [{"position": [1, 2, 1.5], "yaw_deg": 90, "scanner": {"grid": [30, 20]}}],
      "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1}]})",
                              "scene.json");
  ASSERT_TRUE(scene.ok()) << scene.status().ToString();
  auto own = PlaceStations(*scene, 1, scene->scanner);
  ASSERT_TRUE(own.ok());
  EXPECT_EQ((*own)[0].scanner.columns, 30u);  // the scene's station keeps its own block
  EXPECT_EQ((*own)[0].scanner.max_range_m, 50);
  EXPECT_NEAR((*own)[0].rotation(1, 0), 1.0, 1e-12);  // yaw 90°: scanner x = world y
  auto stations = ParseStationsText(R"({"scanner": {"grid": [100, 50]},
      "stations": [{"position": [0, 0, 2]},
                   {"position": [0, 0, 3], "scanner": {"zenith_deg": [30, 120]}}]})",
                                    "st.json", scene->scanner);
  ASSERT_TRUE(stations.ok()) << stations.status().ToString();
  ASSERT_EQ(stations->size(), 2u);
  EXPECT_EQ((*stations)[0].scanner.max_range_m, 50);  // from the scene
  EXPECT_EQ((*stations)[0].scanner.columns, 100u);    // from the file
  EXPECT_EQ((*stations)[0].scanner.zenith_end_deg, 150);
  EXPECT_EQ((*stations)[1].scanner.zenith_end_deg, 120);  // from the station
  EXPECT_EQ((*stations)[1].scanner.columns, 100u);
  EXPECT_FALSE(PlaceStations(*scene, 2, scene->scanner).ok());  // no station_area for a second
}

TEST(SimulatorScene, TruthJsonReloadsAsSceneAndStationsWithIdenticalOutput) {
  const Scene scene = Builtin("monument");
  const auto stations = Stations(scene, 2, 200, 80);
  const SimRun first = Simulate(scene, stations, 77);
  const nlohmann::json truth = TruthJson(scene, stations, first.stats, {77, "-", "labels.bin"});
  EXPECT_EQ(truth["format"], kTruthFormat);
  EXPECT_EQ(truth["scene"]["objects"].size(), scene.objects.size());
  EXPECT_EQ(truth["stations"][1]["stats"]["cells"], 200 * 80);
  const std::string text = truth.dump();
  auto reloaded = ParseSceneText(text, "truth.json");
  ASSERT_TRUE(reloaded.ok()) << reloaded.status().ToString();
  auto reloaded_stations = ParseStationsText(text, "truth.json", reloaded->scanner);
  ASSERT_TRUE(reloaded_stations.ok()) << reloaded_stations.status().ToString();
  const SimRun second = Simulate(*reloaded, *reloaded_stations, 77);
  EXPECT_TRUE(first.ptx == second.ptx);
  EXPECT_TRUE(first.labels == second.labels);
}

TEST(SimulatorScene, BuiltinScenesBuildAndPlaceStationsInTheirArea) {
  for (const std::string& name : BuiltinSceneNames()) {
    const Scene scene = Builtin(name);
    EXPECT_FALSE(scene.objects.empty()) << name;
    ASSERT_TRUE(scene.station_area.has_value()) << name;
    auto stations = PlaceStations(scene, 5, ScannerSettings{});
    ASSERT_TRUE(stations.ok());
    ASSERT_EQ(stations->size(), 5u);
    for (const Station& s : *stations) {
      EXPECT_GE(s.position.x(), scene.station_area->min.x());
      EXPECT_LE(s.position.x(), scene.station_area->max.x());
      EXPECT_GE(s.position.y(), scene.station_area->min.y());
      EXPECT_LE(s.position.y(), scene.station_area->max.y());
    }
    EXPECT_NE((*stations)[0].position, (*stations)[1].position);
  }
  EXPECT_FALSE(BuiltinScene("refinery").ok());
}

// ---- labels file ----------------------------------------------------------------------------

TEST(SimulatorLabels, FileMatchesPtxOrderAndNoReturnLines) {
  const Scene scene = Builtin("hall");
  const auto stations = Stations(scene, 2, 90, 40);
  const SimRun run = Simulate(scene, stations, 2);
  ASSERT_EQ(run.labels.substr(0, 8), "ASBLABEL");
  const std::string path = testing::TempDir() + "sim_labels.bin";
  std::ofstream(path, std::ios::binary) << run.labels;
  const auto labels = ReadLabelsFile(path);
  ASSERT_TRUE(labels.ok()) << labels.status().ToString();
  ASSERT_EQ(labels->size(), 2u);
  std::string error;
  const auto scans = ParsePtx(run.ptx, &error);
  ASSERT_TRUE(error.empty());
  for (std::size_t s = 0; s < 2; ++s) {
    EXPECT_EQ((*labels)[s].columns, 90u);
    EXPECT_EQ((*labels)[s].rows, 40u);
    ASSERT_EQ((*labels)[s].labels.size(), scans[s].points.size());
    for (std::size_t i = 0; i < scans[s].points.size(); ++i) {
      const std::int32_t label = (*labels)[s].labels[i];
      EXPECT_EQ(label == kLabelNoReturn, static_cast<bool>(scans[s].no_return[i]));
      if (label >= 0) {
        EXPECT_LT(label & kLabelObjectMask, static_cast<std::int32_t>(scene.objects.size()));
      }
    }
  }
  std::ofstream(path, std::ios::binary) << run.labels.substr(0, run.labels.size() - 3);
  EXPECT_EQ(ReadLabelsFile(path).status().code(), StatusCode::kCorruption);
}

// ---- CLI ------------------------------------------------------------------------------------

#ifdef ASBUILT_CLI
TEST(SimulatorCli, SimulateWritesPtxToStdoutTruthAndLabels) {
  const std::string dir = testing::TempDir();
  const std::string truth = dir + "sim_cli_truth.json", labels = dir + "sim_cli_labels.bin";
  const std::string command = std::string(ASBUILT_CLI) +
                              " simulate --scene targets --stations 2 --grid 60x25 -o - --truth " +
                              truth + " --labels " + labels + " --seed 5 --threads 2 -q";
  std::FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char buffer[65536];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;)
    out.append(buffer, n);
  ASSERT_EQ(pclose(pipe), 0);
  std::string error;
  const auto scans = ParsePtx(out, &error);
  ASSERT_TRUE(error.empty()) << error;
  ASSERT_EQ(scans.size(), 2u);
  EXPECT_EQ(scans[1].points.size(), 60u * 25u);
  const auto parsed = ParseStationsText(
      [&] {
        std::ifstream in(truth);
        return std::string(std::istreambuf_iterator<char>(in), {});
      }(),
      truth, ScannerSettings{});
  ASSERT_TRUE(parsed.ok()) << parsed.status().ToString();
  EXPECT_EQ(parsed->size(), 2u);
  EXPECT_TRUE(ReadLabelsFile(labels).ok());
  // A bad scene file fails with exit code 2 (bad input) and names the file.
  const std::string bad = dir + "sim_bad_scene.json";
  std::ofstream(bad) << R"({"objects": [{"type": "torus"}]})";
  const std::string bad_command =
      std::string(ASBUILT_CLI) + " simulate --scene " + bad + " --stations 1 -o /dev/null 2>&1";
  std::FILE* bad_pipe = popen(bad_command.c_str(), "r");
  ASSERT_NE(bad_pipe, nullptr);
  std::string message;
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, bad_pipe)) > 0;)
    message.append(buffer, n);
  const int status = pclose(bad_pipe);
  EXPECT_EQ(WEXITSTATUS(status), 2) << message;
  EXPECT_NE(message.find(bad + ": /objects/0/center: missing"), std::string::npos) << message;
}
#endif

}  // namespace
}  // namespace asbuilt::sim
