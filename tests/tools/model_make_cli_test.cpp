// `asbuilt model ARCHIVE auto|from-fit|connect|resize`, `asbuilt export-model` and `image
// --model` as a user runs them: a simulated run of pipe with a flange pair, a tee and an elbow
// modelled automatically and exported as a STEP that reads back valid; pipes joined by hand;
// sizes stepped; features made from a detection's surfaces; the simulated pipe rack against its
// truth (slow).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "algorithms/model/feature_json.hpp"
#include "tests/support/model_truth.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::SimulateScan;

// An NPS 8 run at z = 3 with a flange pair at x = 5, a branch up at x = 2 and a long-radius
// elbow down at x = 8 to a riser; the scanner 2 m in front of it.
constexpr const char* kRunScene = R"({
  "name": "run", "stations": [{"position": [4, 0, 1.6]}],
  "objects": [
    {"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "role": "floor", "name": "floor"},
    {"type": "cylinder", "start": [-1, 2, 3], "end": [4.971, 2, 3], "radius": 0.10955, "role": "pipe", "name": "pipe a"},
    {"type": "cylinder", "start": [4.971, 2, 3], "end": [5.0, 2, 3], "radius": 0.17145, "caps": true, "role": "flange", "name": "flange a"},
    {"type": "cylinder", "start": [5.0, 2, 3], "end": [5.029, 2, 3], "radius": 0.17145, "caps": true, "role": "flange", "name": "flange b"},
    {"type": "cylinder", "start": [5.029, 2, 3], "end": [8, 2, 3], "radius": 0.10955, "role": "pipe", "name": "pipe b"},
    {"type": "torus", "center": [8, 2, 2.6952], "axis": [0, 1, 0], "start_direction": [0, 0, 1], "major_radius": 0.3048, "minor_radius": 0.10955, "sweep_deg": 90, "role": "elbow", "name": "elbow"},
    {"type": "cylinder", "start": [8.3048, 2, 2.6952], "end": [8.3048, 2, 0.3], "radius": 0.10955, "role": "pipe", "name": "riser"},
    {"type": "cylinder", "start": [2, 2, 3], "end": [2, 2, 4.5], "radius": 0.10955, "role": "tee", "name": "branch"}
  ]})";

std::string WriteFile(const testing::TempDir& dir, const std::string& name,
                      const std::string& text) {
  std::ofstream(dir.Sub(name)) << text;
  return dir.Sub(name);
}

nlohmann::json Json(const testing::CommandResult& r) {
  return nlohmann::json::parse(r.out);
}

std::vector<Feature> Features(const nlohmann::json& j) {
  std::vector<Feature> features;
  for (const auto& f : j)
    features.push_back(*FeatureFromJson(f));
  return features;
}

