// The model store: every type survives an edit; versions, undo, redo and history; ids never
// reused; invalid edits refused with the archive byte-identical; corrupt records named; an edit
// is wholly there or not at all (a commit failing at the file size limit, a writer killed).
#include "storage/model_store.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>

#include "storage/archive_meta.hpp"
#include "storage/feature_codec.hpp"
#include "storage/model_validation.hpp"
#include "tests/support/archive_dump.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/feature_samples.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::DumpDatabase;
using testing::SampleFeatures;
using testing::TempDir;

// An archive with scan 0 (the samples' source).
std::unique_ptr<TileStore> NewArchive(const std::string& path) {
  auto store = OpenArchive(path, {.create = true, .initial_map_bytes = 1u << 20});
  EXPECT_TRUE(store.ok()) << store.status().ToString();
  WriteBatch batch;
  ScanInfo scan;
  scan.name = "station 0";
  PutScan(batch, scan);
  EXPECT_TRUE((*store)->Apply(batch).ok());
  return std::move(store).value();
}

FeatureModel Read(const TileStore& store, std::optional<std::uint64_t> version = std::nullopt) {
  auto snapshot = store.Snapshot();
  EXPECT_TRUE(snapshot.ok());
  auto model = ReadModel(*snapshot, version);
  EXPECT_TRUE(model.ok()) << model.status().ToString();
  return model.ok() ? std::move(model).value() : FeatureModel{};
}

ModelHead Head(const TileStore& store) {
  auto snapshot = store.Snapshot();
  EXPECT_TRUE(snapshot.ok());
  auto head = ReadModelHead(*snapshot);
  EXPECT_TRUE(head.ok()) << head.status().ToString();
  return head.ok() ? *head : ModelHead{};
}

ModelVersion Apply(TileStore& store, const ModelEdit& edit) {
  auto version = ApplyModelEdit(store, edit);
  EXPECT_TRUE(version.ok()) << version.status().ToString();
  return version.ok() ? *version : ModelVersion{};
}

Feature Pipe(std::uint64_t id, double x) {
  Feature f;
  f.id = id;
  f.geometry = PipeFeature{{x, 0, 0}, {x + 1, 0, 0}, 0.1, 0};
  return f;
}

TEST(ModelStore, AnEmptyArchiveHasAnEmptyModel) {
  TempDir dir;
  auto store = NewArchive(dir.Sub("a"));
  EXPECT_EQ(Head(*store), ModelHead{});
  EXPECT_TRUE(Read(*store).features.empty());
  const auto undo = UndoModelEdit(*store);
  ASSERT_FALSE(undo.ok());
  EXPECT_NE(undo.status().message().find("nothing to undo"), std::string::npos);
}

TEST(ModelStore, StoresEveryTypeInOneVersion) {
  TempDir dir;
  auto store = NewArchive(dir.Sub("a"));
  const ModelVersion v = Apply(*store, {"add the sample plant", SampleFeatures(), {}, {}});
  EXPECT_EQ(v.id, 1u);
  EXPECT_EQ(v.parent, 0u);
  EXPECT_EQ(v.added.size(), 11u);
  const auto now = std::chrono::duration_cast<std::chrono::milliseconds>(
                       std::chrono::system_clock::now().time_since_epoch())
                       .count();
  EXPECT_LE(std::abs(v.time_unix_ms - now), 60000);
  const FeatureModel model = Read(*store);
  EXPECT_EQ(model.version, 1u);
  EXPECT_EQ(model.features, SampleFeatures());
  EXPECT_EQ(Head(*store), (ModelHead{1, 2, 12}));
  store.reset();  // and after reopening
  auto reopened = OpenArchive(dir.Sub("a"), {.read_only = true});
  ASSERT_TRUE(reopened.ok());
  EXPECT_EQ(Read(**reopened).features, SampleFeatures());
}

