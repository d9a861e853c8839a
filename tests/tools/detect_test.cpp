// Automatic detection (`asbuilt detect`, algorithms/detect.hpp) on the simulated hall against
// the simulator's truth: which surfaces are found, which detections are false, and how well the
// walls and the floor are fitted.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <fstream>
#include <numbers>
#include <set>

#include "algorithms/lattice_growth.hpp"
#include "storage/archive_meta.hpp"
#include "tests/support/detect_truth.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"
#include "tools/simulator/labels_file.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::SimulateScan;

constexpr double kDegree = std::numbers::pi / 180;

// A simulated hall scan, ingested, with normals and detection run.
struct DetectedHall {
  testing::TempDir dir;
  nlohmann::json primitives;
  int exit_code = -1;
};

// The hall at 0.33° × 0.28° steps (583 200 points).
constexpr const char* kHallGrid = "1080x540";

std::unique_ptr<DetectedHall> DetectHall(const std::string& grid) {
  auto hall = std::make_unique<DetectedHall>();
  const testing::TempDir& d = hall->dir;
  if (SimulateScan(d, {.scene = "hall", .grid = grid, .visitors = {"normals"}}).exit_code != 0)
    return hall;
  hall->exit_code = Cli({"detect", d.Sub("a"), "-o", d.Sub("p.json"), "-q"}).exit_code;
  if (hall->exit_code == 0) {
    std::ifstream in(d.Sub("p.json"));
    hall->primitives = nlohmann::json::parse(in);
  }
  return hall;
}

// One detection run shared by the hall tests (simulate, ingest, normals and detect take a few
// seconds).
class DetectHallTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { hall_ = DetectHall(kHallGrid).release(); }
  static void TearDownTestSuite() {
    delete hall_;
    hall_ = nullptr;
  }
  static DetectedHall* hall_;
};
DetectedHall* DetectHallTest::hall_ = nullptr;

std::map<std::uint32_t, PrimitiveType> Types(const nlohmann::json& primitives) {
  std::map<std::uint32_t, PrimitiveType> types;
  for (const auto& p : primitives["scans"][0]["primitives"])
    types[p["id"]] = ParsePrimitiveType(p["type"].get<std::string>()).value();
  return types;
}

std::string Join(const std::vector<std::string>& lines) {
  std::string text;
  for (const auto& line : lines)
    text += "\n  " + line;
  return text;
}

// Prints the score and expects at least `min_truth` truth primitives, 95 % of them found and at
// most 5 % of the detections false.
void ExpectMostFoundFewFalse(const char* scene, const testing::DetectionCounts& counts,
                             int min_truth) {
  std::printf("%s: %d of %d truth primitives found, %d of %d detected false\nmissed:%s\nfalse:%s\n",
              scene, counts.found, counts.truth, counts.false_, counts.detected,
              Join(counts.missed).c_str(), Join(counts.falses).c_str());
  ASSERT_GE(counts.truth, min_truth);
  EXPECT_GE(counts.found * 100, counts.truth * 95)
      << counts.found << " of " << counts.truth << " found; missed:" << Join(counts.missed);
  EXPECT_LE(counts.false_ * 100, counts.detected * 5)
      << counts.false_ << " of " << counts.detected << " false:" << Join(counts.falses);
}

// Stated size: a truth primitive counts when at least this many of its points are visible and
// clean (on the 1080 x 540 grid: about 0.2 m² facing the scanner at 10 m).
constexpr std::uint64_t kMinTruthPoints = 800;

TEST_F(DetectHallTest, FindsNinetyFivePercentOfItsSurfacesWithFewFalseOnes) {
  const DetectedHall* hall = hall_;
  ASSERT_EQ(hall->exit_code, 0);
  const auto score =
      testing::ScoreDetection(hall->dir.Sub("a"), hall->dir.Sub("t.json"), hall->dir.Sub("l.bin"));
  ASSERT_TRUE(score.ok()) << score.status().ToString();
  // Window panes lie 1 mm in front of their walls: geometrically part of the wall's plane.
  const auto counts =
      testing::CountDetection(*score, Types(hall->primitives), kMinTruthPoints, {"window"});
  ExpectMostFoundFewFalse("hall", counts, 25);
}

