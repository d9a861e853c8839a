// `asbuilt register` as a user runs it, on stations of the simulated hall whose true poses are the
// PTX headers ingest wrote (read before perturbing through the pose history): a pair and a site
// registered within the issue's target from 30° / 2 m; without the translation prior (the hall
// is periodic) their doubtful results flagged and not written, a flagged result
// written on request as one pose version that undo takes back, --dry-run, and bad input (scans
// that do not overlap, a corridor, wrong and malformed match files, conflicting modes) ending in
// a clear error or a flagged result that is not written. The monument and the corridor go
// through the global alignment (40–110 s on the 2-core VM): the Slow suite.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <random>

#include "storage/rigid_transform.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::CommandResult;
using testing::TempDir;

nlohmann::json Parse(const CommandResult& r) {
  return nlohmann::json::parse(r.out, nullptr, false);
}

std::map<std::uint32_t, RigidTransform> Poses(const std::string& archive) {
  const CommandResult r = Cli({"pose", archive, "list", "--json"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::map<std::uint32_t, RigidTransform> poses;
  const nlohmann::json doc = Parse(r);
  const nlohmann::json& list = doc.at("scans");
  for (const auto& s : list) {
    const auto id = s.at("id").get<std::uint32_t>();
    const auto m = s.at("pose").at("matrix").get<std::array<double, 16>>();
    poses[id] = *FromPose(m);
  }
  return poses;
}

std::uint64_t PoseVersionOf(const std::string& archive) {
  const CommandResult r = Cli({"pose", archive, "history", "--json"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = Parse(r);
  if (!j.is_object() || !j.contains("head") || !j["head"].is_number_unsigned()) {
    ADD_FAILURE() << "pose history --json: " << r.out;
    return ~std::uint64_t{0};
  }
  return j["head"].get<std::uint64_t>();
}

std::string Numbers(const std::array<double, 16>& m) {
  std::string text;
  for (const double v : m) {
    char part[40];
    std::snprintf(part, sizeof part, "%s%.17g", text.empty() ? "" : ",", v);
    text += part;
  }
  return text;
}

void SetPose(const std::string& archive, std::uint32_t scan, const RigidTransform& pose) {
  const CommandResult r = Cli({"pose", archive, "set", "--scan", std::to_string(scan), "--pose",
                               Numbers(ToPose(pose)), "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
}

// `pose` turned by `degrees` about a random axis through the scanner and moved by `metres`.
RigidTransform Perturbed(const RigidTransform& pose, double degrees, double metres,
                         std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  const Vec3 axis{normal(rng), normal(rng), normal(rng)};
  Vec3 shift{normal(rng), normal(rng), normal(rng)};
  const double s = std::hypot(shift[0], shift[1], shift[2]);
  for (double& x : shift)
    x *= metres / s;
  // Turned about the scanner's own position, then shifted.
  const RigidTransform turn = *FromAxisAngle(axis, degrees, {0, 0, 0});
  RigidTransform out = Compose(turn, RigidTransform{pose.rotation, {0, 0, 0}});
  for (int k = 0; k < 3; ++k)
    out.translation[k] = pose.translation[k] + shift[k];
  return out;
}

// A hall archive of `stations` stations with normals, made once per grid and copied per test.
std::string HallArchive(const TempDir& dir, int stations, const std::string& grid) {
  static std::map<std::string, std::unique_ptr<TempDir>> made;
  const std::string key = std::to_string(stations) + "@" + grid;
  auto& source = made[key];
  if (!source) {
    source = std::make_unique<TempDir>();
    const auto sim = Cli({"simulate", "--scene", "hall", "--stations", std::to_string(stations),
                          "--grid", grid, "-o", source->Sub("h.ptx"), "-q"});
    EXPECT_EQ(sim.exit_code, 0) << sim.err;
    EXPECT_EQ(Cli({"ingest", source->Sub("a"), source->Sub("h.ptx"), "-q"}).exit_code, 0);
    EXPECT_EQ(Cli({"normals", source->Sub("a"), "-q"}).exit_code, 0);
  }
  std::filesystem::copy(source->Sub("a"), dir.Sub("a"), std::filesystem::copy_options::recursive);
  return dir.Sub("a");
}

// The simulated hall is periodic (columns every 5 m) and symmetric under a half turn; two of its
// stations share only the long wall edges (parallel lines) and the end walls (planes), while each
// has lines on the columns near it. The line matching slides its poses along the shared lines onto
// plane pairs, the current poses bound it to metres, and ICP from each distinct candidate is
// judged by visibility: the pair comes back within the issue's target, unflagged, and is written.
TEST(RegisterCli, AHallPairFrom30Degrees2MetresRegistersWithinTheTarget) {
  TempDir dir;
  const std::string a = HallArchive(dir, 3, "720x360");
  const auto truth = Poses(a);
  std::mt19937_64 rng(3);
  SetPose(a, 1, Perturbed(truth.at(1), 30, 2, rng));
  const CommandResult r = Cli({"register", a, "--scan", "1", "--to", "0", "--json", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = Parse(r);
  EXPECT_TRUE(j.at("written").get<bool>());
  EXPECT_TRUE(j.at("flags").empty()) << j.at("flags").dump();
  EXPECT_EQ(j.at("registration").at("method"), "lines+icp");
  const RigidTransform pose = Poses(a).at(1);
  const double degrees = RotationErrorDegrees(pose, truth.at(1));
  const double metres = TranslationError(pose, truth.at(1));
  std::printf("hall pair 1 -> 0 from 30 deg / 2 m: %.5f deg, %.3f mm from the truth\n", degrees,
              1e3 * metres);
  EXPECT_LT(degrees, 0.02);
  EXPECT_LT(metres, 0.002);
}

// ICP alone from 2 m along the hall falls into a local minimum: floor, walls and ceiling fit as
// tightly as under the truth, the columns do not correspond. The visibility test after ICP sees it
// (the other scanner saw through 26.5 % of the samples, 1.7 % under the truth): flagged, not
// written; from 5 cm the same pair is written. (From 0.3 m it fell into one 0.34 m off, 11.6 %
// conflicts, until ICP's scale floor let the columns steer: from 0.3, 0.5 and 1 m it now converges
// to 0.07 mm.)
TEST(RegisterCli, AnIcpLocalMinimumAlongTheHallIsFlaggedByVisibility) {
  TempDir dir;
  const std::string a = HallArchive(dir, 3, "720x360");
  const auto truth = Poses(a);
  RigidTransform along = truth.at(1);
  along.translation[0] += 2.0;  // the hall runs along x
  SetPose(a, 1, along);
  const CommandResult r =
      Cli({"register", a, "--scan", "1", "--to", "0", "--method", "icp", "--json", "-q"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  const nlohmann::json j = Parse(r);
  ASSERT_TRUE(j.is_object()) << r.out;
  EXPECT_FALSE(j.at("written").get<bool>());
  ASSERT_FALSE(j.at("flags").empty());
  EXPECT_NE(j.at("flags").dump().find("conflicts"), std::string::npos) << j.at("flags").dump();
  std::printf("hall pair 1 -> 0 by ICP from 2 m along the hall: %s\n",
              j.at("flags")[0].get<std::string>().c_str());

  RigidTransform near = truth.at(1);
  near.translation[0] += 0.05;
  near.translation[1] += 0.03;
  SetPose(a, 1, near);
  const CommandResult good =
      Cli({"register", a, "--scan", "1", "--to", "0", "--method", "icp", "--json", "-q"});
  ASSERT_EQ(good.exit_code, 0) << good.err;
  EXPECT_TRUE(Parse(good).at("flags").empty()) << Parse(good).at("flags").dump();
  EXPECT_LT(TranslationError(Poses(a).at(1), truth.at(1)), 0.002);
}

// A scan to a model (--to-model): the damaged monument's stations against its undamaged solid
// (`simulate --model-out`, a stepped pyramid of 60 triangles). From a corner at 3.5 m the station
// sees two sides of every step and the first tread: from 30° / 2 m within the target, unflagged.
// Head-on from the ground, only the four risers facing it (their sides face away, the treads lie
// above the eye) and the ground, which the model lacks: the slide along the risers is free, and
// the result is flagged, not written — never a pose silently wrong along it.
TEST(RegisterCli, AMonumentStationToItsModelIsWithinTheTargetOrFlagged) {
  TempDir dir;
  std::ofstream(dir.Sub("stations.json"))
      << R"([{"name": "corner", "position": [-21, -24, 3.5], "yaw_deg": 40},
             {"name": "head-on", "position": [0, -22.5, 1.6]}])";
  ASSERT_EQ(
      Cli({"simulate", "--scene", "monument-damaged", "--stations", dir.Sub("stations.json"),
           "--grid", "720x360", "-o", dir.Sub("m.ptx"), "--model-out", dir.Sub("m.off"), "-q"})
          .exit_code,
      0);
  const std::string a = dir.Sub("a");
  ASSERT_EQ(Cli({"ingest", a, dir.Sub("m.ptx"), "-q"}).exit_code, 0);
  ASSERT_EQ(Cli({"normals", a, "-q"}).exit_code, 0);
  const auto truth = Poses(a);
  std::mt19937_64 rng(5);
  SetPose(a, 0, Perturbed(truth.at(0), 30, 2, rng));
  const CommandResult r =
      Cli({"register", a, "--scan", "0", "--to-model", dir.Sub("m.off"), "--json", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const nlohmann::json j = Parse(r);
  EXPECT_TRUE(j.at("flags").empty()) << j.at("flags").dump();
  const RigidTransform pose = Poses(a).at(0);
  std::printf("monument corner station to its model from 30 deg / 2 m: %.5f deg, %.3f mm\n",
              RotationErrorDegrees(pose, truth.at(0)), 1e3 * TranslationError(pose, truth.at(0)));
  EXPECT_LT(RotationErrorDegrees(pose, truth.at(0)), 0.02);
  EXPECT_LT(TranslationError(pose, truth.at(0)), 0.002);

  SetPose(a, 1, Perturbed(truth.at(1), 30, 2, rng));
  const CommandResult head_on =
      Cli({"register", a, "--scan", "1", "--to-model", dir.Sub("m.off"), "--json", "-q"});
  EXPECT_EQ(head_on.exit_code, 2) << head_on.err;
  const nlohmann::json h = Parse(head_on);
  ASSERT_TRUE(h.is_object()) << head_on.out;
  EXPECT_FALSE(h.at("written").get<bool>());
  EXPECT_FALSE(h.at("flags").empty());
  std::printf("monument head-on station to its model: flagged %s\n", h.at("flags").dump().c_str());
}

// A station of a scene registered to the scene's design model (`simulate --model-out`: a surface
// mesh whose walls, floor, ceiling and boxes are a few large triangles, its columns, pipes and
// elbows hundreds of thousands of facets) from 30° / 2 m. Until the mesh's flat faces were joined
// to the clustering of its vertices, the model's only planes were strips of its columns and every
// line was vertical ("40 lines ... all parallel"). The rack's model holds 1134 lines, hundreds of
// equal cross-beam edges and 68 m runs along it, where the scan holds 35: the model's lines are
// cut to the scan's reach about its current pose, and its hypothesis lines taken in turn from each
// direction, nearest first. Returns the JSON of `register --to-model`.
nlohmann::json StationToModel(const std::string& scene, const std::string& stations,
                              const std::function<RigidTransform(const RigidTransform&)>& perturb,
                              RigidTransform& truth, RigidTransform& pose) {
  TempDir dir;
  std::ofstream(dir.Sub("stations.json")) << stations;
  const auto sim =
      Cli({"simulate", "--scene", scene, "--stations", dir.Sub("stations.json"), "--grid",
           "720x360", "-o", dir.Sub("s.ptx"), "--model-out", dir.Sub("model.off"), "-q"});
  EXPECT_EQ(sim.exit_code, 0) << sim.err;
  const std::string a = dir.Sub("a");
  EXPECT_EQ(Cli({"ingest", a, dir.Sub("s.ptx"), "-q"}).exit_code, 0);
  EXPECT_EQ(Cli({"normals", a, "-q"}).exit_code, 0);
  truth = Poses(a).at(0);
  SetPose(a, 0, perturb(truth));
  const CommandResult r =
      Cli({"register", a, "--scan", "0", "--to-model", dir.Sub("model.off"), "--json", "-q"});
  EXPECT_EQ(r.exit_code, 0) << r.err << r.out;
  pose = Poses(a).at(0);
  return Parse(r);
}

// 30° / 2 m by the seed's random axis and direction.
std::function<RigidTransform(const RigidTransform&)> BySeed(std::uint64_t seed) {
  return [seed](const RigidTransform& pose) {
    std::mt19937_64 rng(seed);
    return Perturbed(pose, 30, 2, rng);
  };
}

// 30° about `axis` and a shift by `shift` (cases found by random starts, kept as they were).
std::function<RigidTransform(const RigidTransform&)> ByAxisAndShift(const Vec3& axis,
                                                                    const Vec3& shift) {
  return [axis, shift](const RigidTransform& pose) {
    const RigidTransform turn = *FromAxisAngle(axis, 30, {0, 0, 0});
    RigidTransform out = Compose(turn, RigidTransform{pose.rotation, {0, 0, 0}});
    for (int k = 0; k < 3; ++k)
      out.translation[k] = pose.translation[k] + shift[k];
    return out;
  };
}

// The station's result written, unflagged and within the issue's target.
void ExpectWrittenWithinTheTarget(const nlohmann::json& j, const RigidTransform& truth,
                                  const RigidTransform& pose, const char* what) {
  ASSERT_TRUE(j.is_object());
  EXPECT_TRUE(j.at("written").get<bool>());
  EXPECT_TRUE(j.at("flags").empty()) << j.at("flags").dump();
  std::printf("%s from 30 deg / 2 m: %.5f deg, %.3f mm (%s)\n", what,
              RotationErrorDegrees(pose, truth), 1e3 * TranslationError(pose, truth),
              j.at("model").dump().c_str());
  EXPECT_LT(RotationErrorDegrees(pose, truth), 0.02);
  EXPECT_LT(TranslationError(pose, truth), 0.002);
}

TEST(RegisterCli, AHallStationToTheHallsModelIsWithinTheTarget) {
  RigidTransform truth, pose;
  const nlohmann::json j =
      StationToModel("hall", R"([{"name": "nave", "position": [12, 1, 1.6], "yaw_deg": 20}])",
                     BySeed(11), truth, pose);
  ExpectWrittenWithinTheTarget(j, truth, pose, "hall station to the hall's model");
}

TEST(RegisterCli, APipeRackStationToTheRacksModelIsWithinTheTarget) {
  RigidTransform truth, pose;
  const nlohmann::json j =
      StationToModel("pipe-rack", R"([{"name": "s1", "position": [20, 0, 1.6], "yaw_deg": 10}])",
                     BySeed(12), truth, pose);
  ExpectWrittenWithinTheTarget(j, truth, pose, "rack station to the rack's model");
}

// Near the rack's end, turned 120°: the matching's best poses agree with the scan's lines along
// the rack on beams 0.3 m and 1.25 m over or a bent 6 m on, none with the truth; ICP from them at
// the refinement's 0.2 m stayed there, and the bent 6 m on (80.9 % of the samples on the model,
// 3.8 % behind) was written unflagged. ICP from the line poses at its full start distance comes to
// the truth (92 % on, 0.9 % behind).
TEST(RegisterCli, ARackStationWhoseLinesAgreeWithTheNextBeamComesToTheTruth) {
  RigidTransform truth, pose;
  const nlohmann::json j = StationToModel(
      "pipe-rack", R"([{"name": "end", "position": [45, 1, 1.6], "yaw_deg": 120}])",
      ByAxisAndShift({0.511428, 0.844603, 0.158391}, {0.691345, 1.86802, 0.180392}), truth, pose);
  ExpectWrittenWithinTheTarget(j, truth, pose, "rack end station to the rack's model");
}

// Midway along the rack, turned −40°: every line of the scan with a counterpart in the model runs
// across the rack (the floor at the bents' faces and the end wall), its lines along the rack lie
// on the top pipes' undersides (planes of a pipe seen from below), so no hypothesis brings 3 lines
// into agreement. `auto` goes on by ICP from the current pose, which the model check accepts
// (92.6 % of the samples on the model, 0.8 % behind); before, the error ended it.
TEST(RegisterCli, ARackStationWhoseLinesAllRunOneWayRegistersByIcpFromItsPose) {
  RigidTransform truth, pose;
  const nlohmann::json j = StationToModel(
      "pipe-rack", R"([{"name": "mid", "position": [34, 0, 1.6], "yaw_deg": -40}])",
      ByAxisAndShift({-0.363537, -0.864299, -0.347603}, {-1.581142, 1.098483, 0.541594}), truth,
      pose);
  ExpectWrittenWithinTheTarget(j, truth, pose, "rack station of parallel lines to the model");
  bool said = false;
  for (const auto& stage : j.at("stages"))
    said = said || stage.get<std::string>().find("icp from the current pose") != std::string::npos;
  EXPECT_TRUE(said) << j.at("stages").dump();
}

// Without the translation prior the matching's candidates are its best-supported poses, a bay or
// two off (the true one supports fewer lines): ICP fits them, but under each the other scanner saw
// through a tenth of the samples. The result must say so and not be written; --accept-flagged
// writes it as one version that undo takes back.
TEST(RegisterCli, AHallPairWithoutTheTranslationPriorIsFlaggedNotWrittenAndAcceptedOnRequest) {
  TempDir dir;
  const std::string a = HallArchive(dir, 3, "720x360");
  const auto truth = Poses(a);
  std::mt19937_64 rng(3);
  SetPose(a, 1, Perturbed(truth.at(1), 30, 2, rng));
  const auto perturbed = Poses(a);
  CommandResult r = Cli(
      {"register", a, "--scan", "1", "--to", "0", "--prior-translation", "1000", "--json", "-q"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("flagged"), std::string::npos) << r.err;
  nlohmann::json j = Parse(r);
  EXPECT_FALSE(j.at("written").get<bool>());
  EXPECT_EQ(j.at("registration").at("method"), "lines+icp");
  ASSERT_FALSE(j.at("flags").empty());
  EXPECT_NE(j.at("flags")[0].get<std::string>().find("conflicts"), std::string::npos)
      << j.at("flags").dump();
  EXPECT_EQ(PoseVersionOf(a), 1u);  // the perturbation only
  const RigidTransform pose = *FromPose(j.at("pose").at("matrix").get<std::array<double, 16>>());
  std::printf("hall pair 1 -> 0 without the prior (flagged): %.4f deg, %.3f m from the truth\n",
              RotationErrorDegrees(pose, truth.at(1)), TranslationError(pose, truth.at(1)));

  r = Cli({"register", a, "--scan", "1", "--to", "0", "--prior-translation", "1000",
           "--accept-flagged", "--json", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = Parse(r);
  EXPECT_TRUE(j.at("written").get<bool>());
  EXPECT_EQ(j.at("pose_version").get<std::uint64_t>(), 2u);
  const RigidTransform written = Poses(a).at(1);
  EXPECT_LT(RotationErrorDegrees(written, pose), 1e-6);
  EXPECT_LT(TranslationError(written, pose), 1e-6);
  ASSERT_EQ(Cli({"pose", a, "undo", "-q"}).exit_code, 0);
  EXPECT_EQ(ToPose(Poses(a).at(1)), ToPose(perturbed.at(1)));
}

// Without lines (forced here by --min-lines) the pair goes to the global alignment, which
// searches every rotation: the hall under a half turn fits it as well as the truth. Whatever it
// finds, a pose is written only if it is right; one far from the current pose is flagged.
TEST(RegisterCli, AGlobalAlignmentFarFromTheCurrentPoseIsFlaggedNotWritten) {
  TempDir dir;
  const std::string a = HallArchive(dir, 3, "720x360");
  const auto truth = Poses(a);
  std::mt19937_64 rng(3);
  SetPose(a, 1, Perturbed(truth.at(1), 30, 2, rng));
  const CommandResult r =
      Cli({"register", a, "--scan", "1", "--to", "0", "--min-lines", "100000", "--json", "-q"});
  const nlohmann::json j = Parse(r);
  EXPECT_EQ(j.at("registration").at("method"), "fpfh+icp");
  const RigidTransform pose = *FromPose(j.at("pose").at("matrix").get<std::array<double, 16>>());
  const double off = RotationErrorDegrees(pose, truth.at(1));
  std::printf("hall pair by global alignment: %.4f deg from the truth, exit %d\n", off,
              r.exit_code);
  if (r.exit_code == 0) {
    EXPECT_LT(off, 1.0) << "a wrong pose was written";
  } else {
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_FALSE(j.at("written").get<bool>());
    EXPECT_EQ(PoseVersionOf(a), 1u);
    if (off > 90) {
      EXPECT_NE(r.err.find("from its current pose"), std::string::npos) << r.err;
    }
  }
}

TEST(RegisterCli, DryRunPrintsThePoseAndWritesNothingAndSaysWhatTheMixedLayerLeftOut) {
  TempDir dir;
  const std::string a = HallArchive(dir, 3, "720x360");
  const CommandResult r = Cli({"register", a, "--scan", "2", "--to", "1", "--method", "icp",
                               "--dry-run", "--accept-flagged", "--json", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = Parse(r);
  EXPECT_FALSE(j.at("written").get<bool>());
  EXPECT_EQ(j.at("registration").at("method"), "icp");
  EXPECT_TRUE(j.at("pose").contains("quaternion"));
  EXPECT_GT(j.at("registration").at("iterations").get<int>(), 0);
  EXPECT_EQ(PoseVersionOf(a), 0u);
  // Without a `mixed` layer nothing is left out for it; with one, ICP's samples say how many.
  EXPECT_EQ(j.at("mixed_left_out").at("source").get<std::uint64_t>(), 0u);
  ASSERT_EQ(Cli({"mixed", a, "-q"}).exit_code, 0);
  const CommandResult m = Cli({"register", a, "--scan", "2", "--to", "1", "--method", "icp",
                               "--dry-run", "--accept-flagged", "--json", "-q"});
  ASSERT_EQ(m.exit_code, 0) << m.err;
  const nlohmann::json left_out = Parse(m).at("mixed_left_out");
  EXPECT_GT(left_out.at("source").get<std::uint64_t>(), 0u) << left_out.dump();
  EXPECT_GT(left_out.at("target").get<std::uint64_t>(), 0u) << left_out.dump();
}

// The three stations of the hall, two perturbed by 30° / 2 m: every pair links, and the site is
// written within the issue's target.
TEST(SlowRegisterCli, AThreeStationHallSiteRegistersWithinTheTarget) {
  TempDir dir;
  const std::string a = HallArchive(dir, 3, "720x360");
  const auto truth = Poses(a);
  std::mt19937_64 rng(5);
  for (std::uint32_t s : {1u, 2u})
    SetPose(a, s, Perturbed(truth.at(s), 30, 2, rng));
  const CommandResult r = Cli({"register", a, "--site", "--json", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const nlohmann::json j = Parse(r);
  EXPECT_TRUE(j.at("written").get<bool>());
  EXPECT_TRUE(j.at("flags").empty()) << j.at("flags").dump();
  for (const auto& p : j.at("pairs"))
    EXPECT_TRUE(p.at("linked").get<bool>()) << p.dump();
  const auto after = Poses(a);
  double degrees = 0, metres = 0;
  for (std::uint32_t s : {1u, 2u}) {
    degrees = std::max(degrees, RotationErrorDegrees(after.at(s), truth.at(s)));
    metres = std::max(metres, TranslationError(after.at(s), truth.at(s)));
  }
  std::printf("hall site of 3 from 30 deg / 2 m: worst %.5f deg, %.3f mm\n", degrees, 1e3 * metres);
  EXPECT_LT(degrees, 0.02);
  EXPECT_LT(metres, 0.002);
}

// The issue's acceptance on the hall: 8 stations (720 × 360, the smallest grid tried where each
// scan has lines), every scan but the first turned 30° and moved 2 m. The site is written, not
// flagged, every scan within 0.02° / 2 mm (28 min on the 2-core VM under load).
TEST(SlowRegisterCli, AnEightStationHallSiteRegistersWithinTheTarget) {
  TempDir dir;
  const std::string a = HallArchive(dir, 8, "720x360");
  const auto truth = Poses(a);
  std::mt19937_64 rng(1);
  for (std::uint32_t s = 1; s < 8; ++s)
    SetPose(a, s, Perturbed(truth.at(s), 30, 2, rng));
  const CommandResult r = Cli({"register", a, "--site", "--json", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = Parse(r);
  EXPECT_TRUE(j.at("written").get<bool>());
  EXPECT_TRUE(j.at("flags").empty()) << j.at("flags").dump();
  const auto after = Poses(a);
  double degrees = 0, metres = 0;
  for (std::uint32_t s = 1; s < 8; ++s) {
    degrees = std::max(degrees, RotationErrorDegrees(after.at(s), truth.at(s)));
    metres = std::max(metres, TranslationError(after.at(s), truth.at(s)));
  }
  std::printf("hall site of 8 from 30 deg / 2 m: worst %.5f deg, %.3f mm\n", degrees, 1e3 * metres);
  EXPECT_LT(degrees, 0.02);
  EXPECT_LT(metres, 0.002);
}

// A site whose pairs are all doubtful (without the translation prior, each pair's best pose is a
// bay off) is not written: each pair says why it made no link, and the scans left unjoined are
// the flags.
TEST(SlowRegisterCli, ASiteOfDoubtfulPairsIsFlaggedAndNotWritten) {
  TempDir dir;
  const std::string a = HallArchive(dir, 3, "720x360");
  const auto truth = Poses(a);
  std::mt19937_64 rng(5);
  for (std::uint32_t s : {1u, 2u}) {
    const RigidTransform p = Perturbed(truth.at(s), 30, 2, rng);
    SetPose(a, s, p);
  }
  const CommandResult r =
      Cli({"register", a, "--site", "--prior-translation", "1000", "--json", "-q"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  const nlohmann::json j = Parse(r);
  EXPECT_FALSE(j.at("written").get<bool>());
  EXPECT_EQ(j.at("pairs").size(), 3u);
  for (const auto& p : j.at("pairs")) {
    EXPECT_FALSE(p.at("linked").get<bool>());
    EXPECT_NE(p.at("reason").get<std::string>().find("flagged"), std::string::npos);
  }
  EXPECT_EQ(j.at("disconnected").size(), 2u);
  EXPECT_EQ(PoseVersionOf(a), 2u);  // the two perturbations only
}

TEST(RegisterCli, AWrongMatchFileIsFlaggedAndAMalformedOneNamed) {
  TempDir dir;
  const std::string a = HallArchive(dir, 3, "720x360");
  // Source line i matched to target line i + 1: no rigid motion fits them.
  nlohmann::json wrong = nlohmann::json::array();
  for (int i = 0; i < 8; ++i)
    wrong.push_back({{"source", i}, {"target", i + 1}});
  std::ofstream(dir.Sub("wrong.json")) << wrong.dump();
  CommandResult r = Cli({"register", a, "--scan", "1", "--to", "0", "--method", "lines",
                         "--matches", dir.Sub("wrong.json"), "--json", "-q"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("flagged"), std::string::npos) << r.err;
  const nlohmann::json j = Parse(r);
  EXPECT_FALSE(j.at("written").get<bool>());
  EXPECT_FALSE(j.at("flags").empty());
  EXPECT_EQ(PoseVersionOf(a), 0u);
  std::ofstream(dir.Sub("bad.json")) << "[{\"source\": 0, \"target\": 99999}]";
  r = Cli({"register", a, "--scan", "1", "--to", "0", "--matches", dir.Sub("bad.json")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.json"), std::string::npos) << r.err;
  EXPECT_EQ(PoseVersionOf(a), 0u);
}

TEST(SlowRegisterCli, ScansThatDoNotOverlapAreNotWritten) {
  TempDir dir;
  const std::string a = HallArchive(dir, 3, "720x360");
  // A monument station in the hall's archive: nothing of one is in the other.
  ASSERT_EQ(
      Cli({"simulate", "--scene", "monument", "--grid", "720x360", "-o", dir.Sub("m.ptx"), "-q"})
          .exit_code,
      0);
  ASSERT_EQ(Cli({"ingest", a, dir.Sub("m.ptx"), "-q"}).exit_code, 0);
  ASSERT_EQ(Cli({"normals", a, "-q"}).exit_code, 0);
  const CommandResult r = Cli({"register", a, "--scan", "3", "--to", "0", "--json", "-q"});
  EXPECT_EQ(r.exit_code, 2) << r.err << r.out;
  EXPECT_EQ(PoseVersionOf(a), 0u);
  std::printf("monument to hall: %s\n", r.err.c_str());
}

TEST(SlowRegisterCli, ACorridorIsFlagged) {
  TempDir dir;
  // Floor, ceiling and two walls along x, nothing across: every line runs along x.
  std::ofstream(dir.Sub("corridor.json")) << R"({
    "scanner": {"grid": [720, 360], "max_range_m": 30},
    "stations": [{"position": [0, 0, 1.6], "yaw_deg": 0}, {"position": [3, 0.2, 1.6], "yaw_deg": 10}],
    "objects": [
      {"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1]},
      {"type": "plane", "point": [0, 0, 3], "normal": [0, 0, -1]},
      {"type": "plane", "point": [0, 1.5, 0], "normal": [0, -1, 0]},
      {"type": "plane", "point": [0, -1.5, 0], "normal": [0, 1, 0]}
    ]})";
  ASSERT_EQ(Cli({"simulate", "--scene", dir.Sub("corridor.json"), "--stations", "2", "-o",
                 dir.Sub("c.ptx"), "-q"})
                .exit_code,
            0);
  ASSERT_EQ(Cli({"ingest", dir.Sub("a"), dir.Sub("c.ptx"), "-q"}).exit_code, 0);
  ASSERT_EQ(Cli({"normals", dir.Sub("a"), "-q"}).exit_code, 0);
  CommandResult r = Cli({"register", dir.Sub("a"), "--scan", "1", "--to", "0", "--json", "-q"});
  EXPECT_EQ(r.exit_code, 2) << r.err << r.out;
  EXPECT_EQ(PoseVersionOf(dir.Sub("a")), 0u);
  std::printf("corridor (auto): %s\n", r.err.c_str());
  r = Cli({"register", dir.Sub("a"), "--scan", "1", "--to", "0", "--method", "lines", "-q"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("parallel"), std::string::npos) << r.err;
}

// Two neighbouring stations of the monument's survey (`simulate --layout survey`: sphere targets
// of 0.4 m between them): they share one face and the ground, which leave the slide along the
// face free; the targets found at their catalogue radius fix it. From 20° / 2 m the pair is
// written within the issue's target; a radius that is not a positive number is refused.
TEST(RegisterCli, ASurveyPairRegistersByTargetsOfTheCatalogueRadius) {
  TempDir dir;
  ASSERT_EQ(Cli({"simulate", "--scene", "monument", "--stations", "8", "--layout", "survey",
                 "--grid", "720x360", "-o", dir.Sub("m.ptx"), "-q"})
                .exit_code,
            0);
  const std::string a = dir.Sub("a");
  ASSERT_EQ(Cli({"ingest", a, dir.Sub("m.ptx"), "-q"}).exit_code, 0);
  ASSERT_EQ(Cli({"normals", a, "-q"}).exit_code, 0);
  const auto truth = Poses(a);
  std::mt19937_64 rng(5);
  SetPose(a, 1, Perturbed(truth.at(1), 20, 2, rng));
  EXPECT_EQ(Cli({"register", a, "--scan", "1", "--to", "0", "--method", "targets",
                 "--target-radius", "-0.4", "-q"})
                .exit_code,
            1);
  const CommandResult r = Cli({"register", a, "--scan", "1", "--to", "0", "--method", "targets",
                               "--target-radius", "0.4", "--json", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = Parse(r);
  EXPECT_TRUE(j.at("written").get<bool>());
  EXPECT_TRUE(j.at("flags").empty()) << j.at("flags").dump();
  const RigidTransform pose = Poses(a).at(1);
  const double degrees = RotationErrorDegrees(pose, truth.at(1));
  const double metres = TranslationError(pose, truth.at(1));
  std::printf("survey pair 1 -> 0 by targets from 20 deg / 2 m: %.5f deg, %.3f mm\n", degrees,
              1e3 * metres);
  EXPECT_LT(degrees, 0.02);
  EXPECT_LT(metres, 0.002);
}

// --max-tilt takes degrees from 0 to 180 or "off"; anything else is refused before the archive
// is opened, naming the value.
TEST(RegisterCli, RefusesATiltLimitOutOfRange) {
  TempDir dir;
  for (const char* bad : {"200", "-1", "ten", ""}) {
    const CommandResult r =
        Cli({"register", dir.Sub("none"), "--scan", "0", "--to", "1", "--max-tilt", bad, "-q"});
    EXPECT_EQ(r.exit_code, 1) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("--max-tilt '" + std::string(bad) + "'"), std::string::npos) << r.err;
  }
  const CommandResult off =
      Cli({"register", dir.Sub("none"), "--scan", "0", "--to", "1", "--max-tilt", "off", "-q"});
  EXPECT_EQ(off.err.find("--max-tilt"), std::string::npos) << off.err;  // on to the archive
}

TEST(RegisterCli, RefusesConflictingModes) {
  TempDir dir;
  const std::string a = HallArchive(dir, 3, "720x360");
  EXPECT_EQ(Cli({"register", a, "--scan", "1"}).exit_code, 1);
  EXPECT_EQ(Cli({"register", a, "--scan", "1", "--to", "0", "--site"}).exit_code, 1);
  EXPECT_EQ(Cli({"register", a, "--scan", "1", "--to", "0", "--method", "magic"}).exit_code, 1);
  EXPECT_EQ(Cli({"register", a, "--scan", "1", "--to", "9"}).exit_code, 2);
  EXPECT_EQ(Cli({"register", a, "--site", "--scans", "0"}).exit_code, 1);
}

}  // namespace
}  // namespace asbuilt
