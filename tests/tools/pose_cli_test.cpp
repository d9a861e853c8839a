// `asbuilt pose`: list, set, history, undo, redo (text and --json), refused input; and that every
// reader of a pose sees the new one — a moved scan's world export moves by exactly the change, its
// scanner-frame export does not, and a running server's point query in a box and its info find
// the scan where the new pose puts it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/run/archive_lock.hpp"
#include "storage/rigid_transform.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/server_process.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::ServerProcess;
using testing::TempDir;

// Scan 1 turned 90° about z and moved 100 m along x from where the simulator put it.
constexpr const char* kQuaternion = "0.70710678118654752,0,0,0.70710678118654752";
constexpr const char* kTranslation = "100,0,1.6";

void MakeArchive(const TempDir& dir) {
  ASSERT_EQ(Cli({"simulate", "--scene", "hall", "--stations", "2", "--grid", "180x90", "-o",
                 dir.Sub("h.ptx"), "-q"})
                .exit_code,
            0);
  ASSERT_EQ(Cli({"ingest", dir.Sub("a"), dir.Sub("h.ptx"), "-q"}).exit_code, 0);
}

nlohmann::json Json(const testing::CommandResult& r) {
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(r.out, nullptr, false);
}

std::vector<Vec3> ReadXyz(const std::string& text) {
  std::vector<Vec3> points;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    Vec3 p{};
    fields >> p[0] >> p[1] >> p[2];
    points.push_back(p);
  }
  return points;
}

RigidTransform PoseOf(const nlohmann::json& scan) {
  const auto pose = FromPose(scan.at("pose").at("matrix").get<std::array<double, 16>>());
  EXPECT_TRUE(pose.ok());
  return pose.ok() ? *pose : RigidTransform{};
}

TEST(PoseCli, SetHistoryUndoRedo) {
  TempDir dir;
  MakeArchive(dir);
  const std::string a = dir.Sub("a");
  const auto listed = Json(Cli({"pose", a, "list", "--json"}));
  EXPECT_EQ(listed["version"], 0);
  ASSERT_EQ(listed["scans"].size(), 2u);
  const RigidTransform original = PoseOf(listed["scans"][1]);

  const auto set = Json(Cli({"pose", a, "set", "--scan", "1", "--quaternion", kQuaternion,
                             "--translation", kTranslation, "--json"}));
  EXPECT_EQ(set["id"], 1);
  EXPECT_EQ(set["description"], "set scan 1");
  ASSERT_EQ(set["changes"].size(), 1u);
  EXPECT_NEAR(
      set["changes"][0]["rotation_deg"].get<double>(),
      RotationErrorDegrees(
          original, *FromQuaternion({0.7071067811865476, 0, 0, 0.7071067811865476}, {100, 0, 1.6})),
      1e-6);
  const RigidTransform moved = PoseOf(Json(Cli({"pose", a, "list", "--json"}))["scans"][1]);
  EXPECT_NEAR(moved.translation[0], 100, 1e-9);

  const auto history = Json(Cli({"pose", a, "history", "--json"}));
  EXPECT_EQ(history["head"], 1);
  ASSERT_EQ(history["versions"].size(), 1u);
  EXPECT_EQ(history["versions"][0]["changes"][0]["scan"], 1);
  const auto text = Cli({"pose", a, "history"});
  EXPECT_NE(text.out.find("* "), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("set scan 1"), std::string::npos);
  // One scan's versions (--scan, as the query API's poseHistory): scan 0 was never moved.
  EXPECT_EQ(Json(Cli({"pose", a, "history", "--json", "--scan", "1"}))["versions"].size(), 1u);
  const auto unmoved = Json(Cli({"pose", a, "history", "--json", "--scan", "0"}));
  EXPECT_EQ(unmoved["scan"], 0);
  EXPECT_TRUE(unmoved["versions"].empty());
  EXPECT_EQ(Cli({"pose", a, "history", "--scan", "0"}).out.find("set scan 1"), std::string::npos);
  EXPECT_EQ(Cli({"pose", a, "history", "--scan", "7"}).exit_code, 2);

  const auto undone = Json(Cli({"pose", a, "undo", "--json"}));
  EXPECT_EQ(undone["head"], 0);
  const RigidTransform back = PoseOf(Json(Cli({"pose", a, "list", "--json"}))["scans"][1]);
  EXPECT_EQ(back.rotation, original.rotation);
  EXPECT_EQ(back.translation, original.translation);
  EXPECT_EQ(Json(Cli({"pose", a, "redo", "--json"}))["head"], 1);
  EXPECT_NE(Cli({"pose", a, "redo"}).exit_code, 0);  // nothing more to redo

  // Refused: a non-rigid matrix, too few numbers, an unknown scan, no pose at all.
  const auto sheared =
      Cli({"pose", a, "set", "--scan", "0", "--pose", "1,0.5,0,0,0,1,0,0,0,0,1,0,0,0,0,1"});
  EXPECT_EQ(sheared.exit_code, 1);
  EXPECT_NE(sheared.err.find("not rigid"), std::string::npos) << sheared.err;
  const auto short_pose = Cli({"pose", a, "set", "--scan", "0", "--pose", "1,0,0"});
  EXPECT_EQ(short_pose.exit_code, 1);
  EXPECT_NE(short_pose.err.find("expected 16"), std::string::npos) << short_pose.err;
  EXPECT_EQ(
      Cli({"pose", a, "set", "--scan", "9", "--pose", "1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1"}).exit_code,
      2);
  EXPECT_EQ(Cli({"pose", a, "set", "--scan", "0"}).exit_code, 1);
  // A writer holding the archive (an ingest, a visitor job) keeps pose changes out.
  {
    auto lock = ArchiveLock::Acquire(a, "ingest");
    ASSERT_TRUE(lock.ok()) << lock.status().ToString();
    const auto locked = Cli({"pose", a, "undo"});
    EXPECT_NE(locked.exit_code, 0);
    EXPECT_NE(locked.err.find("ingest"), std::string::npos) << locked.err;
  }
  EXPECT_EQ(Json(Cli({"pose", a, "history", "--json"}))["versions"].size(), 1u);
  EXPECT_EQ(Json(Cli({"pose", a, "history", "--json"}))["head"], 1);
}