// A room seen as a user's scanner sees it: 2 mm range noise, 1 % outliers, mixed pixels at every
// silhouette. Six walls, a pipe and a column, and nothing else: in particular no plane through
// the scanner's position, which the outliers and mixed pixels strung along its rays fake.
constexpr const char* kNoisyRoom = R"({
  "name": "noisy-room",
  "scanner": {"grid": [720, 360], "max_range_m": 30, "range_noise_a_m": 0.002,
              "outlier_probability": 0.01, "mixed_pixel_probability": 1.0},
  "stations": [{"position": [0.4, -0.3, 1.5]}],
  "objects": [
    {"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "albedo": 0.3},
    {"type": "plane", "point": [0, 0, 3], "normal": [0, 0, -1], "albedo": 0.6},
    {"type": "plane", "point": [-4, 0, 0], "normal": [1, 0, 0], "albedo": 0.5},
    {"type": "plane", "point": [4, 0, 0], "normal": [-1, 0, 0], "albedo": 0.5},
    {"type": "plane", "point": [0, -3, 0], "normal": [0, 1, 0], "albedo": 0.4},
    {"type": "plane", "point": [0, 3, 0], "normal": [0, -1, 0], "albedo": 0.4},
    {"type": "cylinder", "start": [-4, 2, 2.2], "end": [4, 2, 2.2], "radius": 0.1},
    {"type": "cylinder", "start": [2, -1.5, 0], "end": [2, -1.5, 3], "radius": 0.2}
  ]
})";

TEST(Detect, ANoisyRoomGivesItsEightSurfacesAndNoPlaneThroughTheScanner) {
  testing::TempDir d;
  std::ofstream(d.Sub("room.json")) << kNoisyRoom;
  ASSERT_EQ(SimulateScan(d, {.scene = d.Sub("room.json"), .visitors = {"normals"}}).exit_code, 0);
  ASSERT_EQ(Cli({"detect", d.Sub("a"), "-o", d.Sub("p.json"), "-q"}).exit_code, 0);
  std::ifstream in(d.Sub("p.json"));
  const nlohmann::json primitives = nlohmann::json::parse(in);
  const auto score = testing::ScoreDetection(d.Sub("a"), d.Sub("t.json"), d.Sub("l.bin"));
  ASSERT_TRUE(score.ok()) << score.status().ToString();
  const auto counts = testing::CountDetection(*score, Types(primitives), 800, {});
  ExpectMostFoundFewFalse("noisy room", counts, 8);
  EXPECT_EQ(counts.found, counts.truth);
  // Scanner frame: a plane through the scanner has a near-zero offset.
  int through_scanner = 0;
  for (const auto& p : primitives["scans"][0]["primitives"])
    if (p["type"] == "plane" && std::abs(p["offset"].get<double>()) < 0.2) ++through_scanner;
  EXPECT_EQ(through_scanner, 0);
  EXPECT_GT(primitives["scans"][0]["stats"]["edge_on"].get<int>(), 0);
}

// A vertical NPS 6 pipe (r 84.15 mm) 3.3 m from the scanner, as the pipe rack's riser at x = 50
// is from the last station, at 2048 columns' spacing (0.176°) and σ = 1.5 mm + 0.1 mm/m: the plane
// pass grew strips on its flanks (each 4–5 cells wide, noise as large as their sagitta) as planes.
constexpr const char* kRiser = R"({
  "scanner": {"grid": [512, 1024], "azimuth_deg": [-90, 0], "zenith_deg": [0, 150],
              "range_noise_a_m": 0.0015},
  "stations": [{"position": [0, 0, 0]}],
  "objects": [
    {"type": "plane", "point": [0, 0, -1.6], "normal": [0, 0, 1], "albedo": 0.3},
    {"type": "plane", "point": [0, -12, 0], "normal": [0, 1, 0], "albedo": 0.4},
    {"type": "cylinder", "start": [2.2286, -2.4, -1], "end": [2.2286, -2.4, 2.38],
     "radius": 0.08415}
  ]
})";