TEST(ModelStore, KeepsEveryVersionAndUndoesAndRedoes) {
  TempDir dir;
  auto store = NewArchive(dir.Sub("a"));
  Apply(*store, {"add pipe 1", {Pipe(1, 0)}, {}, {}});
  Apply(*store, {"add pipe 2", {Pipe(2, 5)}, {}, {}});
  Apply(*store, {"move pipe 1", {}, {Pipe(1, 10)}, {}});
  const ModelVersion removal = Apply(*store, {"delete pipe 2", {}, {}, {2}});
  EXPECT_EQ(removal.removed, std::vector<std::uint64_t>{2});
  EXPECT_EQ(Read(*store).features, std::vector<Feature>{Pipe(1, 10)});
  EXPECT_EQ(Read(*store, 3).features, (std::vector<Feature>{Pipe(1, 10), Pipe(2, 5)}));
  EXPECT_EQ(Read(*store, 2).features, (std::vector<Feature>{Pipe(1, 0), Pipe(2, 5)}));
  EXPECT_EQ(Read(*store, 0).features, std::vector<Feature>{});
  {
    auto snapshot = store->Snapshot();
    ASSERT_TRUE(snapshot.ok());
    EXPECT_EQ(ReadModel(*snapshot, 9).status().code(), StatusCode::kNotFound);
    const auto history = ReadModelHistory(*snapshot);
    ASSERT_TRUE(history.ok());
    ASSERT_EQ(history->size(), 4u);
    EXPECT_EQ((*history)[2].description, "move pipe 1");
    EXPECT_EQ((*history)[2].replaced, std::vector<std::uint64_t>{1});
    EXPECT_EQ((*history)[3].parent, 3u);
  }
  auto undone = UndoModelEdit(*store);
  ASSERT_TRUE(undone.ok());
  EXPECT_EQ(undone->description, "delete pipe 2");
  ASSERT_TRUE(UndoModelEdit(*store).ok());
  EXPECT_EQ(Head(*store).head, 2u);
  EXPECT_EQ(Read(*store).features, (std::vector<Feature>{Pipe(1, 0), Pipe(2, 5)}));
  auto redone = RedoModelEdit(*store);
  ASSERT_TRUE(redone.ok());
  EXPECT_EQ(redone->id, 3u);
  EXPECT_EQ(Read(*store).features, (std::vector<Feature>{Pipe(1, 10), Pipe(2, 5)}));

  // A new edit at version 3 drops the undone version 4 (and its record of pipe 2's removal).
  const ModelVersion branch = Apply(*store, {"add pipe 3", {Pipe(3, 20)}, {}, {}});
  EXPECT_EQ(branch.id, 5u) << "version ids are never reused";
  EXPECT_EQ(branch.parent, 3u);
  EXPECT_EQ(RedoModelEdit(*store).status().code(), StatusCode::kInvalidArgument);
  auto snapshot = store->Snapshot();
  ASSERT_TRUE(snapshot.ok());
  const auto history = ReadModelHistory(*snapshot);
  ASSERT_TRUE(history.ok());
  std::vector<std::uint64_t> ids;
  for (const ModelVersion& v : *history)
    ids.push_back(v.id);
  EXPECT_EQ(ids, (std::vector<std::uint64_t>{1, 2, 3, 5}));
  EXPECT_EQ(ReadModel(*snapshot)->features,
            (std::vector<Feature>{Pipe(1, 10), Pipe(2, 5), Pipe(3, 20)}));
}

TEST(ModelStore, NeverReusesFeatureIdsEvenAfterUndo) {
  TempDir dir;
  auto store = NewArchive(dir.Sub("a"));
  Apply(*store, {"add pipe 1", {Pipe(1, 0)}, {}, {}});
  Apply(*store, {"add pipe 7", {Pipe(7, 0)}, {}, {}});
  EXPECT_EQ(Head(*store).next_feature_id, 8u);
  ASSERT_TRUE(UndoModelEdit(*store).ok());
  EXPECT_EQ(Head(*store).next_feature_id, 8u);
  const auto reuse = ApplyModelEdit(*store, {"add pipe 7 again", {Pipe(7, 1)}, {}, {}});
  ASSERT_FALSE(reuse.ok());
  EXPECT_NE(reuse.status().message().find("feature id 7 was used before"), std::string::npos)
      << reuse.status().message();
  const auto low = ApplyModelEdit(*store, {"add pipe 3", {Pipe(3, 1)}, {}, {}});
  EXPECT_FALSE(low.ok()) << "3 lies below next_feature_id 8";
}