TEST(ModelMakeCli, AutoModelsARunWithFlangesATeeAndAnElbowAndExportsAValidStep) {
  testing::TempDir d;
  const std::string scene = WriteFile(d, "run.json", kRunScene);
  ASSERT_EQ(
      SimulateScan(d, {.scene = scene, .grid = "2880x1200", .visitors = {"normals"}}).exit_code, 0);
  const auto made = Cli({"model", d.Sub("a"), "auto", "--json", "-q"});
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const nlohmann::json result = Json(made);
  EXPECT_EQ(result["counts"]["elbows"], 1);
  EXPECT_EQ(result["counts"]["tees"], 1);
  EXPECT_EQ(result["counts"]["flanges"], 2);
  EXPECT_EQ(result["counts"]["pipes"],
            5);  // before the tee, after it, after the flanges, riser, branch
  const auto features = Features(result["features"]);
  for (const Feature& f : features) {
    ASSERT_FALSE(f.sources.empty()) << f.name;
    EXPECT_EQ(f.sources[0].scan_id, 0u);
    if (const auto* e = std::get_if<ElbowFeature>(&f.geometry)) {
      EXPECT_NEAR(e->centre[0], 8, 0.005);
      EXPECT_NEAR(e->centre[2], 2.6952, 0.005);
      EXPECT_NEAR(e->bend_radius, 0.3048, 1e-9);
    }
  }
  // `info` says what the model holds.
  const auto info = Cli({"info", d.Sub("a")});
  EXPECT_NE(info.out.find("model: version 1, " + std::to_string(features.size()) + " features ("),
            std::string::npos)
      << info.out;
  // The model's solids go out as a STEP assembly that reads back valid with the same volumes.
  const auto step = Cli({"export-model", d.Sub("a"), "-o", d.Sub("m.step"), "--check", "--json"});
  ASSERT_EQ(step.exit_code, 0) << step.err;
  const nlohmann::json written = Json(step);
  EXPECT_EQ(written["exported"], features.size());
  EXPECT_EQ(written["check"]["solids"], features.size());
  EXPECT_LT(written["check"]["relative_error"].get<double>(), 1e-6);
  double volume = 0;
  for (const Feature& f : features)
    volume += testing::AnalyticVolume(f);
  EXPECT_NEAR(written["volume_m3"].get<double>(), volume, 1e-6 * volume);
  {  // In metres, as documented, from the first STEP write of a process (it once came out in mm).
    std::ifstream in(d.Sub("m.step"));
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("SI_UNIT($,.METRE.)"), std::string::npos);
    EXPECT_EQ(text.find("SI_UNIT(.MILLI.,.METRE.)"), std::string::npos);
  }
  ASSERT_EQ(Cli({"export-model", d.Sub("a"), "-o", d.Sub("m.stl"), "-q"}).exit_code, 0);
  EXPECT_GT(std::ifstream(d.Sub("m.stl"), std::ios::ate).tellg(), 1000);
  // The outlines over the scan's image.
  const auto image = Cli({"image", d.Sub("a"), "--scan", "0", "--model", "-o", d.Sub("i.png")});
  ASSERT_EQ(image.exit_code, 0) << image.err;
  EXPECT_NE(image.out.find("outlines of " + std::to_string(features.size()) + " model features"),
            std::string::npos)
      << image.out;
  // And over a perspective view towards the run (the scanner looks along +y at it).
  const auto view = Cli({"view", d.Sub("a"), "--scan", "0", "--yaw", "90", "--pitch", "20", "--fov",
                         "90", "--size", "400x300", "--model", "-o", d.Sub("v.png")});
  ASSERT_EQ(view.exit_code, 0) << view.err;
  EXPECT_NE(view.out.find("outlines of " + std::to_string(features.size()) + " model features"),
            std::string::npos)
      << view.out;
  EXPECT_EQ(view.out.find("(0 pixels)"), std::string::npos) << view.out;
  // A second run refuses to duplicate the first; --replace makes it again as one version.
  const auto again = Cli({"model", d.Sub("a"), "auto", "-q"});
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_NE(again.err.find("--replace"), std::string::npos) << again.err;
  ASSERT_EQ(Cli({"model", d.Sub("a"), "auto", "--replace", "-q"}).exit_code, 0);
  const auto listed = Cli({"model", d.Sub("a"), "list", "--json"});
  EXPECT_EQ(Json(listed)["features"].size(), features.size());
  ASSERT_EQ(Cli({"model", d.Sub("a"), "undo"}).exit_code, 0);
  const auto history = Cli({"model", d.Sub("a"), "history", "--json"});
  EXPECT_EQ(Json(history)["head"], 1);
}

