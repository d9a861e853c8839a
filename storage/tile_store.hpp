// TileStore: one archive = one LMDB environment in a directory, with the named databases
// `meta` (format version, settings, scans, layer catalogue), `tiles` (TileKey → blob) and
// `ledger` (ingest progress).
//
// Owns: opening/creating the environment (format version check, stale reader slots cleared),
// read snapshots, and atomic application of write batches. The map grows by itself: a write that
// hits MDB_MAP_FULL is aborted, the map is enlarged with no transaction of this process open, and
// the write is redone, so each batch is applied exactly once. No MDB_WRITEMAP: a full disk is an
// error (kIoError) from the commit, never a SIGBUS, and earlier commits stay intact.
// Thread-safety: a TileStore may be shared by threads. Snapshot() may be called from any thread
// and any number of processes; a ReadSnapshot is used by one thread at a time (MDB_NOTLS). Writes
// (Apply) are serialised internally; TileWriter gives the single-writer-thread pipeline.
// REQUIRES: a thread holding a ReadSnapshot does not wait for a write of its own process to
// finish (a map growth waits for open snapshots to close).
// Read-only media: LMDB writes its lock file (reader slots) even to read. An archive opened
// read-only whose lock file this process cannot write (a read-only file system, another user's
// published archive) is opened without it (MDB_NOLOCK). The rule that makes that safe: nobody
// writes an archive while it is read so — asbuilt never writes a store it cannot lock, and a
// snapshot is refused (kUnsupported) once the data file's size or time differs from when the
// archive was opened, which is how a writer elsewhere would show.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <shared_mutex>
#include <span>
#include <string>
#include <vector>

#include "storage/status.hpp"

struct MDB_env;
struct MDB_txn;

namespace asbuilt {

enum class Db : std::uint8_t { kMeta = 0, kTiles = 1, kLedger = 2 };
inline constexpr int kDbCount = 3;

struct StoreOptions {
  bool create = false;     // create the directory and databases when missing
  bool read_only = false;  // open with MDB_RDONLY (other processes may write meanwhile)
  std::uint64_t initial_map_bytes = 1ull << 30;  // a new map; it grows on demand
};

// Writes applied together in one transaction, all or nothing.
class WriteBatch {
 public:
  void Put(Db db, std::span<const std::uint8_t> key, std::vector<std::uint8_t> value);
  void Put(Db db, std::string_view key, std::vector<std::uint8_t> value);
  void Delete(Db db, std::span<const std::uint8_t> key);
  void Delete(Db db, std::string_view key);
  std::size_t bytes() const { return bytes_; }
  std::size_t size() const { return ops_.size(); }
  bool empty() const { return ops_.empty(); }

 private:
  friend class TileStore;
  struct Op {
    Db db;
    bool erase;
    std::vector<std::uint8_t> key;
    std::vector<std::uint8_t> value;
  };
  std::vector<Op> ops_;
  std::size_t bytes_ = 0;
};

class TileStore;

// A consistent read view of the archive (one LMDB read transaction).
class ReadSnapshot {
 public:
  ReadSnapshot(ReadSnapshot&&) noexcept;
  ReadSnapshot& operator=(ReadSnapshot&&) noexcept;
  ~ReadSnapshot();

  // The value stored under `key`, or nullopt. The span is valid until the snapshot ends.
  Result<std::optional<std::span<const std::uint8_t>>> Get(Db db,
                                                           std::span<const std::uint8_t> key) const;
  Result<std::optional<std::span<const std::uint8_t>>> Get(Db db, std::string_view key) const;

  // Calls `visit` for each entry whose key starts with `prefix`, in key order; stops at the first
  // non-ok Status `visit` returns and returns it.
  using Visitor =
      std::function<Status(std::span<const std::uint8_t> key, std::span<const std::uint8_t> value)>;
  Status ForEach(Db db, std::span<const std::uint8_t> prefix, const Visitor& visit) const;

  // The same, for a walk that may end early: `visit` returns kContinue or kStop (or an error,
  // which is returned). Starts at `from` (a key at or after the prefix) when it is not empty, so
  // a long walk can go on in a later snapshot where it stopped.
  enum class Walk : std::uint8_t { kContinue, kStop };
  using StoppableVisitor = std::function<Result<Walk>(std::span<const std::uint8_t> key,
                                                      std::span<const std::uint8_t> value)>;
  Status ForEachUntil(Db db, std::span<const std::uint8_t> prefix,
                      std::span<const std::uint8_t> from, const StoppableVisitor& visit) const;

  std::uint64_t txn_id() const;