TEST(Detect, ANarrowVerticalPipeNearTheScannerIsACylinderNotPlaneStrips) {
  testing::TempDir d;
  std::ofstream(d.Sub("riser.json")) << kRiser;
  ASSERT_EQ(SimulateScan(d, {.scene = d.Sub("riser.json"), .visitors = {"normals"}}).exit_code, 0);
  ASSERT_EQ(Cli({"detect", d.Sub("a"), "-o", d.Sub("p.json"), "-q"}).exit_code, 0);
  std::ifstream in(d.Sub("p.json"));
  const nlohmann::json primitives = nlohmann::json::parse(in);
  int cylinders = 0, strips = 0;
  for (const auto& p : primitives["scans"][0]["primitives"]) {
    const auto& lo = p["bbox_min"];
    const auto& hi = p["bbox_max"];
    const bool on_pipe = lo[0].get<double>() > 2.1 && hi[0].get<double>() < 2.35 &&
                         lo[1].get<double>() > -2.55 && hi[1].get<double>() < -2.25;
    if (!on_pipe) continue;
    if (p["type"] == "cylinder" && std::abs(p["radius"].get<double>() - 0.08415) < 0.001)
      ++cylinders;
    if (p["type"] == "plane") ++strips;
  }
  EXPECT_EQ(cylinders, 1);
  EXPECT_EQ(strips, 0);
}

// The pipe rack's NPS 3 and 80A risers as the x = 48 station sees them: 89 mm pipes 4.1–4.3 m
// away, 7 cells wide at 0.176° steps, so no 9 × 9 seed window fits on either.
constexpr const char* kThinRisers = R"({
  "scanner": {"grid": [142, 456], "azimuth_deg": [-25, 0], "zenith_deg": [30, 110],
              "range_noise_a_m": 0.0015},
  "stations": [{"position": [0, 0, 0]}],
  "objects": [
    {"type": "plane", "point": [0, 0, -1.6], "normal": [0, 0, 1], "albedo": 0.3},
    {"type": "plane", "point": [10, 0, 0], "normal": [-1, 0, 0], "albedo": 0.4},
    {"type": "cylinder", "start": [4.114, -0.2, -1], "end": [4.114, -0.2, 5.4],
     "radius": 0.04445},
    {"type": "cylinder", "start": [4.114, -1.3, -1], "end": [4.114, -1.3, 5.4], "radius": 0.0445}
  ]
})";

TEST(Detect, PipesNarrowerThanTheWideSeedWindowAreSeededByTheNarrowOne) {
  testing::TempDir d;
  std::ofstream(d.Sub("risers.json")) << kThinRisers;
  ASSERT_EQ(SimulateScan(d, {.scene = d.Sub("risers.json"), .visitors = {"normals"}}).exit_code, 0);
  ASSERT_EQ(Cli({"detect", d.Sub("a"), "-o", d.Sub("p.json"), "-q"}).exit_code, 0);
  std::ifstream in(d.Sub("p.json"));
  const nlohmann::json primitives = nlohmann::json::parse(in);
  std::set<int> found;  // which riser (0: y = −0.2, 1: y = −1.3) a cylinder of its radius covers
  for (const auto& p : primitives["scans"][0]["primitives"]) {
    if (p["type"] != "cylinder" || std::abs(p["radius"].get<double>() - 0.0445) > 0.002) continue;
    const auto& lo = p["bbox_min"];
    const auto& hi = p["bbox_max"];
    if (lo[0].get<double>() < 4.0 || hi[0].get<double>() > 4.2 ||
        hi[2].get<double>() - lo[2].get<double>() < 3)
      continue;
    const double y = 0.5 * (lo[1].get<double>() + hi[1].get<double>());
    found.insert(std::abs(y + 0.2) < 0.1 ? 0 : std::abs(y + 1.3) < 0.1 ? 1 : -1);
  }
  EXPECT_TRUE(found.count(0));
  EXPECT_TRUE(found.count(1));
}

