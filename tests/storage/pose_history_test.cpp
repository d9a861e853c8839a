// The pose history: a change writes the scans' poses and world boxes with its version in one
// transaction; undo gives back the poses exactly, redo the new ones; an edit after undo drops the
// undone versions; invalid edits change nothing; a pose changed outside the history is not
// overwritten; a deleted scan is skipped and listed.
#include "storage/pose_history.hpp"

#include <gtest/gtest.h>

#include "storage/archive_meta.hpp"
#include "storage/rigid_transform.hpp"
#include "tests/support/archive_dump.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::DumpDatabase;
using testing::TempDir;

constexpr std::array<double, 6> kScannerBox{-1, -2, -3, 1, 2, 3};

// An archive with scans 0..count-1, each with the scanner box kScannerBox at the origin.
std::unique_ptr<TileStore> NewArchive(const std::string& path, int count) {
  auto store = OpenArchive(path, {.create = true, .initial_map_bytes = 1u << 20});
  EXPECT_TRUE(store.ok()) << store.status().ToString();
  WriteBatch batch;
  for (int i = 0; i < count; ++i) {
    ScanInfo scan;
    scan.id = static_cast<std::uint32_t>(i);
    scan.name = "s" + std::to_string(i);
    scan.stats.has_bbox = true;
    scan.stats.bbox_scanner = kScannerBox;
    scan.stats.bbox_world = kScannerBox;
    PutScan(batch, scan);
  }
  EXPECT_TRUE((*store)->Apply(batch).ok());
  return std::move(store).value();
}

ScanInfo Scan(const TileStore& store, std::uint32_t id) {
  auto snapshot = store.Snapshot();
  EXPECT_TRUE(snapshot.ok());
  auto scan = ReadScan(*snapshot, id);
  EXPECT_TRUE(scan.ok() && scan->has_value());
  return scan.ok() && scan->has_value() ? **scan : ScanInfo{};
}

std::array<double, 16> Pose(double yaw_degrees, Vec3 t) {
  auto m = FromAxisAngle({0, 0, 1}, yaw_degrees, t);
  EXPECT_TRUE(m.ok());
  return ToPose(*m);
}

void ExpectNear(const std::array<double, 16>& a, const std::array<double, 16>& b) {
  for (int i = 0; i < 16; ++i)
    EXPECT_NEAR(a[i], b[i], 1e-12) << i;
}

std::vector<PoseVersion> History(const TileStore& store) {
  auto snapshot = store.Snapshot();
  EXPECT_TRUE(snapshot.ok());
  auto history = ReadPoseHistory(*snapshot);
  EXPECT_TRUE(history.ok()) << history.status().ToString();
  return history.ok() ? *history : std::vector<PoseVersion>{};
}

TEST(PoseHistory, AChangeMovesThePoseAndTheWorldBoxAndUndoRestoresThemExactly) {
  TempDir dir;
  auto store = NewArchive(dir.Sub("a"), 3);
  const ScanInfo before = Scan(*store, 1);
  const auto pose = Pose(90, {10, 0, 0});
  auto version = ApplyPoseEdit(*store, {"set scan 1", {{1, pose}}});
  ASSERT_TRUE(version.ok()) << version.status().ToString();
  EXPECT_EQ(version->id, 1u);
  ASSERT_EQ(version->changes.size(), 1u);
  EXPECT_EQ(version->changes[0].before, before.pose);
  const ScanInfo moved = Scan(*store, 1);
  ExpectNear(moved.pose, pose);
  // Yaw 90°: x ← −y, y ← x, then +10 in x.
  const std::array<double, 6> box{8, -1, -3, 12, 1, 3};
  for (int i = 0; i < 6; ++i)
    EXPECT_NEAR(moved.stats.bbox_world[i], box[i], 1e-9) << i;
  EXPECT_EQ(Scan(*store, 0).pose, before.pose);  // untouched

  auto undone = UndoPoseEdit(*store);
  ASSERT_TRUE(undone.ok()) << undone.status().ToString();
  EXPECT_TRUE(undone->skipped.empty());
  EXPECT_EQ(Scan(*store, 1).pose, before.pose);
  EXPECT_EQ(Scan(*store, 1).stats.bbox_world, before.stats.bbox_world);
  auto redone = RedoPoseEdit(*store);
  ASSERT_TRUE(redone.ok()) << redone.status().ToString();
  EXPECT_EQ(Scan(*store, 1).pose, moved.pose);
  EXPECT_EQ(Scan(*store, 1).stats.bbox_world, moved.stats.bbox_world);
  EXPECT_FALSE(RedoPoseEdit(*store).ok());
}