// An NPS 8 run at z = 3 reducing to NPS 6 at x = 4 by a concentric ASME B16.9 reducer (152 mm
// end to end), the scanner 2.4 m in front of it: detection fits the pipes either side (the cone
// holds a few hundred points), and the modelling places the reducer between their facing ends.
constexpr const char* kReducerScene = R"({
  "name": "reducer", "stations": [{"position": [4, 0, 1.6]}],
  "objects": [
    {"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "role": "floor", "name": "floor"},
    {"type": "cylinder", "start": [0, 2, 3], "end": [4, 2, 3], "radius": 0.10955, "role": "pipe", "name": "NPS 8"},
    {"type": "cone", "start": [4, 2, 3], "end": [4.152, 2, 3], "start_radius": 0.10955, "end_radius": 0.0841375, "role": "reducer", "name": "reducer"},
    {"type": "cylinder", "start": [4.152, 2, 3], "end": [8, 2, 3], "radius": 0.0841375, "role": "pipe", "name": "NPS 6"}
  ]})";

TEST(ModelMakeCli, AutoModelsASimulatedReducerBetweenCoaxialPipesOfTwoSizes) {
  testing::TempDir d;
  const std::string scene = WriteFile(d, "reducer.json", kReducerScene);
  ASSERT_EQ(
      SimulateScan(d, {.scene = scene, .grid = "2048x1024", .visitors = {"normals"}}).exit_code, 0);
  const auto made = Cli({"model", d.Sub("a"), "auto", "--json", "-q"});
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const nlohmann::json result = Json(made);
  EXPECT_EQ(result["counts"]["reducers"], 1);
  EXPECT_EQ(result["counts"]["pipes"], 2);
  const auto features = Features(result["features"]);
  const auto truth = testing::ReadTruthParts(d.Sub("t.json"), d.Sub("l.bin"));
  ASSERT_TRUE(truth.ok()) << truth.status().ToString();
  const testing::ModelScore score = testing::ScoreModel(features, *truth, 100);
  const testing::RoleScore& reducers = score.roles.at("reducer");
  ASSERT_EQ(reducers.truth, 1);
  EXPECT_EQ(reducers.found, 1) << (reducers.missed.empty() ? "" : reducers.missed[0]);
  EXPECT_LE(reducers.max_centre_line_error, 0.005);
  EXPECT_LE(reducers.max_volume_error, 0.01);
  EXPECT_EQ(score.false_features, 0);
  for (const Feature& f : features)
    if (const auto* r = std::get_if<ReducerFeature>(&f.geometry)) {
      EXPECT_NEAR(std::abs(r->end[0] - r->start[0]), 0.1524, 1e-6);  // ASME B16.9 H, NPS 8 × 6
      EXPECT_NEAR(0.5 * (r->start[0] + r->end[0]), 4.076, 0.02);
      EXPECT_EQ(f.connections.size(), 2u);
    }
}