// (About 10 s, hence Slow.) Under `--memory 16M` (the least a command takes) the label maps get 4
// MiB, less than the 8 bytes a point of the whole scan (8 MiB at 1440 × 720) that detection once
// held and refused beyond: the tiles used least recently are packed, and the primitives come out
// the same as under the default 1 GiB.
TEST(SlowDetectMemory, ABudgetBelowTheWholeScansLabelMapsGivesTheSamePrimitives) {
  testing::TempDir d;
  std::ofstream(d.Sub("room.json")) << kNoisyRoom;
  ASSERT_EQ(
      SimulateScan(d, {.scene = d.Sub("room.json"), .grid = "1440x720", .visitors = {"normals"}})
          .exit_code,
      0);
  const auto roomy = Cli({"detect", d.Sub("a"), "-o", "-", "-q"});
  ASSERT_EQ(roomy.exit_code, 0) << roomy.err;
  const auto tight = Cli({"detect", d.Sub("a"), "-o", "-", "-q", "--memory", "16M"});
  ASSERT_EQ(tight.exit_code, 0) << tight.err;
  const auto a = nlohmann::json::parse(roomy.out)["scans"][0];
  const auto b = nlohmann::json::parse(tight.out)["scans"][0];
  constexpr std::uint64_t kMapsBudget = (16u << 20) / 4;
  ASSERT_GT(8 * a["points"].get<std::uint64_t>(), kMapsBudget);
  EXPECT_EQ(a["stats"]["maps_packs"], 0);
  EXPECT_GT(b["stats"]["maps_packs"].get<int>(), 0);
  EXPECT_LE(b["stats"]["maps_peak_bytes"].get<std::uint64_t>(), kMapsBudget);
  EXPECT_EQ(a["points_labelled"], b["points_labelled"]);
  ASSERT_EQ(a["primitives"].size(), b["primitives"].size());
  for (std::size_t i = 0; i < a["primitives"].size(); ++i) {
    const auto &p = a["primitives"][i], &q = b["primitives"][i];
    EXPECT_EQ(p["type"], q["type"]) << i;
    EXPECT_EQ(p["points"], q["points"]) << i;
    EXPECT_EQ(p["rms"], q["rms"]) << i;
  }
}

// A room with two pipes across it: one of a standard size (NPS 8, 219.075 mm outside diameter)
// and one of 175.2 mm, 6.9 mm off the nearest ASME size (NPS 6, 168.275 mm).
constexpr const char* kPipeRoom = R"({
  "name": "pipe-room",
  "scanner": {"grid": [720, 360], "max_range_m": 30, "range_noise_a_m": 0.0005},
  "stations": [{"position": [0, 0, 1.5]}],
  "objects": [
    {"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1]},
    {"type": "plane", "point": [0, 0, 3.5], "normal": [0, 0, -1]},
    {"type": "plane", "point": [-5, 0, 0], "normal": [1, 0, 0]},
    {"type": "plane", "point": [5, 0, 0], "normal": [-1, 0, 0]},
    {"type": "plane", "point": [0, -4, 0], "normal": [0, 1, 0]},
    {"type": "plane", "point": [0, 4, 0], "normal": [0, -1, 0]},
    {"type": "cylinder", "start": [-5, 1.5, 2.4], "end": [5, 1.5, 2.4], "radius": 0.1095375},
    {"type": "cylinder", "start": [-5, -1.5, 2.4], "end": [5, -1.5, 2.4], "radius": 0.0876}
  ]
})";

// The detected cylinder of radius nearest `radius` (by its free fit when it snapped).
nlohmann::json CylinderNear(const nlohmann::json& primitives, double radius) {
  nlohmann::json best;
  double best_error = INFINITY;
  for (const auto& p : primitives["scans"][0]["primitives"]) {
    if (p["type"] != "cylinder") continue;
    const double r =
        p.contains("free") ? p["free"]["radius"].get<double>() : p["radius"].get<double>();
    if (std::abs(r - radius) < best_error) {
      best_error = std::abs(r - radius);
      best = p;
    }
  }
  return best;
}