TEST(PoseHistory, AnEditAfterUndoDropsTheUndoneVersions) {
  TempDir dir;
  auto store = NewArchive(dir.Sub("a"), 2);
  ASSERT_TRUE(ApplyPoseEdit(*store, {"one", {{0, Pose(10, {1, 0, 0})}}}).ok());
  ASSERT_TRUE(ApplyPoseEdit(*store, {"two", {{0, Pose(20, {2, 0, 0})}, {1, Pose(5, {})}}}).ok());
  ASSERT_EQ(History(*store).size(), 2u);
  ASSERT_TRUE(UndoPoseEdit(*store).ok());
  auto three = ApplyPoseEdit(*store, {"three", {{1, Pose(30, {0, 3, 0})}}});
  ASSERT_TRUE(three.ok());
  EXPECT_EQ(three->id, 3u);  // ids never reused
  EXPECT_EQ(three->parent, 1u);
  const auto history = History(*store);
  ASSERT_EQ(history.size(), 2u);
  EXPECT_EQ(history[0].description, "one");
  EXPECT_EQ(history[1].description, "three");
  EXPECT_FALSE(RedoPoseEdit(*store).ok());
  // Undo twice: back to the poses ingest wrote.
  ASSERT_TRUE(UndoPoseEdit(*store).ok());
  ASSERT_TRUE(UndoPoseEdit(*store).ok());
  EXPECT_EQ(Scan(*store, 0).pose, ScanInfo{}.pose);
  EXPECT_EQ(Scan(*store, 1).pose, ScanInfo{}.pose);
  const auto nothing = UndoPoseEdit(*store);
  ASSERT_FALSE(nothing.ok());
  EXPECT_NE(nothing.status().message().find("nothing to undo"), std::string::npos);
}

TEST(PoseHistory, InvalidEditsChangeNothing) {
  TempDir dir;
  auto store = NewArchive(dir.Sub("a"), 2);
  const auto dump = DumpDatabase(dir.Sub("a"), Db::kMeta);
  std::array<double, 16> sheared = Pose(0, {});
  sheared[1] = 0.5;
  const std::vector<std::pair<PoseEdit, std::string>> bad = {
      {{"none", {}}, "changes no scan"},
      {{"missing", {{7, Pose(0, {})}}}, "scan 7 does not exist"},
      {{"twice", {{0, Pose(0, {})}, {0, Pose(1, {})}}}, "appears twice"},
      {{"shear", {{1, sheared}}}, "scan 1: the new pose is not rigid"}};
  for (const auto& [edit, message] : bad) {
    const auto result = ApplyPoseEdit(*store, edit);
    ASSERT_FALSE(result.ok()) << edit.description;
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(result.status().message().find(message), std::string::npos)
        << result.status().message();
  }
  EXPECT_EQ(DumpDatabase(dir.Sub("a"), Db::kMeta), dump);
}

TEST(PoseHistory, UndoRefusesAPoseChangedOutsideTheHistoryAndSkipsADeletedScan) {
  TempDir dir;
  auto store = NewArchive(dir.Sub("a"), 2);
  ASSERT_TRUE(ApplyPoseEdit(*store, {"both", {{0, Pose(10, {})}, {1, Pose(20, {})}}}).ok());
  ScanInfo changed = Scan(*store, 1);
  changed.pose = Pose(45, {0, 0, 1});  // as an ingest --replace would write the file's pose
  WriteBatch batch;
  PutScan(batch, changed);
  ASSERT_TRUE(store->Apply(batch).ok());
  const auto refused = UndoPoseEdit(*store);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("scan 1's pose was changed outside"), std::string::npos)
      << refused.status().message();
  ExpectNear(Scan(*store, 0).pose, Pose(10, {}));  // nothing of the undo was written

  WriteBatch remove;
  DeleteScanRecord(remove, 1);
  ASSERT_TRUE(store->Apply(remove).ok());
  const auto undone = UndoPoseEdit(*store);
  ASSERT_TRUE(undone.ok()) << undone.status().ToString();
  EXPECT_EQ(undone->skipped, std::vector<std::uint32_t>{1});
  EXPECT_EQ(Scan(*store, 0).pose, ScanInfo{}.pose);
}

TEST(PoseHistory, WorldBoxOfHoldsEveryCornerOfTheScannerBox) {
  const auto pose = Pose(30, {1, 2, 3});
  const auto box = WorldBoxOf(kScannerBox, pose);
  const auto m = FromPose(pose);
  ASSERT_TRUE(m.ok());
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 p{kScannerBox[corner & 1 ? 3 : 0], kScannerBox[corner & 2 ? 4 : 1],
                 kScannerBox[corner & 4 ? 5 : 2]};
    const Vec3 w = Apply(*m, p);
    for (int r = 0; r < 3; ++r) {
      EXPECT_LE(box[r], w[r] + 1e-12);
      EXPECT_GE(box[3 + r], w[r] - 1e-12);
    }
  }
}

TEST(PoseHistory, CheckPoseRecordsNamesACorruptVersionAndAMissingHeadVersion) {
  TempDir dir;
  auto store = NewArchive(dir.Sub("a"), 1);
  ASSERT_TRUE(ApplyPoseEdit(*store, {"one", {{0, Pose(10, {})}}}).ok());
  const auto check = [&]() {
    auto snapshot = store->Snapshot();
    EXPECT_TRUE(snapshot.ok());
    auto problems = CheckPoseRecords(*snapshot);
    EXPECT_TRUE(problems.ok());
    return problems.ok() ? *problems : std::vector<std::string>{"(failed)"};
  };
  EXPECT_TRUE(check().empty());
  std::string key = "pose/version/";
  key.append(7, '\0');
  key.push_back('\1');
  WriteBatch batch;
  batch.Put(Db::kMeta, key, std::vector<std::uint8_t>{1, 2, 3});
  ASSERT_TRUE(store->Apply(batch).ok());
  const auto problems = check();
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_NE(problems[0].find("pose version 1"), std::string::npos) << problems[0];
  EXPECT_NE(problems[1].find("names version 1, which is not stored"), std::string::npos)
      << problems[1];
}

}  // namespace
}  // namespace asbuilt
