#include "storage/tile_cache.hpp"

#include <algorithm>
#include <cassert>

namespace asbuilt {

TileCache::TileCache(std::uint64_t budget_bytes) : budget_(budget_bytes) {}

TileHandle TileCache::Find(const TileKey& key, TileForm form) {
  assert(form < kTileForms);
  std::lock_guard lock(mutex_);
  const auto it = index_.find({key, form});
  if (it == index_.end()) {
    ++counters_.misses;
    return nullptr;
  }
  ++counters_.hits;
  lru_.splice(lru_.begin(), lru_, it->second);
  return it->second->tile;
}

void TileCache::EvictToFit(std::size_t incoming) {
  while (!lru_.empty() && bytes_ + incoming > budget_) {
    Entry& victim = lru_.back();
    bytes_ -= victim.bytes;
    index_.erase(victim.key);
    lru_.pop_back();
    ++counters_.evictions;
  }
}

void TileCache::EraseLocked(const FormKey& key) {
  if (const auto it = index_.find(key); it != index_.end()) {
    bytes_ -= it->second->bytes;
    lru_.erase(it->second);
    index_.erase(it);
  }
}

void TileCache::Insert(const TileKey& key, TileHandle tile, std::uint64_t snapshot_txn,
                       TileForm form) {
  assert(form < kTileForms);
  if (!tile) return;
  const std::size_t bytes = tile->MemoryBytes();
  std::lock_guard lock(mutex_);
  if (snapshot_txn < newest_invalidation_txn_) {
    ++counters_.rejected_stale;
    return;
  }
  if (bytes > budget_) return;
  const FormKey form_key{key, form};
  EraseLocked(form_key);
  EvictToFit(bytes);
  lru_.push_front({form_key, std::move(tile), bytes});
  index_[form_key] = lru_.begin();
  bytes_ += bytes;
  ++counters_.inserts;
}

void TileCache::Invalidate(const TileKey& key, std::uint64_t commit_txn) {
  std::lock_guard lock(mutex_);
  newest_invalidation_txn_ = std::max(newest_invalidation_txn_, commit_txn);
  for (TileForm form = 0; form < kTileForms; ++form)
    EraseLocked({key, form});
}

void TileCache::Clear() {
  std::lock_guard lock(mutex_);
  lru_.clear();
  index_.clear();
  bytes_ = 0;
}

CacheCounters TileCache::counters() const {
  std::lock_guard lock(mutex_);
  CacheCounters out = counters_;
  out.bytes = bytes_;
  out.entries = index_.size();
  return out;
}

}  // namespace asbuilt
