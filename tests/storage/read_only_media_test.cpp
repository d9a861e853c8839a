// An archive its reader cannot write (read-only media, another user's archive) opens read-only
// without LMDB's lock file, reads, and refuses new snapshots once someone writes it after all.
#include <gtest/gtest.h>

#include "storage/tile_store.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/read_only_tree.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::ChildProcess;
using testing::TempDir;

void MakeArchive(const std::string& path) {
  auto store = std::move(TileStore::Open(path, {.create = true}).value());
  WriteBatch batch;
  batch.Put(Db::kTiles, "key", std::vector<std::uint8_t>{1, 2, 3});
  ASSERT_TRUE(store->Apply(batch).ok());
}

TEST(ReadOnlyMedia, AnArchiveTheReaderCannotWriteOpensWithoutItsLockFileAndReads) {
  TempDir dir;
  const std::string path = dir.Sub("a");
  MakeArchive(path);
  testing::MakeReadOnly(path);
  ChildProcess reader([&] {
    if (!testing::DropToOtherUser()) return 10;
    if (TileStore::Open(path, {}).ok()) return 11;  // a writable open must fail here
    auto store = TileStore::Open(path, {.read_only = true});
    if (!store.ok()) return 12;
    if (!(*store)->lock_free()) return 13;
    auto snapshot = (*store)->Snapshot();
    if (!snapshot.ok()) return 14;
    auto value = snapshot->Get(Db::kTiles, "key");
    return value.ok() && value->has_value() && (**value).size() == 3 ? 0 : 15;
  });
  EXPECT_EQ(reader.Wait(), 0);
  testing::MakeWritable(path);
}

TEST(ReadOnlyMedia, AWritableArchiveStillUsesItsLockFileWhenOpenedReadOnly) {
  TempDir dir;
  const std::string path = dir.Sub("a");
  MakeArchive(path);
  auto store = std::move(TileStore::Open(path, {.read_only = true}).value());
  EXPECT_FALSE(store->lock_free());
}

TEST(ReadOnlyMedia, ALockFreeReaderRefusesNewSnapshotsOnceTheArchiveIsWritten) {
  TempDir dir;
  const std::string path = dir.Sub("a");
  MakeArchive(path);
  testing::MakeReadOnly(path);
  testing::Pipe opened, written;
  ChildProcess reader([&] {
    if (!testing::DropToOtherUser()) return 10;
    auto store = TileStore::Open(path, {.read_only = true});
    if (!store.ok() || !(*store)->lock_free()) return 11;
    opened.WriteString("o");
    char go = 0;
    if (!written.ReadExactly(&go, 1)) return 12;
    const auto snapshot = (*store)->Snapshot();
    return !snapshot.ok() && snapshot.status().code() == StatusCode::kUnsupported ? 0 : 13;
  });
  char ready = 0;
  ASSERT_TRUE(opened.ReadExactly(&ready, 1));
  testing::MakeWritable(path);
  {
    auto store = std::move(TileStore::Open(path, {}).value());
    WriteBatch batch;
    batch.Put(Db::kTiles, "other", std::vector<std::uint8_t>(4096, 7));
    ASSERT_TRUE(store->Apply(batch).ok());
  }
  written.WriteString("w");
  EXPECT_EQ(reader.Wait(), 0);
}

}  // namespace
}  // namespace asbuilt
