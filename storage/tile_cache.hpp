// TileCache: decoded tiles kept in memory above LMDB, within a byte budget.
//
// Owns: an LRU of decoded tiles keyed by TileKey and form (the decoded shape: a point tile with
// its cell lookup, a mesh tile with its incidence, ...: one stored tile may be held in several
// forms by different readers of one cache). A lookup returns a pinned handle (shared
// ownership): the tile stays valid while a handle exists, even after eviction; evicted tiles no
// longer count against the budget once the cache lets go of them. Invalidate() after a commit
// drops a key; an insert made from a snapshot older than the newest invalidation is not cached,
// so a reader can never put back a stale version.
// Thread-safety: all members may be called from any thread (one mutex; lookups are short).
#pragma once

#include <atomic>
#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <unordered_map>

#include "storage/tile_key.hpp"

namespace asbuilt {

// What the cache holds: any decoded tile that knows its memory footprint.
class CachedTile {
 public:
  virtual ~CachedTile() = default;
  virtual std::size_t MemoryBytes() const = 0;
};

using TileHandle = std::shared_ptr<const CachedTile>;

// The decoded shape of a cached tile; readers define theirs (engine/tiles/scan_reader.hpp).
using TileForm = std::uint8_t;
inline constexpr TileForm kTileForms = 8;

struct CacheCounters {
  std::uint64_t hits = 0, misses = 0, inserts = 0, evictions = 0, rejected_stale = 0;
  std::uint64_t bytes = 0, entries = 0;
};

class TileCache {
 public:
  explicit TileCache(std::uint64_t budget_bytes);

  // A pinned handle, or nullptr on a miss. Counts a hit or a miss. REQUIRES: form < kTileForms.
  TileHandle Find(const TileKey& key, TileForm form = 0);
  // Caches `tile` read from a snapshot with transaction id `snapshot_txn`, evicting the least
  // recently used tiles to stay within budget. A tile larger than the budget is not cached.
  void Insert(const TileKey& key, TileHandle tile, std::uint64_t snapshot_txn, TileForm form = 0);
  // Drops every form of `key` after a commit with transaction id `commit_txn` changed it.
  void Invalidate(const TileKey& key, std::uint64_t commit_txn);
  void Clear();

  CacheCounters counters() const;
  std::uint64_t budget_bytes() const { return budget_; }

 private:
  struct FormKey {
    TileKey key;
    TileForm form = 0;
    friend bool operator==(const FormKey&, const FormKey&) = default;
  };
  struct FormKeyHash {
    std::size_t operator()(const FormKey& k) const noexcept {
      return TileKeyHash{}(k.key) * 31u + k.form;
    }
  };
  struct Entry {
    FormKey key;
    TileHandle tile;
    std::size_t bytes;
  };
  void EvictToFit(std::size_t incoming);
  void EraseLocked(const FormKey& key);

  const std::uint64_t budget_;
  mutable std::mutex mutex_;
  std::list<Entry> lru_;  // front = most recently used
  std::unordered_map<FormKey, std::list<Entry>::iterator, FormKeyHash> index_;
  std::uint64_t bytes_ = 0;
  std::uint64_t newest_invalidation_txn_ = 0;
  CacheCounters counters_;
};

}  // namespace asbuilt