TEST(ModelMakeCli, ConnectJoinsPipesByAnElbowAndRefusesPipesThatDoNotMeet) {
  testing::TempDir d;
  ASSERT_EQ(SimulateScan(d, {.scene = "pipe-rack", .grid = "64x32"}).exit_code, 0);
  const std::string a = d.Sub("a");
  auto add = [&](const char* start, const char* end) {
    return Cli({"model", a, "add", "pipe", "--start", start, "--end", end, "--diameter", "0.219075",
                "-q"});
  };
  ASSERT_EQ(add("0,0,3", "3.9,0,3").exit_code, 0);
  ASSERT_EQ(add("4,0,2.9", "4,0,0.5").exit_code, 0);
  const auto joined = Cli({"model", a, "connect", "1", "2", "--json"});
  ASSERT_EQ(joined.exit_code, 0) << joined.err;
  const auto model = Features(Json(Cli({"model", a, "list", "--json"}))["features"]);
  ASSERT_EQ(model.size(), 3u);
  const auto* elbow = std::get_if<ElbowFeature>(&model[2].geometry);
  ASSERT_NE(elbow, nullptr);
  EXPECT_NEAR(elbow->bend_radius, 0.3048, 1e-9);  // NPS 8 long radius
  EXPECT_EQ(model[2].connections.size(), 2u);
  EXPECT_NEAR(std::get<PipeFeature>(model[0].geometry).end[0], 4 - 0.3048, 1e-9);
  // Skew pipes: refused with the reason, the model as it was.
  ASSERT_EQ(add("10,0,3", "12,0,3").exit_code, 0);
  ASSERT_EQ(add("13,0.05,2.9", "13,0.05,0.5").exit_code, 0);
  const auto before = Cli({"model", a, "history", "--json"});
  const auto skew = Cli({"model", a, "connect", "4", "5"});
  EXPECT_EQ(skew.exit_code, 1);
  EXPECT_NE(skew.err.find("no fitting joins features 4 and 5"), std::string::npos) << skew.err;
  EXPECT_NE(skew.err.find("50.0 mm apart"), std::string::npos) << skew.err;
  EXPECT_EQ(Cli({"model", a, "history", "--json"}).out, before.out);
  // Resize steps to the next standard size; the elbow takes that size's bend radius.
  ASSERT_EQ(Cli({"model", a, "resize", "1", "3", "-q"}).exit_code, 0);
  const auto resized = Features(Json(Cli({"model", a, "list", "--json"}))["features"]);
  EXPECT_NEAR(std::get<PipeFeature>(resized[0].geometry).outer_diameter, 0.273050, 1e-9);
  EXPECT_EQ(resized[0].standard.size, "NPS 10");
  EXPECT_NEAR(std::get<ElbowFeature>(resized[2].geometry).bend_radius, 0.381, 1e-9);
  const auto ball = Cli({"model", a, "add", "ball", "--centre", "0,0,0", "--radius", "1", "-q"});
  ASSERT_EQ(ball.exit_code, 0) << ball.err;
  const auto not_sized = Cli({"model", a, "resize", "6"});
  EXPECT_EQ(not_sized.exit_code, 1);
  EXPECT_NE(not_sized.err.find("resize takes pipes, elbows and flanges"), std::string::npos);
}

TEST(ModelMakeCli, FromFitMakesAPipeAFlangeAndAPrismFromADetectionsSurfaces) {
  testing::TempDir d;
  const std::string scene = WriteFile(d, "run.json", kRunScene);
  ASSERT_EQ(
      SimulateScan(d, {.scene = scene, .grid = "1440x600", .visitors = {"normals"}}).exit_code, 0);
  ASSERT_EQ(Cli({"detect", d.Sub("a"), "-o", d.Sub("p.json"), "-q"}).exit_code, 0);
  std::ifstream in(d.Sub("p.json"));
  const nlohmann::json detection = nlohmann::json::parse(in);
  int run = 0, floor = 0;
  std::uint64_t run_points = 0;
  for (const auto& p : detection["scans"][0]["primitives"]) {
    if (p["type"] == "cylinder" && p["points"].get<std::uint64_t>() > run_points) {
      run = p["id"];
      run_points = p["points"];
    }
    if (p["type"] == "plane" && std::abs(p["normal"][2].get<double>()) > 0.99) floor = p["id"];
  }
  ASSERT_NE(run, 0);
  ASSERT_NE(floor, 0);
  const std::string a = d.Sub("a"), surface = d.Sub("p.json");
  const auto pipe = Cli({"model", a, "from-fit", "--surface", surface, "--primitive",
                         std::to_string(run), "--as", "pipe", "--json"});
  ASSERT_EQ(pipe.exit_code, 0) << pipe.err;
  const Feature made = *FeatureFromJson(Json(pipe)["features"][0]);
  EXPECT_EQ(made.standard.size, "NPS 8");
  EXPECT_NEAR(std::get<PipeFeature>(made.geometry).start[2], 3, 0.002);
  EXPECT_EQ(made.sources[0].primitive_label, static_cast<std::uint32_t>(run));
  // A flange traced on the floor by three rim points of a 342.9 mm circle (NPS 8, class 150).
  const auto flange = Cli({"model", a, "from-fit", "--surface", surface, "--primitive",
                           std::to_string(floor), "--as", "flange", "--rim", "1.17145,1,0", "--rim",
                           "1,1.17145,0", "--rim", "0.82855,1,0", "--json"});
  ASSERT_EQ(flange.exit_code, 0) << flange.err;
  const Feature f = *FeatureFromJson(Json(flange)["features"][0]);
  EXPECT_EQ(f.standard.size, "NPS 8");
  EXPECT_NEAR(std::get<FlangeFeature>(f.geometry).face[2], 0, 0.003);
  const auto prism = Cli({"model",
                          a,
                          "from-fit",
                          "--surface",
                          surface,
                          "--primitive",
                          std::to_string(floor),
                          "--as",
                          "prism",
                          "--trace",
                          "0,0,0",
                          "--trace",
                          "2,0.02,0",
                          "--trace",
                          "2.01,1,0",
                          "--trace",
                          "0,1,0",
                          "--thickness",
                          "0.2",
                          "--json"});
  ASSERT_EQ(prism.exit_code, 0) << prism.err;
  EXPECT_EQ(Json(prism)["features"][0]["polygon"].size(), 4u);
  const auto wrong = Cli({"model", a, "from-fit", "--surface", surface, "--primitive",
                          std::to_string(floor), "--as", "pipe"});
  EXPECT_NE(wrong.exit_code, 0);
  EXPECT_NE(wrong.err.find("a pipe needs a cylinder"), std::string::npos) << wrong.err;
}