// Each invalid edit: refused with kInvalidArgument naming the problem, the meta database
// byte-identical afterwards.
TEST(ModelStore, RefusesInvalidEditsLeavingTheArchiveByteIdentical) {
  TempDir dir;
  auto store = NewArchive(dir.Sub("a"));
  Apply(*store, {"plant", SampleFeatures(), {}, {}});
  const auto before = DumpDatabase(dir.Sub("a"), Db::kMeta);
  ASSERT_FALSE(before.empty());

  Feature dangling = Pipe(20, 0);
  dangling.connections = {{0, 99, 0}};
  Feature one_way = Pipe(21, 0);
  one_way.connections = {{0, 1, 0}};
  Feature missing_operand;
  missing_operand.id = 22;
  missing_operand.geometry = BooleanFeature{BooleanOp::kUnion, {98, 1}};
  Feature unmarked;
  unmarked.id = 26;
  unmarked.geometry = BooleanFeature{BooleanOp::kIntersection, {3, 4}};
  Feature second_owner;
  second_owner.id = 23;
  second_owner.geometry = BooleanFeature{BooleanOp::kUnion, {8, 3}};  // 8 belongs to 11
  Feature nan = Pipe(24, 0);
  std::get<PipeFeature>(nan.geometry).outer_diameter = std::nan("");
  Feature unknown_scan = Pipe(25, 0);
  unknown_scan.sources = {{4, 0, 10}};
  Feature crooked = SampleFeatures()[1];
  std::get<ElbowFeature>(crooked.geometry).start_dir = {0, -1, 0.1};
  Feature no_consumer = SampleFeatures()[2];
  no_consumer.consumed_by = 5;
  const struct {
    ModelEdit edit;
    const char* message;
  } cases[] = {
      {{"nothing", {}, {}, {}}, "the edit changes nothing"},
      {{"dup", {Pipe(3, 0)}, {}, {}}, "feature id 3 already exists"},
      {{"twice", {Pipe(30, 0), Pipe(30, 1)}, {}, {}}, "feature 30 appears twice in the edit"},
      {{"huge id", {Pipe(~0ull, 0)}, {}, {}}, "is over the largest, 2^53"},
      {{"dangling", {dangling}, {}, {}}, "connection to feature 99, which does not exist"},
      {{"one way", {one_way}, {}, {}}, "which does not record the connection back"},
      {{"missing operand", {missing_operand}, {}, {}}, "operand 98 does not exist"},
      {{"consumed", {second_owner}, {}, {}}, "is already consumed by feature 11"},
      {{"unmarked", {unmarked}, {}, {}}, "operand feature 3 (tee) is not marked consumed by it"},
      {{"nan", {nan}, {}, {}}, "outer_diameter is not a finite number"},
      {{"scan", {unknown_scan}, {}, {}}, "source names scan 4, which the archive lacks"},
      {{"crooked", {}, {crooked}, {}}, "start_dir must be a unit vector"},
      {{"no consumer", {}, {no_consumer}, {}}, "consumed by feature 5, which is no boolean"},
      {{"ghost", {}, {Pipe(40, 0)}, {}}, "feature 40 to replace does not exist"},
      {{"remove ghost", {}, {}, {41}}, "feature 41 to remove does not exist"},
      {{"remove operand", {}, {}, {8}}, "operand 8 does not exist"},
      {{"remove partner", {}, {}, {2}}, "connection to feature 2, which does not exist"},
  };
  for (const auto& c : cases) {
    const auto result = ApplyModelEdit(*store, c.edit);
    ASSERT_FALSE(result.ok()) << c.edit.description;
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument) << c.edit.description;
    EXPECT_NE(result.status().message().find(c.message), std::string::npos)
        << c.edit.description << ": " << result.status().message();
    EXPECT_EQ(testing::FirstDifference(DumpDatabase(dir.Sub("a"), Db::kMeta), before), "")
        << c.edit.description;
  }
  EXPECT_EQ(Read(*store).features, SampleFeatures());
}