// Seed 000 §5.2 in detection: `--standard ansi` snaps the NPS 8 pipe (radius fixed to 109.5375
// mm, the free fit and the deviation reported) and says of the 175.2 mm one that no size is within
// the tolerance and which is nearest; `--snap-tolerance 0.012` snaps that one to NPS 6; without
// `--standard` nothing is snapped.
TEST(Detect, SnapsCylindersToStandardPipeSizesAndNamesTheNearestWhenNoneIsNear) {
  testing::TempDir d;
  std::ofstream(d.Sub("room.json")) << kPipeRoom;
  ASSERT_EQ(SimulateScan(d, {.scene = d.Sub("room.json"), .visitors = {"normals"}}).exit_code, 0);
  auto detect = [&](std::vector<std::string> extra) {
    std::vector<std::string> args{"detect", d.Sub("a"), "-o", "-", "-q"};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto run = Cli(args);
    EXPECT_EQ(run.exit_code, 0) << run.err;
    return run.exit_code == 0 ? nlohmann::json::parse(run.out) : nlohmann::json();
  };
  const nlohmann::json plain = detect({});
  const nlohmann::json plain_std = CylinderNear(plain, 0.1095375);
  ASSERT_FALSE(plain_std.is_null());
  EXPECT_FALSE(plain_std.contains("standard"));

  const nlohmann::json ansi = detect({"--standard", "ansi"});
  const nlohmann::json nps8 = CylinderNear(ansi, 0.1095375);
  ASSERT_FALSE(nps8.is_null());
  ASSERT_TRUE(nps8["standard"].is_object()) << nps8.dump();
  EXPECT_EQ(nps8["standard"]["name"], "NPS 8");
  EXPECT_NEAR(nps8["standard"]["outer_diameter"].get<double>(), 0.219075, 1e-6);
  EXPECT_DOUBLE_EQ(nps8["radius"].get<double>(), 0.219075 / 2);
  EXPECT_LT(std::abs(nps8["standard"]["deviation"].get<double>()), 0.003);
  EXPECT_NEAR(nps8["free"]["radius"].get<double>(), 0.1095375, 0.0015);
  const nlohmann::json odd = CylinderNear(ansi, 0.0876);
  ASSERT_FALSE(odd.is_null());
  EXPECT_TRUE(odd["standard"].is_null()) << odd.dump();
  const std::string why = odd.value("no_standard", "");
  EXPECT_NE(why.find("no size within"), std::string::npos) << why;
  EXPECT_NE(why.find("nearest ASME B36.10M NPS 6 (168.3 mm)"), std::string::npos) << why;
  EXPECT_EQ(odd["nearest_standard"]["name"], "NPS 6");
  EXPECT_NEAR(odd["nearest_standard"]["deviation"].get<double>(), 0.1752 - 0.168275, 0.002);
  EXPECT_NE(ansi["parameters"].get<std::string>().find("standard=asme"), std::string::npos);

  const nlohmann::json wide = detect({"--standard", "ansi", "--snap-tolerance", "0.012"});
  const nlohmann::json nps6 = CylinderNear(wide, 0.0876);
  ASSERT_FALSE(nps6.is_null());
  ASSERT_TRUE(nps6["standard"].is_object()) << nps6.dump();
  EXPECT_EQ(nps6["standard"]["name"], "NPS 6");
  EXPECT_DOUBLE_EQ(nps6["radius"].get<double>(), 0.168275 / 2);
  // The same declaration as fit's: a bad family is refused by name.
  const auto bad = Cli({"detect", d.Sub("a"), "-o", "-", "-q", "--standard", "din"});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("ansi"), std::string::npos) << bad.err;
}

// The simulated pipe rack (2048 × 1024, 2.1 M points: pipes, elbows, flanges, I-beams, walls,
// floor) takes about 10 s from simulation to score, hence the `slow` label (suite Slow*). Stated
// size: 1 500 visible clean points (the I-beams' narrow faces below it are the misses).
TEST(SlowDetectPipeRack, FindsNinetyFivePercentOfItsSurfacesWithFewFalseOnes) {
  testing::TempDir d;
  ASSERT_EQ(SimulateScan(d, {.scene = "pipe-rack", .grid = "2048x1024", .visitors = {"normals"}})
                .exit_code,
            0);
  ASSERT_EQ(Cli({"detect", d.Sub("a"), "-o", d.Sub("p.json"), "-q"}).exit_code, 0);
  std::ifstream in(d.Sub("p.json"));
  const nlohmann::json primitives = nlohmann::json::parse(in);
  const auto score = testing::ScoreDetection(d.Sub("a"), d.Sub("t.json"), d.Sub("l.bin"));
  ASSERT_TRUE(score.ok()) << score.status().ToString();
  const auto counts = testing::CountDetection(*score, Types(primitives), 1500, {});
  ExpectMostFoundFewFalse("pipe rack", counts, 50);
}