TEST(PoseCli, AMovedScansWorldExportAndBoxQueryMoveWithIt) {
  TempDir dir;
  MakeArchive(dir);
  const std::string a = dir.Sub("a");
  const auto export_points = [&](const char* frame) {
    const auto r =
        Cli({"export-points", a, "--scan", "1", "--frame", frame, "-o", "-", "--format", "xyz"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return ReadXyz(r.out);
  };
  const auto world_before = export_points("world");
  const auto scanner_before = export_points("scanner");
  ASSERT_GT(world_before.size(), 1000u);
  const RigidTransform before = PoseOf(Json(Cli({"pose", a, "list", "--json"}))["scans"][1]);

  ServerProcess server({ASBUILT_CLI, "serve", a, "--listen", "127.0.0.1:0"}, dir.Sub("s.err"));
  const std::string box = "80,-40,-10,120,40,30";  // around the new place only
  auto count_in_box = [&]() {
    const auto r = Cli({"query", server.address(), "points", "--box", box, "--scan", "1", "-o", "-",
                        "--format", "xyz"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return ReadXyz(r.out).size();
  };
  EXPECT_EQ(count_in_box(), 0u);

  ASSERT_EQ(Cli({"pose", a, "set", "--scan", "1", "--quaternion", kQuaternion, "--translation",
                 kTranslation, "-q"})
                .exit_code,
            0);
  const RigidTransform after = PoseOf(Json(Cli({"pose", a, "list", "--json"}))["scans"][1]);
  const auto world_after = export_points("world");
  const auto scanner_after = export_points("scanner");
  ASSERT_EQ(world_after.size(), world_before.size());
  const RigidTransform change = Compose(after, Inverse(before));
  double worst = 0;
  for (std::size_t i = 0; i < world_after.size(); ++i) {
    const Vec3 expected = Apply(change, world_before[i]);
    for (int k = 0; k < 3; ++k) {
      worst = std::max(worst, std::abs(world_after[i][k] - expected[k]));
      EXPECT_EQ(scanner_after[i][k], scanner_before[i][k]);
    }
  }
  EXPECT_LT(worst, 2e-4);  // the XYZ text's rounding, twice
  // The server, started before the change, reads it with its next call: the points of the
  // moved export inside the box, all but the few the box cuts off.
  const std::size_t inside =
      std::count_if(world_after.begin(), world_after.end(), [](const Vec3& p) {
        return p[0] >= 80 && p[0] <= 120 && p[1] >= -40 && p[1] <= 40 && p[2] >= -10 && p[2] <= 30;
      });
  EXPECT_GT(inside, world_after.size() * 9 / 10);
  EXPECT_EQ(count_in_box(), inside);
  const auto remote = Cli({"query", server.address(), "info", "--json"});
  EXPECT_EQ(remote.out, Cli({"info", a, "--json"}).out);
  EXPECT_NE(remote.out.find("100.0"), std::string::npos);
}

}  // namespace
}  // namespace asbuilt