// The simulated pipe rack from four stations along it (2048 × 1024 each, 8.4 M points): about
// three minutes from simulation to score, hence the `slow` label. Truth parts with 1 500 visible
// points for the recall (elbows at range hold fewer: they are scored from 300).
TEST(SlowModelPipeRack, FindsThePipesAndElbowsWithTheirSizesAndFewFalseParts) {
  testing::TempDir d;
  const std::string stations =
      WriteFile(d, "stations.json",
                R"({"stations": [{"position": [6, 0, 1.6]}, {"position": [20, 0, 1.6]},
                       {"position": [34, 0, 1.6]}, {"position": [48, 0, 1.6]}]})");
  ASSERT_EQ(SimulateScan(d, {.scene = "pipe-rack",
                             .grid = "2048x1024",
                             .simulate = {"--stations", stations},
                             .visitors = {"normals"}})
                .exit_code,
            0);
  const auto made = Cli({"model", d.Sub("a"), "auto", "--json", "-q"});
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const auto features = Features(Json(made)["features"]);
  const auto truth = testing::ReadTruthParts(d.Sub("t.json"), d.Sub("l.bin"));
  ASSERT_TRUE(truth.ok()) << truth.status().ToString();
  const testing::ModelScore score = testing::ScoreModel(features, *truth, 1500);
  const testing::RoleScore& pipes = score.roles.at("pipe");
  EXPECT_GE(pipes.found, 0.95 * pipes.truth) << pipes.found << " of " << pipes.truth;
  // Sized right, of those found (54 of 54 since pipes4; 51 before): the NPS 3 and 80A lines'
  // outside diameters differ by 0.2 mm, under the fits' noise; their flanges' rims (190.5 against
  // 185 mm) decide each run's family, and a pipe bolted to a pair takes its run's
  // (pipe_family.hpp). A run no flange decides is listed as ambiguous.
  EXPECT_GE(pipes.size_right, 0.98 * pipes.found) << pipes.size_right << " of " << pipes.found;
  EXPECT_FALSE(Json(made)["ambiguous"].is_null());
  EXPECT_LE(pipes.max_centre_line_error, 0.005);
  // Open ends carried on along the points past where detection stopped (the first pipe of each
  // line hidden behind bent 0's beam; end_search.hpp): 36 of 54 within 1 % (22 before); flange
  // pairs found by their faces (over a shoe, at range), the JIS 100A line's rims looked for at
  // both families' radii, pairs at a run's end where the pipe goes on, open ends brought to a
  // pair's far face, and pipes cut at a tee scored with the tee's run (model_truth.hpp): 50.
  // 54 since pipes5: the NPS 3 line's pair at x = 24 shown by 6 face points over two bins, the
  // 80A line's by 5 and 2 (few-point windows a pair wide), line 7's NPS 10 pipe meeting the
  // reducer bolted to the pair before it (its cone hidden behind the pair).
  EXPECT_GE(pipes.volume_within_1_percent, 0.95 * pipes.truth) << pipes.volume_within_1_percent;
  // Both of the rack's reducers (NPS 12 × 10 on line 7, NPS 8 × 6 on line 1) are made, each
  // bolted to its pair's far face; neither shows 100 points, so the scorer cannot count them.
  EXPECT_EQ(Json(made)["counts"]["reducers"], 2) << Json(made)["counts"].dump();
  // 1 of 205 since pipes4 (a blind flange where the NPS 3 line went on, gone); 2 of 184 before.
  EXPECT_LE(score.false_features, 0.02 * score.features) << score.false_features;
  // The NPS 6 riser at x = 50 (seen from the last station only, at 3.3 m) is detected as a
  // cylinder, not as two planes on its flanks (range noise there is as large as a plane strip's
  // sagitta; algorithms/detect_strip.cpp's IsCurved), so its pipe and elbow are made.
  for (const std::string& missed : pipes.missed)
    EXPECT_EQ(missed.find("line 1 NPS 6 riser"), std::string::npos) << missed;
  // Steel: the bents' and bays' H-beams (JIS G 3192), found from their planes and the points
  // around them; a column beside a station, seen edge on, is not always sized (W12x65 for H
  // 300x300), and a beam's length is its seen extent.
  const testing::RoleScore& steel = score.roles.at("steel");
  EXPECT_GE(steel.truth, 50);
  EXPECT_GE(steel.found, 0.95 * steel.truth) << steel.found << " of " << steel.truth;
  EXPECT_EQ(steel.size_right, steel.found);
  EXPECT_LE(steel.max_axis_angle, std::acos(-1.0) / 180);
  // 5 mm since steel3 (8 before): the column between the x = 34 and x = 48 stations, whose web
  // neither sees, placed across only by where its flange faces end (7.3 mm off), and bent 2's y−
  // column, its flange edges cut short by the silhouettes (11 mm off, a false part and a miss),
  // are moved onto their row's line (steel_frame.hpp): every member within 2.4 mm.
  EXPECT_LE(steel.max_centre_line_error, 0.005);
  EXPECT_GE(steel.length_within_2_percent, 0.85 * steel.truth);
  // Braces: the X-bracing's 80 mm square bars (JIS G 3191 SQ 80), found on the diagonals of their
  // one plane piece, and bay 4's four (no plane detected on them) as copies of those by the
  // columns' pitch where the points hold them (steel_repeat.hpp): 12 of 12 since steel4 (8
  // before), sized; ending at their feet, not on the floor past them: 12 within 2 % (3 before).
  const testing::RoleScore& braces = score.roles.at("brace");
  EXPECT_EQ(braces.truth, 12);
  EXPECT_GE(braces.found, braces.truth - 1) << braces.found << " of " << braces.truth;
  EXPECT_EQ(braces.size_right, braces.found);
  EXPECT_GE(braces.length_within_2_percent, braces.truth - 2) << braces.length_within_2_percent;
  const testing::ModelScore fittings = testing::ScoreModel(features, *truth, 300);
  const testing::RoleScore& elbows = fittings.roles.at("elbow");
  EXPECT_GE(elbows.found, 0.8 * elbows.truth) << elbows.found << " of " << elbows.truth;
  EXPECT_EQ(elbows.volume_within_1_percent, elbows.found);
  // Flanges: their rims, too narrow to seed at range, are found in the points around each run.
  const testing::RoleScore& flanges = fittings.roles.at("flange");
  EXPECT_GE(flanges.found, 0.85 * flanges.truth) << flanges.found << " of " << flanges.truth;
  // Tees: the branches detection misses are found in the points around each run.
  const testing::RoleScore& tees = fittings.roles.at("tee");
  EXPECT_GE(tees.truth, 2);
  EXPECT_GE(tees.found, 0.85 * tees.truth) << tees.found << " of " << tees.truth;
  const auto step = Cli({"export-model", d.Sub("a"), "-o", d.Sub("rack.step"), "--check", "-q"});
  EXPECT_EQ(step.exit_code, 0) << step.err;
}