 private:
  friend class TileStore;
  ReadSnapshot(const TileStore* store, MDB_txn* txn, std::shared_lock<std::shared_mutex> gate);
  const TileStore* store_ = nullptr;
  MDB_txn* txn_ = nullptr;
  std::shared_lock<std::shared_mutex> gate_;
};

class TileStore {
 public:
  // Fails with kNotFound when the directory holds no archive and !create, kIoError when LMDB
  // refuses (permissions, a file that is not LMDB).
  static Result<std::unique_ptr<TileStore>> Open(const std::string& directory,
                                                 const StoreOptions& options);
  ~TileStore();
  TileStore(const TileStore&) = delete;
  TileStore& operator=(const TileStore&) = delete;

  Result<ReadSnapshot> Snapshot() const;

  // Applies the batches in one transaction (all or nothing), growing the map as needed.
  // Returns the committed transaction id. kIoError on disk full / file size limit.
  Result<std::uint64_t> Apply(std::span<const WriteBatch* const> batches);
  Result<std::uint64_t> Apply(const WriteBatch& batch);

  // A read-check-write in one write transaction: applies `batch` only while `db`'s entry `key`
  // holds exactly `expected` (nullopt: no entry), so no writer (thread or process) can slip in
  // between what the caller read and what it writes (storage/model_store.hpp's head). Returns the
  // transaction id, or nullopt when the entry differed and nothing was written.
  Result<std::optional<std::uint64_t>> ApplyIfUnchanged(
      const WriteBatch& batch, Db db, std::span<const std::uint8_t> key,
      const std::optional<std::vector<std::uint8_t>>& expected);

  // Deletes every entry of `db` whose key starts with `prefix`, in transactions of at most
  // `keys_per_batch` deletions each (memory stays bounded whatever the count), each listed from
  // a snapshot of its own. Not atomic as a whole: an interruption leaves a subset deleted, so a
  // caller records what it is doing before (engine/tiles/layer_writer.hpp). Returns the count.
  // REQUIRES: no snapshot of this thread is open.
  Result<std::uint64_t> DeletePrefix(Db db, std::span<const std::uint8_t> prefix,
                                     std::size_t keys_per_batch = 20000);

  const std::string& directory() const { return directory_; }
  bool read_only() const { return read_only_; }
  // Opened without the lock file (see the header).
  bool lock_free() const { return lock_free_; }
  std::uint64_t map_bytes() const;
  // Drops this process's mappings of the archive's pages (madvise MADV_DONTNEED over the
  // read-only LMDB map): the pages stay in the page cache and are mapped again when next read,
  // so nothing a reader sees changes, but the resident set — which counts every page of the map
  // the process has read — falls. A long read of a large archive (detection over a whole scan,
  // algorithms/surface_tiles.hpp) calls it now and then, so its RSS stays within its budget
  // rather than growing with the archive. The mappings are found in /proc/self/maps (LMDB does
  // not say where it mapped the file); where there is none, nothing happens. Thread-safety: any
  // thread, snapshots open or not (their spans stay valid: the map stays where it is).
  void ReleaseMappedPages() const;
  std::uint64_t map_growths() const { return map_growths_.load(); }
  // Reader slots of dead processes cleared when the store was opened.
  int stale_readers_cleared() const { return stale_readers_cleared_; }
  // Bytes of the data file on disk (allocated blocks).
  std::uint64_t disk_bytes() const;
  // Reader-table slots of process `pid` that hold an open snapshot now (mdb_reader_list), so a
  // long-running reader (the query server) can show that it releases what it held.
  int ActiveReaders(int pid) const;

 private:
  friend class ReadSnapshot;
  TileStore() = default;
  struct Guard {
    Db db;
    std::span<const std::uint8_t> key;
    const std::optional<std::vector<std::uint8_t>>* expected;
  };
  // Apply's body; a guard that does not hold aborts the transaction and returns nullopt.
  Result<std::optional<std::uint64_t>> ApplyGuarded(std::span<const WriteBatch* const> batches,
                                                    const Guard* guard);
  Status Grow(std::uint64_t at_least_extra);
  Status AdoptResizedMap();

  // Size and modification time of data.mdb, to notice a writer of a lock-free store.
  static std::string DataFileStamp(const std::string& directory);

  std::string directory_;
  bool read_only_ = false;
  bool lock_free_ = false;
  std::string opened_data_;
  MDB_env* env_ = nullptr;
  unsigned dbi_[kDbCount] = {};
  int stale_readers_cleared_ = 0;
  std::atomic<std::uint64_t> map_growths_{0};
  // Shared by every open transaction of this process; exclusive while the map is resized,
  // because LMDB requires that no transaction of the process is active then.
  mutable std::shared_mutex gate_;
  // Resizes waiting for gate_ exclusively. std::shared_mutex lets new readers in while a writer
  // waits, so back-to-back snapshots would starve a resize forever; Snapshot() holds back
  // (bounded, so a thread that already holds a snapshot cannot deadlock) while this is non-zero.
  mutable std::atomic<int> resizes_waiting_{0};
  std::mutex write_mutex_;  // LMDB allows one write transaction at a time
};

}  // namespace asbuilt
