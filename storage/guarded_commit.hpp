// GuardedCommit: the read-check-write loop of the archive's versioned records (the feature model,
// storage/model_store.hpp; the scan poses, storage/pose_history.hpp). A write is prepared from one
// snapshot and applied only while one guard record (the history's head) still holds the bytes it
// was prepared from, so a writer in another process never makes a version vanish: a write that
// finds the head moved backs off, prepares again from a fresh snapshot and retries.
//
// Owns: the retry loop (16 tries, then kIoError), the back-off, and the per-process turn taking
// (writes of one process never race each other's heads); the big-endian u64 of version keys
// (their range and walks: storage/version_keys.hpp).
// Thread-safety: any thread. REQUIRES: no snapshot of the calling thread is open (the map may
// need to grow).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "storage/status.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

// What a prepare step returns: the batch, and the guard record's bytes as it read them
// (nullopt: the record was absent).
struct GuardedWrite {
  WriteBatch batch;
  std::optional<std::vector<std::uint8_t>> guard;
};

using PrepareGuardedWrite = std::function<Result<GuardedWrite>(const ReadSnapshot&)>;

// Runs `prepare` on a fresh snapshot (closed before writing) and applies its batch while the meta
// record `guard_key` is unchanged, retrying when another writer moved it. `what` names the
// history in the error ("the model", "the scan poses"). A failing `prepare` is returned as is.
Status CommitGuarded(TileStore& store, std::string_view guard_key, std::string_view what,
                     const PrepareGuardedWrite& prepare);

// Appends `v` big-endian (8 bytes) to `key`; reads one back from the first 8 bytes of `bytes`.
void AppendBigEndian64(std::vector<std::uint8_t>& key, std::uint64_t v);
std::uint64_t ReadBigEndian64(std::span<const std::uint8_t> bytes);

}  // namespace asbuilt