// Seed 000 Fig 12: the arches of a hall that the station cannot see are modelled by copying one
// it sees. The simulated hall from its nave (about 20 s from simulation to the copies, hence
// `slow`): the south arcade's arch over x = 20 is detected and made an arch; three copies each
// way at the 5 m bay give all seven, the three the detection missed among them, on the truth.
TEST(SlowModelHall, OccludedArchesAreMadeByCopyingADetectedOne) {
  testing::TempDir d;
  ASSERT_EQ(SimulateScan(d, {.scene = "hall", .visitors = {"normals"}}).exit_code, 0);
  ASSERT_EQ(Cli({"detect", d.Sub("a"), "-o", d.Sub("p.json"), "-q"}).exit_code, 0);
  std::ifstream in(d.Sub("p.json"));
  const nlohmann::json detection = nlohmann::json::parse(in);
  const auto& scan = detection["scans"][0];
  const auto& pose = scan["pose"];
  // The south arcade arch over world x = 20 (the scanner stands at x = 20, y = 0).
  int arch = 0;
  for (const auto& p : scan["primitives"]) {
    if (p["type"] != "torus") continue;
    const double x = p["center"][0].get<double>() + pose[3].get<double>();
    const double y = p["center"][1].get<double>() + pose[7].get<double>();
    if (std::abs(x - 20) < 0.05 && std::abs(y + 4) < 0.05 &&
        std::abs(p["major_radius"].get<double>() - 2.05) < 0.01)
      arch = p["id"];
  }
  ASSERT_NE(arch, 0) << "the arch over the station was not detected";
  const std::string a = d.Sub("a");
  ASSERT_EQ(Cli({"model", a, "from-fit", "--surface", d.Sub("p.json"), "--primitive",
                 std::to_string(arch), "--as", "arch", "-q"})
                .exit_code,
            0);
  ASSERT_EQ(Cli({"model", a, "copy", "1", "--count", "3", "--step", "5,0,0", "-q"}).exit_code, 0);
  ASSERT_EQ(Cli({"model", a, "copy", "1", "--count", "3", "--step", "-5,0,0", "-q"}).exit_code, 0);
  const auto model = Features(Json(Cli({"model", a, "list", "--json"}))["features"]);
  ASSERT_EQ(model.size(), 7u);
  std::ifstream truth_in(d.Sub("t.json"));
  const nlohmann::json truth = nlohmann::json::parse(truth_in);
  int matched = 0;
  for (const auto& o : truth["scene"]["objects"]) {
    if (o["name"].get<std::string>().rfind("arcade arch S", 0) != 0) continue;
    bool found = false;
    for (const Feature& f : model) {
      const auto& e = std::get<ElbowFeature>(f.geometry);
      found |= std::hypot(e.centre[0] - o["center"][0].get<double>(),
                          e.centre[1] - o["center"][1].get<double>(),
                          e.centre[2] - o["center"][2].get<double>()) < 0.01 &&
               std::abs(e.bend_radius - o["major_radius"].get<double>()) < 0.005 &&
               std::abs(e.outer_diameter - 2 * o["minor_radius"].get<double>()) < 0.005 &&
               std::abs(e.angle - std::acos(-1.0)) < 1e-9;
    }
    EXPECT_TRUE(found) << o["name"];
    matched += found;
  }
  EXPECT_EQ(matched, 7);
  EXPECT_EQ(Cli({"export-model", a, "-o", d.Sub("hall.step"), "--check", "-q"}).exit_code, 0);
}

}  // namespace
}  // namespace asbuilt
