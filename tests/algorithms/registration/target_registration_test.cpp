// Sphere-target registration (algorithms/registration/target_registration.hpp): synthetic
// layouts with shuffled order, extra spheres and noise; too few, collinear and symmetric
// layouts; and two stations of the simulator's `targets` scene, their spheres fitted, registered
// and compared with the stations' true poses.
#include "algorithms/registration/target_registration.hpp"

#include <gtest/gtest.h>

#include <charconv>
#include <cstring>
#include <fstream>
#include <map>
#include <random>

#include "algorithms/detect.hpp"
#include "algorithms/normals.hpp"
#include "algorithms/primitive_fit.hpp"
#include "engine/ingest/ingest.hpp"
#include "engine/visit/visitor_job.hpp"
#include "storage/archive_meta.hpp"
#include "tests/support/temp_dir.hpp"
#include "tools/simulator/builtin_scenes.hpp"
#include "tools/simulator/byte_sink.hpp"
#include "tools/simulator/simulator.hpp"

namespace asbuilt {
namespace {

RigidTransform Pose(const Vec3& axis, double degrees, const Vec3& translation) {
  return FromAxisAngle(axis, degrees, translation).value();
}

std::vector<SphereTarget> RandomLayout(int count, std::mt19937& rng) {
  std::uniform_real_distribution<double> xy(-15, 15), z(0.5, 3);
  std::vector<SphereTarget> out;
  for (int k = 0; k < count; ++k)
    out.push_back({{xy(rng), xy(rng), z(rng)}, k % 2 == 0 ? 0.0725 : 0.1});
  return out;
}

TEST(TargetRegistration, MatchesShuffledTargetsWithExtrasAndRecoversThePose) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.0005);
  const RigidTransform truth = Pose({0.05, -0.1, 1}, 170, {8, -3, 0.2});
  std::vector<SphereTarget> source = RandomLayout(9, rng);
  std::vector<SphereTarget> target;
  std::vector<std::uint32_t> truth_of;  // target index → source index (or 99: an extra)
  for (std::uint32_t k = 1; k < source.size(); ++k) {  // source 0 is not in the target
    SphereTarget t = source[k];
    t.centre = Apply(truth, t.centre);
    for (double& c : t.centre)
      c += noise(rng);
    target.push_back(t);
    truth_of.push_back(k);
  }
  for (const SphereTarget& extra : RandomLayout(2, rng)) {
    target.push_back(extra);
    truth_of.push_back(99);
  }
  std::vector<std::uint32_t> order(target.size());
  for (std::uint32_t k = 0; k < order.size(); ++k)
    order[k] = k;
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<SphereTarget> shuffled;
  std::vector<std::uint32_t> shuffled_truth;
  for (std::uint32_t k : order) {
    shuffled.push_back(target[k]);
    shuffled_truth.push_back(truth_of[k]);
  }
  const auto got = RegisterTargets(source, shuffled);
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  ASSERT_EQ(got->matches.size(), 8u);
  for (const TargetMatch& m : got->matches)
    EXPECT_EQ(shuffled_truth[m.target], m.source);
  EXPECT_EQ(got->pair.method, "targets");
  EXPECT_EQ(got->pair.residuals.size(), 8u);
  for (double r : got->pair.residuals)
    EXPECT_LT(r, 0.003);
  EXPECT_LT(RotationErrorDegrees(got->pair.target_from_source, truth), 0.01);
  EXPECT_LT(TranslationError(got->pair.target_from_source, truth), 0.002);
  EXPECT_TRUE(got->pair.warnings.empty()) << got->pair.warnings.front();
  EXPECT_GT(got->pair.information[0], 0);
}

