#include "storage/guarded_commit.hpp"

#include <algorithm>
#include <chrono>
#include <mutex>
#include <thread>

namespace asbuilt {
namespace {

// Writes that find the guard moved by another writer are prepared again this many times.
constexpr int kAttempts = 16;

// Guarded writes of this process take turns, so threads never race each other's heads; the guard
// is for writers in other processes, which lose a race at most now and then (and back off).
std::mutex g_turn;

}  // namespace

Status CommitGuarded(TileStore& store, std::string_view guard_key, std::string_view what,
                     const PrepareGuardedWrite& prepare) {
  const std::lock_guard turn(g_turn);
  const std::span<const std::uint8_t> key(reinterpret_cast<const std::uint8_t*>(guard_key.data()),
                                          guard_key.size());
  for (int attempt = 0; attempt < kAttempts; ++attempt) {
    if (attempt > 0)  // another process wrote in between: let it finish its run of edits
      std::this_thread::sleep_for(std::chrono::milliseconds(1 << std::min(attempt, 6)));
    GuardedWrite write;
    {
      ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, store.Snapshot());
      ASBUILT_ASSIGN_OR_RETURN(write, prepare(snapshot));
    }  // closed before writing: a map growth waits for this thread's snapshots
    ASBUILT_ASSIGN_OR_RETURN(const std::optional<std::uint64_t> committed,
                             store.ApplyIfUnchanged(write.batch, Db::kMeta, key, write.guard));
    if (committed) return Status::Ok();
  }
  return Status::IoError(store.directory() + ": " + std::string(what) +
                         " kept changing under this edit (" + std::to_string(kAttempts) +
                         " tries)");
}

void AppendBigEndian64(std::vector<std::uint8_t>& key, std::uint64_t v) {
  for (int i = 7; i >= 0; --i)
    key.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}

std::uint64_t ReadBigEndian64(std::span<const std::uint8_t> bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i)
    v = (v << 8) | bytes[i];
  return v;
}

}  // namespace asbuilt
