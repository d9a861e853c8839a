#include "storage/tile_cache.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace asbuilt {
namespace {

class Blob : public CachedTile {
 public:
  explicit Blob(std::size_t bytes, int tag = 0) : bytes_(bytes), tag_(tag) {}
  std::size_t MemoryBytes() const override { return bytes_; }
  int tag() const { return tag_; }

 private:
  std::size_t bytes_;
  int tag_;
};

TileKey Key(int i) {
  return {0, 0, 0, static_cast<std::uint16_t>(i)};
}

TEST(TileCache, EvictsLeastRecentlyUsedWithinBudget) {
  TileCache cache(300);
  cache.Insert(Key(1), std::make_shared<Blob>(100), 1);
  cache.Insert(Key(2), std::make_shared<Blob>(100), 1);
  cache.Insert(Key(3), std::make_shared<Blob>(100), 1);
  ASSERT_NE(cache.Find(Key(1)), nullptr);  // 1 becomes most recent; 2 is now the oldest
  cache.Insert(Key(4), std::make_shared<Blob>(100), 1);
  EXPECT_EQ(cache.Find(Key(2)), nullptr);
  EXPECT_NE(cache.Find(Key(1)), nullptr);
  EXPECT_NE(cache.Find(Key(4)), nullptr);
  const auto counters = cache.counters();
  EXPECT_LE(counters.bytes, 300u);
  EXPECT_EQ(counters.evictions, 1u);
  EXPECT_EQ(counters.misses, 1u);
  EXPECT_EQ(counters.hits, 3u);
}

TEST(TileCache, PinnedHandleOutlivesEviction) {
  TileCache cache(100);
  cache.Insert(Key(1), std::make_shared<Blob>(100, 42), 1);
  const TileHandle pinned = cache.Find(Key(1));
  cache.Insert(Key(2), std::make_shared<Blob>(100), 1);  // evicts key 1
  EXPECT_EQ(cache.Find(Key(1)), nullptr);
  EXPECT_EQ(static_cast<const Blob&>(*pinned).tag(), 42);
}

TEST(TileCache, StaleInsertAfterInvalidationIsRejected) {
  TileCache cache(1000);
  cache.Insert(Key(1), std::make_shared<Blob>(10, 1), 5);
  cache.Invalidate(Key(1), 8);
  EXPECT_EQ(cache.Find(Key(1)), nullptr);
  cache.Insert(Key(1), std::make_shared<Blob>(10, 1), 7);  // read before commit 8
  EXPECT_EQ(cache.Find(Key(1)), nullptr);
  EXPECT_EQ(cache.counters().rejected_stale, 1u);
  cache.Insert(Key(1), std::make_shared<Blob>(10, 2), 8);
  ASSERT_NE(cache.Find(Key(1)), nullptr);
}

TEST(TileCache, TileLargerThanBudgetIsNotCached) {
  TileCache cache(50);
  cache.Insert(Key(1), std::make_shared<Blob>(51), 1);
  EXPECT_EQ(cache.Find(Key(1)), nullptr);
  EXPECT_EQ(cache.counters().bytes, 0u);
}

TEST(TileCache, FormsOfOneKeyAreSeparateEntriesAndAreInvalidatedTogether) {
  TileCache cache(1000);
  cache.Insert(Key(1), std::make_shared<Blob>(10), 1, 0);
  EXPECT_EQ(cache.Find(Key(1), 3), nullptr) << "another form of the same tile is not a hit";
  cache.Insert(Key(1), std::make_shared<Blob>(20), 1, 3);
  ASSERT_NE(cache.Find(Key(1), 0), nullptr);
  ASSERT_NE(cache.Find(Key(1), 3), nullptr);
  EXPECT_EQ(cache.Find(Key(1), 3)->MemoryBytes(), 20u);
  EXPECT_EQ(cache.counters().entries, 2u);
  cache.Invalidate(Key(1), 5);
  EXPECT_EQ(cache.Find(Key(1), 0), nullptr);
  EXPECT_EQ(cache.Find(Key(1), 3), nullptr);
  EXPECT_EQ(cache.counters().bytes, 0u);
}

TEST(TileCache, ConcurrentUseKeepsBudgetAndCounts) {
  TileCache cache(64 * 10);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&cache, t] {
      for (int i = 0; i < 5000; ++i) {
        const TileKey key = Key((i * 7 + t) % 40);
        if (!cache.Find(key)) cache.Insert(key, std::make_shared<Blob>(64), 1);
      }
    });
  for (auto& thread : threads)
    thread.join();
  const auto counters = cache.counters();
  EXPECT_EQ(counters.hits + counters.misses, 20000u);
  EXPECT_LE(counters.bytes, 640u);
  EXPECT_LE(counters.entries, 10u);
}

}  // namespace
}  // namespace asbuilt