TEST(TargetRegistration, RefusesTooFewCollinearOrDisagreeingTargets) {
  const std::vector<SphereTarget> two = {{{0, 0, 0}, 0.1}, {{1, 0, 0}, 0.1}};
  EXPECT_EQ(RegisterTargets(two, two).status().code(), StatusCode::kInvalidArgument);
  const std::vector<SphereTarget> line = {
      {{0, 0, 0}, 0.1}, {{1, 0, 0}, 0.1}, {{3, 0.01, 0}, 0.1}, {{7, 0, 0}, 0.1}};
  const auto collinear = RegisterTargets(line, line);
  EXPECT_EQ(collinear.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(collinear.status().message().find("one line"), std::string::npos)
      << collinear.status().message();
  std::mt19937 rng(5);
  const auto a = RandomLayout(5, rng), b = RandomLayout(5, rng);
  EXPECT_EQ(RegisterTargets(a, b).status().code(), StatusCode::kNotFound);
}

TEST(TargetRegistration, WarnsThatASquareOfEqualSpheresIsAmbiguous) {
  const std::vector<SphereTarget> square = {
      {{0, 0, 1}, 0.1}, {{5, 0, 1}, 0.1}, {{5, 5, 1}, 0.1}, {{0, 5, 1}, 0.1}};
  const auto got = RegisterTargets(square, square);
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  ASSERT_FALSE(got->pair.warnings.empty());
  EXPECT_NE(got->pair.warnings.front().find("ambiguous"), std::string::npos);
}

// ---- the simulator's `targets` scene ---------------------------------------------------------

struct StationScan {
  std::vector<Vec3> points;          // scanner frame, PTX order
  std::vector<std::int32_t> labels;  // the simulator's truth: object per cell
};

// Splits the simulator's PTX text and labels into stations (formats in ptx_format.hpp and
// labels_file.hpp).
std::vector<StationScan> ParseSimulation(const std::string& ptx, const std::string& labels) {
  std::vector<StationScan> out;
  const char* p = ptx.data();
  const char* end = p + ptx.size();
  auto next_line = [&]() {
    const char* start = p;
    while (p < end && *p != '\n')
      ++p;
    std::string_view line(start, std::size_t(p - start));
    if (p < end) ++p;
    return line;
  };
  std::size_t label_offset = 16;
  while (p < end) {
    const std::string_view cols = next_line(), rows = next_line();
    const std::size_t cells = std::stoul(std::string(cols)) * std::stoul(std::string(rows));
    for (int k = 0; k < 8; ++k)
      next_line();
    StationScan scan;
    for (std::size_t c = 0; c < cells; ++c) {
      const std::string_view line = next_line();
      Vec3 v{};
      const char* q = line.data();
      for (double& x : v) {
        while (*q == ' ')
          ++q;
        q = std::from_chars(q, line.data() + line.size(), x).ptr;
      }
      scan.points.push_back(v);
    }
    label_offset += 8;
    scan.labels.resize(cells);
    std::memcpy(scan.labels.data(), labels.data() + label_offset, 4 * cells);
    label_offset += 4 * cells;
    out.push_back(std::move(scan));
  }
  return out;
}

// The centres of the spheres a station saw (scanner frame), fitted to each sphere's points.
std::vector<SphereTarget> FitSpheres(const sim::Scene& scene, const StationScan& scan) {
  std::map<std::int32_t, std::vector<Vec3>> by_object;
  for (std::size_t k = 0; k < scan.points.size(); ++k) {
    const std::int32_t label = scan.labels[k];
    // Mixed pixels at the silhouette (a range between sphere and wall) and outliers left out, as
    // smoothing's flags and detect's growth leave them out of a real scan's spheres.
    if (label < 0 || (label & (sim::kLabelMixedBit | sim::kLabelOutlierBit)) != 0) continue;
    const std::int32_t object = label & sim::kLabelObjectMask;
    if (scene.objects[object].role == "sphere target") by_object[object].push_back(scan.points[k]);
  }
  std::vector<SphereTarget> out;
  for (const auto& [object, points] : by_object) {
    if (points.size() < 12) continue;  // too few to fit a centre to a millimetre
    const auto fit = FitPrimitive(PrimitiveType::kSphere, points, {});
    if (fit.ok() && fit->converged) out.push_back({fit->primitive.center, fit->primitive.radius});
  }
  return out;
}

RigidTransform WorldFromScanner(const sim::Station& s) {
  RigidTransform t;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      t.rotation[3 * i + j] = s.rotation(i, j);
    t.translation[i] = s.position[i];
  }
  return t;
}

// Two stations of `asbuilt simulate --scene targets --stations 2` (the second turned further, to
// 167°), their grids narrowed to the band of zenith 84°–96° where the spheres stand (scanner
// height), 2880 × 90 cells each (as many as 720 × 360): 0.125° steps.
struct TargetStations {
  sim::Scene scene;
  std::vector<sim::Station> stations;
  std::string ptx, labels;
  RigidTransform truth;  // station 1 ← station 0
};