TEST_F(DetectHallTest, WallsAndFloorWithinAFifthOfADegreeAndAMillimetre) {
  const DetectedHall* hall = hall_;
  ASSERT_EQ(hall->exit_code, 0);
  const auto score =
      testing::ScoreDetection(hall->dir.Sub("a"), hall->dir.Sub("t.json"), hall->dir.Sub("l.bin"));
  ASSERT_TRUE(score.ok()) << score.status().ToString();
  const auto& scan = hall->primitives["scans"][0];
  const auto& pose = scan["pose"];
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k)
      rotation(i, k) = pose[4 * i + k];
    translation[i] = pose[4 * i + 3];
  }
  // The hall's inner faces (world frame): floor z = 0, walls y = ∓8, x = 0, x = 40.
  struct Face {
    std::string name;
    int face;
    Eigen::Vector3d normal, point;
  };
  const Face faces[] = {{"floor", 0, {0, 0, 1}, {20, 0, 0}},
                        {"south wall", 3, {0, 1, 0}, {20, -8, 6}},
                        {"north wall", 2, {0, -1, 0}, {20, 8, 6}},
                        {"west wall", 1, {1, 0, 0}, {0, 0, 6}},
                        {"east wall", 0, {-1, 0, 0}, {40, 0, 6}}};
  for (const Face& face : faces) {
    // The detected primitive holding most of the face's points.
    std::size_t truth = score->truth.size();
    for (std::size_t t = 0; t < score->truth.size(); ++t)
      if (score->truth[t].name == face.name && score->truth[t].face == face.face) truth = t;
    ASSERT_LT(truth, score->truth.size()) << face.name;
    std::uint32_t best = 0;
    std::uint64_t best_points = 0;
    for (const auto& [id, overlap] : score->overlap)
      if (overlap.count(truth) && overlap.at(truth) > best_points) {
        best = id;
        best_points = overlap.at(truth);
      }
    ASSERT_NE(best, 0u) << face.name << " not detected";
    const auto& primitives = scan["primitives"];
    const auto p = std::find_if(primitives.begin(), primitives.end(),
                                [&](const auto& j) { return j["id"] == best; });
    ASSERT_EQ((*p)["type"], "plane") << face.name;
    const Eigen::Vector3d n =
        rotation * Eigen::Vector3d((*p)["normal"][0], (*p)["normal"][1], (*p)["normal"][2]);
    const double offset = (*p)["offset"].get<double>() - n.dot(translation);
    const double angle = std::acos(std::min(1.0, std::abs(n.dot(face.normal))));
    EXPECT_LT(angle, 0.2 * kDegree) << face.name;
    EXPECT_LT(std::abs(n.dot(face.point) + offset), 0.001) << face.name;
  }
}

TEST_F(DetectHallTest, EachLongWallIsOnePrimitiveWithPiecesBetweenItsPilasters) {
  const DetectedHall* hall = hall_;
  ASSERT_EQ(hall->exit_code, 0);
  const auto score =
      testing::ScoreDetection(hall->dir.Sub("a"), hall->dir.Sub("t.json"), hall->dir.Sub("l.bin"));
  ASSERT_TRUE(score.ok()) << score.status().ToString();
  const auto& primitives = hall->primitives["scans"][0]["primitives"];
  // The inner faces of the south and north walls, seen between pilasters (seed 000 Fig. 9).
  for (const auto& [name, face] : {std::pair{"south wall", 3}, std::pair{"north wall", 2}}) {
    std::size_t truth = score->truth.size();
    for (std::size_t t = 0; t < score->truth.size(); ++t)
      if (score->truth[t].name == name && score->truth[t].face == face) truth = t;
    ASSERT_LT(truth, score->truth.size()) << name;
    std::uint64_t labelled = 0, best_points = 0;
    std::uint32_t best = 0;
    for (const auto& [id, overlap] : score->overlap)
      if (overlap.count(truth)) {
        labelled += overlap.at(truth);
        if (overlap.at(truth) > best_points) {
          best_points = overlap.at(truth);
          best = id;
        }
      }
    EXPECT_GE(best_points * 100, labelled * 95) << name << ": split over several primitives";
    const auto p = std::find_if(primitives.begin(), primitives.end(),
                                [&](const auto& j) { return j["id"] == best; });
    ASSERT_NE(p, primitives.end());
    EXPECT_GE((*p)["pieces"].size(), 3u) << name;
  }
}