// The base of an unmerged archive holds the model, its shards the scans: a source is checked
// against the ids of every store's scans the caller gives.
TEST(ModelStore, ChecksSourcesAgainstTheScansOfEveryStoreOfAnUnmergedArchive) {
  TempDir dir;
  auto store = NewArchive(dir.Sub("a"));  // scan 0 only
  Feature in_shard = Pipe(1, 0);
  in_shard.sources = {{4, 0, 10}};
  const ModelEdit edit{"from a shard's scan", {in_shard}, {}, {}};
  EXPECT_EQ(ApplyModelEdit(*store, edit, {0, 2, 3}).status().code(), StatusCode::kInvalidArgument);
  const auto version = ApplyModelEdit(*store, edit, {0, 4});
  ASSERT_TRUE(version.ok()) << version.status().ToString();
  EXPECT_EQ(Read(*store).features, std::vector<Feature>{in_shard});
}

TEST(ModelStore, NamesACorruptRecord) {
  TempDir dir;
  auto store = NewArchive(dir.Sub("a"));
  Apply(*store, {"plant", SampleFeatures(), {}, {}});
  std::vector<std::uint8_t> key(std::string_view("model/feature/").begin(),
                                std::string_view("model/feature/").end());
  for (int i = 0; i < 8; ++i)
    key.push_back(i == 7 ? 3 : 0);
  for (int i = 0; i < 8; ++i)
    key.push_back(i == 7 ? 1 : 0);
  std::vector<std::uint8_t> blob;
  {
    auto snapshot = store->Snapshot();
    ASSERT_TRUE(snapshot.ok());
    const auto stored = snapshot->Get(Db::kMeta, key);
    ASSERT_TRUE(stored.ok() && stored->has_value()) << "feature 3's record at version 1";
    blob.assign((*stored)->begin(), (*stored)->end());
  }
  auto expect_error = [&](std::vector<std::uint8_t> value, StatusCode code, const char* text) {
    WriteBatch batch;
    batch.Put(Db::kMeta, key, std::move(value));
    ASSERT_TRUE(store->Apply(batch).ok());
    auto snapshot = store->Snapshot();
    ASSERT_TRUE(snapshot.ok());
    const auto model = ReadModel(*snapshot);
    ASSERT_FALSE(model.ok());
    EXPECT_EQ(model.status().code(), code);
    EXPECT_NE(model.status().message().find(text), std::string::npos) << model.status().message();
  };
  std::vector<std::uint8_t> flipped = blob;
  flipped[flipped.size() / 2] ^= 1;
  expect_error(flipped, StatusCode::kCorruption, "model feature 3 version 1");
  expect_error({1, 2, 3}, StatusCode::kCorruption, "model feature 3 version 1");
  // A valid record of another feature stored under feature 3's key.
  expect_error(EncodeStoredFeature({4, 1, SampleFeatures()[3]}), StatusCode::kCorruption,
               "the record is of feature 4 version 1");
  // And an edit refuses to build on a model it cannot read.
  EXPECT_EQ(ApplyModelEdit(*store, {"add", {Pipe(12, 0)}, {}, {}}).status().code(),
            StatusCode::kCorruption);
}

TEST(ModelStore, ListsFeaturesWhoseScansAreGone) {
  TempDir dir;
  auto store = NewArchive(dir.Sub("a"));
  Apply(*store, {"plant", SampleFeatures(), {}, {}});
  WriteBatch drop;
  DeleteScanRecord(drop, 0);
  ASSERT_TRUE(store->Apply(drop).ok());
  const FeatureModel model = Read(*store);
  const auto missing = ScansMissingFrom(model.features, {});
  ASSERT_EQ(missing.size(), 11u);
  EXPECT_EQ(missing[0], (MissingScanSource{1, 0}));
  // A feature whose stale source is kept can still be edited; a new stale source is refused.
  Feature moved = SampleFeatures()[2];
  std::get<TeeFeature>(moved.geometry).run_start[2] = 2;
  EXPECT_TRUE(ApplyModelEdit(*store, {"move tee", {}, {moved}, {}}).ok());
  moved.sources.push_back({0, 9, 9});
  EXPECT_FALSE(ApplyModelEdit(*store, {"source", {}, {moved}, {}}).ok());
}