TargetStations SimulateTargetStations() {
  TargetStations out;
  out.scene = sim::BuiltinScene("targets").value();
  sim::ScannerSettings settings = out.scene.scanner;
  settings.columns = 2880;
  settings.rows = 90;
  settings.zenith_start_deg = 84;
  settings.zenith_end_deg = 96;
  out.stations = sim::PlaceStations(out.scene, 2, settings).value();
  out.stations[1].rotation =
      Eigen::AngleAxisd(167 * std::numbers::pi / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  sim::StringSink ptx, labels;
  EXPECT_TRUE(sim::Simulate(out.scene, out.stations, {}, ptx, &labels).ok());
  out.ptx = ptx.data();
  out.labels = labels.data();
  out.truth =
      Compose(Inverse(WorldFromScanner(out.stations[1])), WorldFromScanner(out.stations[0]));
  return out;
}

void ExpectTruePose(const TargetRegistration& got, const RigidTransform& truth) {
  const double angle = RotationErrorDegrees(got.pair.target_from_source, truth);
  const double shift = TranslationError(got.pair.target_from_source, truth);
  std::printf("%zu matched, residual %.2f mm, rotation error %.4f°, translation error %.2f mm\n",
              got.matches.size(), 1000 * got.pair.residual_rms, angle, 1000 * shift);
  EXPECT_GE(got.matches.size(), 4u);
  EXPECT_LT(angle, 0.02);
  EXPECT_LT(shift, 0.002);
  EXPECT_TRUE(got.pair.warnings.empty()) << got.pair.warnings.front();
}

TEST(TargetRegistration, RegistersTwoStationsOfTheSimulatedTargetsScene) {
  const TargetStations sim = SimulateTargetStations();
  const std::vector<StationScan> scans = ParseSimulation(sim.ptx, sim.labels);
  ASSERT_EQ(scans.size(), 2u);
  const std::vector<SphereTarget> source = FitSpheres(sim.scene, scans[0]);
  const std::vector<SphereTarget> target = FitSpheres(sim.scene, scans[1]);
  std::printf("spheres fitted: %zu in station 0, %zu in station 1\n", source.size(), target.size());
  // The spheres stand at scanner height, all in one plane: their mirror image fits as well and
  // is reported; levelled scanners tell them apart.
  const auto free = RegisterTargets(source, target);
  ASSERT_TRUE(free.ok()) << free.status().ToString();
  ASSERT_FALSE(free->pair.warnings.empty());
  EXPECT_NE(free->pair.warnings.front().find("ambiguous"), std::string::npos);
  TargetRegistrationOptions levelled;
  levelled.max_tilt_degrees = 5;
  const auto got = RegisterTargets(source, target, levelled);
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  ExpectTruePose(*got, sim.truth);
}

// The whole way a user goes: the stations' PTX ingested, normals, `detect`'s spheres (no truth
// labels), registered.
TEST(TargetRegistration, RegistersTheSpheresDetectFindsInTwoSimulatedStations) {
  const TargetStations sim = SimulateTargetStations();
  testing::TempDir dir;
  std::ofstream(dir.Sub("targets.ptx"), std::ios::binary) << sim.ptx;
  IngestOptions ingest;
  ingest.archive = dir.Sub("a");
  ingest.files = {dir.Sub("targets.ptx")};
  ingest.progress = ProgressMode::kNone;
  ingest.memory_bytes = 256u << 20;
  ASSERT_TRUE(Ingest(ingest, nullptr).ok());
  NormalsVisitor normals(5);
  VisitorJobOptions job;
  job.archive = ingest.archive;
  job.progress = ProgressMode::kNone;
  ASSERT_TRUE(RunVisitorJob(job, {&normals}, nullptr).ok());
  StoreOptions read;
  read.read_only = true;
  auto store = OpenArchive(ingest.archive, read).value();
  const std::vector<ScanInfo> scans = ReadScans(*store).value();
  ASSERT_EQ(scans.size(), 2u);
  std::vector<SphereTarget> spheres[2];
  for (int k = 0; k < 2; ++k) {
    DetectOptions options;
    options.min_points = 15;
    options.seed_stride = 2;
    auto detected = DetectPrimitives(*store, scans[k], options, {}, 2);
    ASSERT_TRUE(detected.ok()) << detected.status().ToString();
    for (const DetectedPrimitive& p : detected->primitives)
      if (p.fit.primitive.type == PrimitiveType::kSphere && p.fit.primitive.radius > 0.05 &&
          p.fit.primitive.radius < 0.15)
        spheres[k].push_back({p.fit.primitive.center, p.fit.primitive.radius});
  }
  std::printf("spheres detected: %zu in station 0, %zu in station 1\n", spheres[0].size(),
              spheres[1].size());
  // detect finds the spheres at 3 and 6 m (90 points and more), not the far ones; those near
  // ones of the scene's three arms, 120° apart, fit a pose a third of a turn away as well as the
  // truth: the result must say so.
  TargetRegistrationOptions levelled;
  levelled.max_tilt_degrees = 5;
  const auto ambiguous = RegisterTargets(spheres[0], spheres[1], levelled);
  ASSERT_TRUE(ambiguous.ok()) << ambiguous.status().ToString();
  if (RotationErrorDegrees(ambiguous->pair.target_from_source, sim.truth) > 0.02) {
    ASSERT_FALSE(ambiguous->pair.warnings.empty());
    EXPECT_NE(ambiguous->pair.warnings.front().find("ambiguous"), std::string::npos);
  }
  // A rough pose known beforehand (25° and 1 m off) tells them apart.
  levelled.prior = Compose(Pose({0, 0, 1}, 25, {1, 0, 0}), sim.truth);
  const auto got = RegisterTargets(spheres[0], spheres[1], levelled);
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  ExpectTruePose(*got, sim.truth);
}

}  // namespace
}  // namespace asbuilt