TEST(Detect, WritesACompleteLabelsLayerAndRefusesAScanWithoutNormals) {
  testing::TempDir d;
  ASSERT_EQ(SimulateScan(d, {.scene = "hall", .grid = "360x180"}).exit_code, 0);
  const auto refused = Cli({"detect", d.Sub("a"), "-o", d.Sub("p.json")});
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("normals"), std::string::npos) << refused.err;
  ASSERT_EQ(Cli({"normals", d.Sub("a"), "-q"}).exit_code, 0);
  // An output that cannot be written fails before detection runs: no labels layer appears.
  const auto unwritable = Cli({"detect", d.Sub("a"), "-o", d.Sub("no/such/dir/p.json")});
  EXPECT_NE(unwritable.exit_code, 0);
  EXPECT_NE(unwritable.err.find("p.json: cannot create"), std::string::npos) << unwritable.err;
  EXPECT_EQ(Cli({"info", d.Sub("a"), "--json"}).out.find("\"labels\""), std::string::npos);
  const auto detected = Cli({"detect", d.Sub("a"), "--scan", "0", "-o", "-", "-q"});
  ASSERT_EQ(detected.exit_code, 0) << detected.err;
  const auto j = nlohmann::json::parse(detected.out);
  EXPECT_EQ(j["format"], "asbuilt-primitives");
  const auto& scan = j["scans"][0];
  ASSERT_FALSE(scan["primitives"].empty());
  std::uint64_t points = 0;
  for (const auto& p : scan["primitives"]) {
    points += p["points"].get<std::uint64_t>();
    EXPECT_FALSE(p["pieces"].empty());
    EXPECT_GT(p["points"].get<std::uint64_t>(), 0u);
  }
  EXPECT_EQ(points, scan["points_labelled"].get<std::uint64_t>());
  const auto info = Cli({"info", d.Sub("a"), "--json"});
  EXPECT_NE(info.out.find("\"labels\""), std::string::npos) << info.out;
  EXPECT_EQ(Cli({"verify", d.Sub("a")}).exit_code, 0);
}

TEST(Detect, ScansWithoutNormalsAreNamedBeforeAnyScanIsDetected) {
  // Two stations, normals on the first only: detect and model auto over both refuse at once,
  // naming the second, rather than detecting the first and failing on the second.
  testing::TempDir d;
  ASSERT_EQ(SimulateScan(d, {.scene = "hall", .grid = "360x180", .simulate = {"--stations", "2"}})
                .exit_code,
            0);
  ASSERT_EQ(Cli({"normals", d.Sub("a"), "--scan", "0", "-q"}).exit_code, 0);
  const auto detect = Cli({"detect", d.Sub("a"), "-o", d.Sub("p.json")});
  EXPECT_EQ(detect.exit_code, 2);
  EXPECT_NE(detect.err.find("-1) has no complete 'normals' layer"), std::string::npos)
      << detect.err;
  const auto model = Cli({"model", d.Sub("a"), "auto"});
  EXPECT_EQ(model.exit_code, 2);
  EXPECT_NE(model.err.find("scan 1 ("), std::string::npos) << model.err;
  EXPECT_EQ(Cli({"info", d.Sub("a"), "--json"}).out.find("\"labels\""), std::string::npos);
  EXPECT_EQ(Cli({"detect", d.Sub("a"), "--scan", "0", "-o", d.Sub("p.json"), "-q"}).exit_code, 0);
}

