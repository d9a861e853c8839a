// `asbuilt register --scan S --to-model FILE` on the simulator's design models of the hall and the
// pipe rack (`simulate --model-out`: every object's surface as one mesh, scene_mesh.hpp): a
// station started 30° / 2 m off its true pose (the PTX header's, read back before perturbing)
// comes back within the target (< 0.02°, < 2 mm), unflagged, and is written.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "storage/rigid_transform.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::CommandResult;
using testing::TempDir;

std::map<std::uint32_t, RigidTransform> Poses(const std::string& archive) {
  const CommandResult r = Cli({"pose", archive, "list", "--json"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::map<std::uint32_t, RigidTransform> poses;
  const nlohmann::json doc = nlohmann::json::parse(r.out, nullptr, false);
  for (const auto& s : doc.at("scans"))
    poses[s.at("id").get<std::uint32_t>()] =
        *FromPose(s.at("pose").at("matrix").get<std::array<double, 16>>());
  return poses;
}

void SetPose(const std::string& archive, std::uint32_t scan, const RigidTransform& pose) {
  std::string numbers;
  for (const double v : ToPose(pose)) {
    char part[40];
    std::snprintf(part, sizeof part, "%s%.17g", numbers.empty() ? "" : ",", v);
    numbers += part;
  }
  const CommandResult r =
      Cli({"pose", archive, "set", "--scan", std::to_string(scan), "--pose", numbers, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
}

// `pose` turned by `degrees` about a random axis through the scanner and moved by `metres`.
RigidTransform Perturbed(const RigidTransform& pose, double degrees, double metres,
                         std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  const Vec3 axis{normal(rng), normal(rng), normal(rng)};
  Vec3 shift{normal(rng), normal(rng), normal(rng)};
  const double s = std::hypot(shift[0], shift[1], shift[2]);
  RigidTransform out =
      Compose(*FromAxisAngle(axis, degrees, {0, 0, 0}), RigidTransform{pose.rotation, {0, 0, 0}});
  for (int k = 0; k < 3; ++k)
    out.translation[k] = pose.translation[k] + shift[k] * metres / s;
  return out;
}

// Stations 0 and 1 of `scene` (its station area, 720 × 360) to the scene's model.
void ExpectStationsRegisterToTheModel(const std::string& scene, std::uint64_t seed) {
  TempDir dir;
  const std::string a = dir.Sub("a"), model = dir.Sub("model.ply");
  ASSERT_EQ(Cli({"simulate", "--scene", scene, "--stations", "2", "--grid", "720x360", "-o",
                 dir.Sub("s.ptx"), "--model-out", model, "-q"})
                .exit_code,
            0);
  ASSERT_EQ(Cli({"ingest", a, dir.Sub("s.ptx"), "-q"}).exit_code, 0);
  ASSERT_EQ(Cli({"normals", a, "-q"}).exit_code, 0);
  const auto truth = Poses(a);
  std::mt19937_64 rng(seed);
  for (const std::uint32_t scan : {0u, 1u}) {
    SetPose(a, scan, Perturbed(truth.at(scan), 30, 2, rng));
    const CommandResult r =
        Cli({"register", a, "--scan", std::to_string(scan), "--to-model", model, "--json", "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
    const nlohmann::json j = nlohmann::json::parse(r.out, nullptr, false);
    ASSERT_TRUE(j.is_object()) << r.out;
    EXPECT_TRUE(j.at("flags").empty()) << j.at("flags").dump();
    const RigidTransform pose = Poses(a).at(scan);
    const double deg = RotationErrorDegrees(pose, truth.at(scan));
    const double mm = 1e3 * TranslationError(pose, truth.at(scan));
    std::printf("%s station %u to its model from 30 deg / 2 m: %.5f deg, %.3f mm\n", scene.c_str(),
                scan, deg, mm);
    EXPECT_LT(deg, 0.02) << scene << " station " << scan;
    EXPECT_LT(mm, 2.0) << scene << " station " << scan;
  }
}

TEST(RegisterModelCli, HallStationsToTheHallsModelAreWithinTheTarget) {
  ExpectStationsRegisterToTheModel("hall", 11);
}

TEST(RegisterModelCli, PipeRackStationsToThePipeRacksModelAreWithinTheTarget) {
  ExpectStationsRegisterToTheModel("pipe-rack", 12);
}

}  // namespace
}  // namespace asbuilt