TEST(ModelStore, GuardedApplyWritesNothingWhenTheGuardMoved) {
  TempDir dir;
  auto store = NewArchive(dir.Sub("a"));
  const std::string_view key = "guard";
  const std::span<const std::uint8_t> key_bytes(reinterpret_cast<const std::uint8_t*>(key.data()),
                                                key.size());
  WriteBatch write;
  write.Put(Db::kMeta, "value", {1});
  auto absent = store->ApplyIfUnchanged(write, Db::kMeta, key_bytes, std::vector<std::uint8_t>{7});
  ASSERT_TRUE(absent.ok());
  EXPECT_FALSE(absent->has_value()) << "the guard key is absent, not 7";
  auto applied = store->ApplyIfUnchanged(write, Db::kMeta, key_bytes, std::nullopt);
  ASSERT_TRUE(applied.ok());
  EXPECT_TRUE(applied->has_value());
  auto snapshot = store->Snapshot();
  ASSERT_TRUE(snapshot.ok());
  EXPECT_TRUE(snapshot->Get(Db::kMeta, "value")->has_value());
}

// Two threads editing one archive at once: each write is checked against the head inside its
// transaction, so an edit that lost the race is prepared again and none is lost.
TEST(ModelStore, ConcurrentEditorsLoseNoEdit) {
  TempDir dir;
  auto store = NewArchive(dir.Sub("a"));
  Apply(*store, {"two pipes", {Pipe(1, 0), Pipe(2, 0)}, {}, {}});
  constexpr int kEdits = 40;
  auto editor = [&](std::uint64_t id) {
    for (int k = 1; k <= kEdits; ++k) {
      const auto v = ApplyModelEdit(*store, {"move", {}, {Pipe(id, k)}, {}});
      ASSERT_TRUE(v.ok()) << v.status().ToString();
    }
  };
  std::thread a(editor, 1), b(editor, 2);
  a.join();
  b.join();
  EXPECT_EQ(Head(*store).head, 1u + 2 * kEdits);
  EXPECT_EQ(Read(*store).features, (std::vector<Feature>{Pipe(1, kEdits), Pipe(2, kEdits)}));
  auto snapshot = store->Snapshot();
  ASSERT_TRUE(snapshot.ok());
  const auto history = ReadModelHistory(*snapshot);
  ASSERT_TRUE(history.ok());
  for (std::size_t i = 1; i < history->size(); ++i)
    EXPECT_EQ((*history)[i].parent, (*history)[i - 1].id) << "one chain";
}

// Two processes editing one archive at once (no archive lock): the head guard makes the loser
// of a race prepare its edit again, so every edit of both is there, in one chain.
TEST(ModelStore, ConcurrentProcessesLoseNoEdit) {
  TempDir dir;
  const std::string path = dir.Sub("a");
  {
    auto store = NewArchive(path);
    Apply(*store, {"two pipes", {Pipe(1, 0), Pipe(2, 0)}, {}, {}});
  }
  constexpr int kEdits = 40;
  auto editor = [&](std::uint64_t id) {
    return [&path, id]() -> int {
      auto store = OpenArchive(path, {});
      if (!store.ok()) return 3;
      for (int k = 1; k <= kEdits; ++k) {
        const auto v = ApplyModelEdit(**store, {"move", {}, {Pipe(id, k)}, {}});
        if (!v.ok()) {
          std::fprintf(stderr, "child %llu: %s\n", static_cast<unsigned long long>(id),
                       v.status().ToString().c_str());
          return 4;
        }
      }
      return 0;
    };
  };
  testing::ChildProcess a(editor(1)), b(editor(2));
  EXPECT_EQ(a.Wait(), 0);
  EXPECT_EQ(b.Wait(), 0);
  auto store = OpenArchive(path, {.read_only = true});
  ASSERT_TRUE(store.ok());
  EXPECT_EQ(Head(**store).head, 1u + 2 * kEdits);
  EXPECT_EQ(Read(**store).features, (std::vector<Feature>{Pipe(1, kEdits), Pipe(2, kEdits)}));
}

