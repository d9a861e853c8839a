// Archive.poseHistory: the pose versions through a real server process answer exactly what
// `asbuilt pose A history --json` prints (both call PoseHistoryJson), every version or one scan's.
#include <gtest/gtest.h>

#include <csignal>
#include <nlohmann/json.hpp>

#include "engine/api/client.hpp"
#include "engine/archive/pose_history_json.hpp"
#include "storage/archive_meta.hpp"
#include "storage/pose_history.hpp"
#include "tests/engine/api/api_fixture.hpp"

namespace asbuilt {
namespace {

using testing::TempDir;

std::array<double, 16> Shifted(double x) {
  return {1, 0, 0, x, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
}

TEST(ApiPoseCalls, PoseHistoryAnswersWhatTheCliPrints) {
  TempDir dir;
  testing::BuildTestArchive(dir.Sub("a"));
  std::vector<std::uint32_t> ids;
  std::string expected_all, expected_one;
  {
    auto store = OpenArchive(dir.Sub("a"), {});
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    const auto scans = ReadScans(**store);
    ASSERT_TRUE(scans.ok());
    ASSERT_GE(scans->size(), 2u);
    for (const ScanInfo& s : *scans)
      ids.push_back(s.id);
    ASSERT_TRUE(
        ApplyPoseEdit(**store, {"move both", {{ids[0], Shifted(1)}, {ids[1], Shifted(2)}}}).ok());
    ASSERT_TRUE(ApplyPoseEdit(**store, {"move the second", {{ids[1], Shifted(3)}}}).ok());
    ASSERT_TRUE(UndoPoseEdit(**store).ok());  // the second version undone, still listed
    const auto snapshot = (*store)->Snapshot();
    ASSERT_TRUE(snapshot.ok());
    expected_all = PoseHistoryJson(*snapshot).value();
    expected_one = PoseHistoryJson(*snapshot, ids[0]).value();
  }
  auto server = testing::StartTestServer(dir.Sub("a"), {}, dir.Sub("server.err"));
  client::Client c(server->address());

  const std::string all = c.PoseHistory();
  EXPECT_EQ(all, expected_all);
  const auto doc = nlohmann::json::parse(all);
  EXPECT_EQ(doc["head"], 1);
  ASSERT_EQ(doc["versions"].size(), 2u);
  EXPECT_EQ(doc["versions"][0]["description"], "move both");
  EXPECT_EQ(doc["versions"][0]["undone"], false);
  EXPECT_EQ(doc["versions"][1]["undone"], true);
  const auto& change = doc["versions"][0]["changes"][1];
  EXPECT_EQ(change["scan"], ids[1]);
  EXPECT_DOUBLE_EQ(change["after"]["translation"][0].get<double>(), 2.0);

  // One scan: only the versions that moved it, with its change only.
  const std::string one = c.PoseHistory(ids[0]);
  EXPECT_EQ(one, expected_one);
  const auto first = nlohmann::json::parse(one);
  EXPECT_EQ(first["scan"], ids[0]);
  ASSERT_EQ(first["versions"].size(), 1u);
  ASSERT_EQ(first["versions"][0]["changes"].size(), 1u);
  EXPECT_EQ(first["versions"][0]["changes"][0]["scan"], ids[0]);

  try {
    c.PoseHistory(987654);
    ADD_FAILURE() << "a scan the archive lacks was answered";
  } catch (const client::Error& e) {
    EXPECT_EQ(e.code(), client::ErrorCode::kNotFound) << e.what();
  }
  EXPECT_EQ(server->Stop(SIGTERM), 0) << server->Stderr();
}

}  // namespace
}  // namespace asbuilt