TEST(Detect, PipeRackPipeSeedsStopAtFlangesAndShoesAndLoadTheirTilesPlusOneRing) {
  testing::TempDir d;
  ASSERT_EQ(SimulateScan(d, {.scene = "pipe-rack", .grid = "1448x724", .visitors = {"normals"}})
                .exit_code,
            0);
  std::ifstream truth_file(d.Sub("t.json"));
  const auto truth = nlohmann::json::parse(truth_file);
  const auto& objects = truth["scene"]["objects"];
  const auto labels = sim::ReadLabelsFile(d.Sub("l.bin")).value().at(0);
  auto label_of = [&](CellCoord c) {
    return labels.labels[std::size_t{c.column} * labels.rows + c.row];
  };
  std::map<int, std::vector<CellCoord>> cells;  // clean visible cells per object
  for (std::uint32_t c = 0; c < labels.columns; ++c)
    for (std::uint32_t r = 0; r < labels.rows; ++r) {
      const std::int32_t label = label_of({c, r});
      if (label >= 0 && !(label & (3 << 29))) cells[label].push_back({c, r});
    }
  StoreOptions read;
  read.read_only = true;
  auto store = OpenArchive(d.Sub("a"), read).value();
  const ScanInfo scan = ReadScans(*store).value().at(0);
  int pipes = 0, clean = 0, most = 0;
  std::string leaks;
  for (const auto& object : objects) {
    if (object.value("role", "") != "pipe") continue;
    const int id = object["id"];
    const auto& own = cells[id];
    if (own.size() < 200) continue;
    // The seed: the pipe's cells within 3 cells of its middle one (the middle row of its middle
    // column, away from its silhouette).
    std::vector<CellCoord> column;
    for (const CellCoord& c : own)
      if (c.column == own[own.size() / 2].column) column.push_back(c);
    const CellCoord middle = column[column.size() / 2];
    std::vector<CellCoord> seed;
    for (const CellCoord& c : own)
      if (std::abs(int(c.column) - int(middle.column)) <= 3 &&
          std::abs(int(c.row) - int(middle.row)) <= 3)
        seed.push_back(c);
    auto tiles = SurfaceTiles::Open(*store, scan, 64u << 20).value();
    auto grown = GrowSurfaceFromSeed(*tiles, seed, PrimitiveType::kCylinder, {});
    if (!grown.ok()) continue;  // a seed too thin to fit counts as not clean
    ++pipes;
    // Points on other objects (flanges, shoes, supports, walls); mixed pixels and outliers of
    // this pipe's silhouette are not a leak.
    std::map<std::string, int> off;
    std::set<std::uint32_t> region_tiles;
    int on = 0;
    for (const SurfacePoint& p : grown->points) {
      region_tiles.insert(p.tile);
      const auto tile = tiles->Tile(p.tile).value();
      const CellCoord c = tiles->grid().CellAt(tile->coord, tile->cells[p.point]);
      const std::int32_t label = label_of(c);
      if (label < 0 || (label & (3 << 29))) continue;
      if (label == id) {
        ++on;
      } else {
        ++off[objects[label].value("role", "?")];
      }
    }
    // A fitting tangent to the pipe at its seam (an elbow, a reducer's small end, a tee) lies
    // within the distance tolerance for a row or two: that band is no leak. Anything else (a
    // flange, a shoe, steel, a wall, the floor) is.
    int tangent = 0, other = 0;
    for (const auto& [role, count] : off)
      (role == "elbow" || role == "reducer" || role == "tee" ? tangent : other) += count;
    if (other * 200 <= on && tangent * 50 <= on) {
      ++clean;
    } else {
      leaks += "\n  " + object["name"].get<std::string>() + ":";
      for (const auto& [role, count] : off)
        leaks += " " + std::to_string(count) + " on " + role;
    }
    // Most of it: thin far pipes (3 cells across) lose cells whose 5 × 5 normals window reaches
    // the background.
    if (2 * on > int(own.size())) ++most;
    // Tiles decoded: the region's, and at most their first ring (the azimuth wraps).
    const int tile_cols = tiles->grid().tile_cols();
    for (std::uint32_t t : tiles->TouchedTiles()) {
      bool near = false;
      for (std::uint32_t r : region_tiles) {
        const int dc = std::abs(int(r % tile_cols) - int(t % tile_cols));
        near = near || (std::abs(int(r / tile_cols) - int(t / tile_cols)) <= 1 &&
                        std::min(dc, tile_cols - dc) <= 1);
      }
      EXPECT_TRUE(near) << object["name"] << ": tile " << t << " is not near the region";
    }
  }
  ASSERT_GE(pipes, 8);
  EXPECT_GE(clean * 100, pipes * 95) << clean << " of " << pipes << " clean; leaks:" << leaks;
  EXPECT_GE(most * 100, pipes * 90) << most << " of " << pipes << " grew over most of their cells";
}

}  // namespace
}  // namespace asbuilt