// A commit that fails (here at the file size limit) leaves the head where it was: every edit
// confirmed is there whole, the failed one not at all.
TEST(ModelStore, AFailedCommitLeavesTheOldHead) {
  TempDir dir;
  const std::string path = dir.Sub("a");
  NewArchive(path).reset();
  testing::Pipe report;
  testing::ChildProcess child([&]() -> int {
    signal(SIGXFSZ, SIG_IGN);
    auto store = OpenArchive(path, {});
    if (!store.ok()) return 3;
    const rlimit limit{4u << 20, 4u << 20};
    setrlimit(RLIMIT_FSIZE, &limit);
    for (std::uint64_t id = 1; id < 100000; ++id) {
      Feature prism = SampleFeatures()[8];
      prism.id = id;
      auto& polygon = std::get<PrismFeature>(prism.geometry).polygon;
      for (int k = 0; k < 20000; ++k)  // incompressible-ish: ~320 KB a record
        polygon.push_back({std::sin(id * 1.0 + k), std::cos(k * 3.7 + id)});
      const auto v = ApplyModelEdit(**store, {"add", {prism}, {}, {}});
      if (!v.ok()) {
        std::fprintf(stderr, "child: %s\n", v.status().ToString().c_str());
        return v.status().code() == StatusCode::kIoError ? 0 : 4;
      }
      report.Write(&id, 8);
    }
    return 5;
  });
  report.CloseWrite();
  std::uint64_t confirmed = 0, id = 0;
  while (report.ReadExactly(&id, 8))
    confirmed = id;
  ASSERT_EQ(child.Wait(), 0) << "the child's commit should fail at the file size limit";
  ASSERT_GT(confirmed, 0u);
  auto store = OpenArchive(path, {});
  ASSERT_TRUE(store.ok());
  const ModelHead head = Head(**store);
  EXPECT_EQ(head.head, confirmed);
  EXPECT_EQ(head.next_feature_id, confirmed + 1);
  const FeatureModel model = Read(**store);
  ASSERT_EQ(model.features.size(), confirmed);
  EXPECT_TRUE(ValidateModel(model.features).ok());
  EXPECT_TRUE(ApplyModelEdit(**store, {"after", {Pipe(confirmed + 1, 0)}, {}, {}}).ok());
}

// A writer killed at random moments: after each kill the model reads, its head names a stored
// version, and every version holds exactly the features its edits made.
TEST(ModelStore, AKilledWriterLeavesWholeVersions) {
  TempDir dir;
  const std::string path = dir.Sub("a");
  NewArchive(path).reset();
  for (int round = 0; round < 4; ++round) {
    testing::ChildProcess child([&]() -> int {
      auto store = OpenArchive(path, {});
      if (!store.ok()) return 3;
      for (;;) {
        std::uint64_t id = 0;
        {
          auto snapshot = (*store)->Snapshot();
          if (!snapshot.ok()) return 4;
          const auto head = ReadModelHead(*snapshot);
          if (!head.ok()) return 4;
          id = head->next_feature_id;
        }
        // Each version adds pipes id and id + 1 and moves pipe id − 2, so a half-written edit
        // would show as a lone pipe or an unmoved one.
        ModelEdit edit{"step", {Pipe(id, double(id)), Pipe(id + 1, double(id))}, {}, {}};
        if (id > 2) edit.replaced.push_back(Pipe(id - 2, -double(id)));
        if (!ApplyModelEdit(**store, edit).ok()) return 5;
      }
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(30 + 40 * round));
    child.Kill(SIGKILL);
    EXPECT_EQ(child.Wait(), 128 + SIGKILL);
    auto store = OpenArchive(path, {.read_only = true});
    ASSERT_TRUE(store.ok());
    const FeatureModel model = Read(**store);
    const ModelHead head = Head(**store);
    EXPECT_EQ(model.features.size(), 2 * head.head);
    EXPECT_EQ(head.next_feature_id, 2 * head.head + 1);
    // Version k adds pipes 2k − 1 and 2k at x = 2k − 1 and moves pipe 2k − 3 to x = −(2k − 1).
    for (const Feature& f : model.features) {
      const double x = std::get<PipeFeature>(f.geometry).start[0];
      const std::uint64_t first = f.id % 2 == 1 ? f.id : f.id - 1;  // of its pair
      const bool moved = f.id % 2 == 1 && f.id + 2 < head.next_feature_id;
      EXPECT_EQ(x, moved ? -double(f.id + 2) : double(first))
          << "pipe " << f.id << " at version " << head.head;
    }
  }
}

}  // namespace
}  // namespace asbuilt
