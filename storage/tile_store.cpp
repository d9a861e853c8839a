#include "storage/tile_store.hpp"

#include <lmdb.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <thread>

namespace asbuilt {
namespace {

constexpr const char* kDbNames[kDbCount] = {"meta", "tiles", "ledger"};
constexpr unsigned kMaxReaders = 512;

Status LmdbError(int rc, const std::string& what) {
  std::string message = what + ": " + mdb_strerror(rc);
  if (rc == ENOSPC) message += " (disk full)";
  if (rc == EFBIG) message += " (file size limit)";
  return Status::IoError(std::move(message));
}

// LMDB reports a short write as EIO, and a short write is what a full disk or RLIMIT_FSIZE gives
// when a write crosses the boundary: say which of the two it was, when it is one of them.
std::string ShortWriteCause(const std::string& directory) {
  struct statvfs fs {};
  if (::statvfs(directory.c_str(), &fs) == 0 && fs.f_bavail * fs.f_frsize < (1u << 20))
    return " (disk full)";
  rlimit limit{};
  struct stat st {};
  if (::getrlimit(RLIMIT_FSIZE, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY &&
      ::stat((directory + "/data.mdb").c_str(), &st) == 0 &&
      static_cast<rlim_t>(st.st_size) + (1u << 20) >= limit.rlim_cur)
    return " (file size limit)";
  return "";
}

MDB_val ToVal(std::span<const std::uint8_t> bytes) {
  return MDB_val{bytes.size(), const_cast<std::uint8_t*>(bytes.data())};
}

std::span<const std::uint8_t> FromVal(const MDB_val& val) {
  return {static_cast<const std::uint8_t*>(val.mv_data), val.mv_size};
}

std::span<const std::uint8_t> Bytes(std::string_view text) {
  return {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()};
}

}  // namespace

// ---------------------------------------------------------------- WriteBatch

void WriteBatch::Put(Db db, std::span<const std::uint8_t> key, std::vector<std::uint8_t> value) {
  bytes_ += key.size() + value.size() + 16;
  ops_.push_back({db, false, {key.begin(), key.end()}, std::move(value)});
}
void WriteBatch::Put(Db db, std::string_view key, std::vector<std::uint8_t> value) {
  Put(db, Bytes(key), std::move(value));
}
void WriteBatch::Delete(Db db, std::span<const std::uint8_t> key) {
  bytes_ += key.size() + 16;
  ops_.push_back({db, true, {key.begin(), key.end()}, {}});
}
void WriteBatch::Delete(Db db, std::string_view key) {
  Delete(db, Bytes(key));
}

// ---------------------------------------------------------------- ReadSnapshot

ReadSnapshot::ReadSnapshot(const TileStore* store, MDB_txn* txn,
                           std::shared_lock<std::shared_mutex> gate)
    : store_(store), txn_(txn), gate_(std::move(gate)) {}

ReadSnapshot::ReadSnapshot(ReadSnapshot&& other) noexcept
    : store_(other.store_),
      txn_(std::exchange(other.txn_, nullptr)),
      gate_(std::move(other.gate_)) {}

ReadSnapshot& ReadSnapshot::operator=(ReadSnapshot&& other) noexcept {
  if (this != &other) {
    if (txn_) mdb_txn_abort(txn_);
    store_ = other.store_;
    txn_ = std::exchange(other.txn_, nullptr);
    gate_ = std::move(other.gate_);
  }
  return *this;
}

ReadSnapshot::~ReadSnapshot() {
  if (txn_) mdb_txn_abort(txn_);
}

Result<std::optional<std::span<const std::uint8_t>>> ReadSnapshot::Get(
    Db db, std::span<const std::uint8_t> key) const {
  MDB_val k = ToVal(key), v{};
  const int rc = mdb_get(txn_, store_->dbi_[static_cast<int>(db)], &k, &v);
  if (rc == MDB_NOTFOUND) return std::optional<std::span<const std::uint8_t>>();
  if (rc != 0) return LmdbError(rc, std::string("read from ") + kDbNames[static_cast<int>(db)]);
  return std::optional<std::span<const std::uint8_t>>(FromVal(v));
}

Result<std::optional<std::span<const std::uint8_t>>> ReadSnapshot::Get(Db db,
                                                                       std::string_view key) const {
  return Get(db, Bytes(key));
}

Status ReadSnapshot::ForEach(Db db, std::span<const std::uint8_t> prefix,
                             const Visitor& visit) const {
  MDB_cursor* cursor = nullptr;
  int rc = mdb_cursor_open(txn_, store_->dbi_[static_cast<int>(db)], &cursor);
  if (rc != 0) return LmdbError(rc, "open cursor");
  MDB_val k = ToVal(prefix), v{};
  rc = mdb_cursor_get(cursor, &k, &v, prefix.empty() ? MDB_FIRST : MDB_SET_RANGE);
  Status status;
  while (rc == 0) {
    const auto key = FromVal(k);
    if (key.size() < prefix.size() || !std::equal(prefix.begin(), prefix.end(), key.begin())) break;
    status = visit(key, FromVal(v));
    if (!status.ok()) break;
    rc = mdb_cursor_get(cursor, &k, &v, MDB_NEXT);
  }
  mdb_cursor_close(cursor);
  if (!status.ok()) return status;
  if (rc != 0 && rc != MDB_NOTFOUND) return LmdbError(rc, "iterate");
  return Status::Ok();
}

Status ReadSnapshot::ForEachUntil(Db db, std::span<const std::uint8_t> prefix,
                                  std::span<const std::uint8_t> from,
                                  const StoppableVisitor& visit) const {
  MDB_cursor* cursor = nullptr;
  int rc = mdb_cursor_open(txn_, store_->dbi_[static_cast<int>(db)], &cursor);
  if (rc != 0) return LmdbError(rc, "open cursor");
  const std::span<const std::uint8_t> start = from.empty() ? prefix : from;
  MDB_val k = ToVal(start), v{};
  rc = mdb_cursor_get(cursor, &k, &v, start.empty() ? MDB_FIRST : MDB_SET_RANGE);
  Status status;
  while (rc == 0) {
    const auto key = FromVal(k);
    if (key.size() < prefix.size() || !std::equal(prefix.begin(), prefix.end(), key.begin())) break;
    Result<Walk> next = visit(key, FromVal(v));
    if (!next.ok()) {
      status = next.status();
      break;
    }
    if (*next == Walk::kStop) break;
    rc = mdb_cursor_get(cursor, &k, &v, MDB_NEXT);
  }
  mdb_cursor_close(cursor);
  if (!status.ok()) return status;
  if (rc != 0 && rc != MDB_NOTFOUND) return LmdbError(rc, "iterate");
  return Status::Ok();
}

std::uint64_t ReadSnapshot::txn_id() const {
  return mdb_txn_id(txn_);
}

// ---------------------------------------------------------------- TileStore

namespace {

// Whether LMDB can use the archive's lock file: it opens it for writing (and creates it when
// missing), also for read-only transactions.
bool CanUseLockFile(const std::string& directory) {
  const std::string lock = directory + "/lock.mdb";
  if (::access(lock.c_str(), F_OK) == 0) return ::access(lock.c_str(), W_OK) == 0;
  return ::access(directory.c_str(), W_OK) == 0;
}

}  // namespace

std::string TileStore::DataFileStamp(const std::string& directory) {
  struct stat info {};
  if (::stat((directory + "/data.mdb").c_str(), &info) != 0) return "missing";
  return std::to_string(info.st_size) + ":" + std::to_string(info.st_mtim.tv_sec) + "." +
         std::to_string(info.st_mtim.tv_nsec);
}

Result<std::uint64_t> TileStore::DeletePrefix(Db db, std::span<const std::uint8_t> prefix,
                                              std::size_t keys_per_batch) {
  keys_per_batch = std::max<std::size_t>(1, keys_per_batch);
  std::uint64_t deleted = 0;
  while (true) {
    WriteBatch batch;
    {
      ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, Snapshot());
      ASBUILT_RETURN_IF_ERROR(
          snapshot.ForEachUntil(db, prefix, {}, [&](auto key, auto) -> Result<ReadSnapshot::Walk> {
            batch.Delete(db, key);
            return batch.size() < keys_per_batch ? ReadSnapshot::Walk::kContinue
                                                 : ReadSnapshot::Walk::kStop;
          }));
    }  // the snapshot ends before the write: a map growth waits for open snapshots
    if (batch.empty()) return deleted;
    deleted += batch.size();
    ASBUILT_RETURN_IF_ERROR(Apply(batch).status());
  }
}

Result<std::unique_ptr<TileStore>> TileStore::Open(const std::string& directory,
                                                   const StoreOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const bool exists = fs::exists(fs::path(directory) / "data.mdb", ec);
  if (!exists) {
    if (!options.create || options.read_only)
      return Status::NotFound(directory + ": no archive here (data.mdb missing)");
    fs::create_directories(directory, ec);
    if (ec) return Status::IoError(directory + ": cannot create directory: " + ec.message());
  }
  std::unique_ptr<TileStore> store(new TileStore());
  store->directory_ = directory;
  store->read_only_ = options.read_only;
  store->lock_free_ = options.read_only && !CanUseLockFile(directory);
  if (store->lock_free_) store->opened_data_ = DataFileStamp(directory);
  int rc = mdb_env_create(&store->env_);
  if (rc != 0) return LmdbError(rc, directory);
  mdb_env_set_maxdbs(store->env_, kDbCount + 1);
  mdb_env_set_maxreaders(store->env_, kMaxReaders);
  // An existing map may be larger than the configured start: keep the larger (LMDB adopts the
  // file's recorded size when ours is smaller).
  mdb_env_set_mapsize(store->env_, options.initial_map_bytes);
  const unsigned flags =
      MDB_NOTLS | (options.read_only ? MDB_RDONLY : 0u) | (store->lock_free_ ? MDB_NOLOCK : 0u);
  rc = mdb_env_open(store->env_, directory.c_str(), flags, 0644);
  if (rc != 0) return LmdbError(rc, directory + ": cannot open archive");
  if (!store->lock_free_) {
    int dead = 0;
    mdb_reader_check(store->env_, &dead);
    store->stale_readers_cleared_ = dead;
  }

  MDB_txn* txn = nullptr;
  rc = mdb_txn_begin(store->env_, nullptr, options.read_only ? MDB_RDONLY : 0, &txn);
  if (rc == MDB_MAP_RESIZED) {
    mdb_env_set_mapsize(store->env_, 0);
    rc = mdb_txn_begin(store->env_, nullptr, options.read_only ? MDB_RDONLY : 0, &txn);
  }
  if (rc != 0) return LmdbError(rc, directory + ": cannot begin transaction");
  for (int i = 0; i < kDbCount; ++i) {
    rc = mdb_dbi_open(txn, kDbNames[i], options.read_only ? 0 : MDB_CREATE, &store->dbi_[i]);
    if (rc != 0) {
      mdb_txn_abort(txn);
      if (rc == MDB_NOTFOUND)
        return Status::Corruption(directory + ": not an asbuilt archive (database '" + kDbNames[i] +
                                  "' missing)");
      return LmdbError(rc, directory + ": open database " + kDbNames[i]);
    }
  }
  rc = mdb_txn_commit(txn);
  if (rc != 0) return LmdbError(rc, directory + ": open databases");
  return store;
}

TileStore::~TileStore() {
  if (env_) mdb_env_close(env_);
}

std::uint64_t TileStore::map_bytes() const {
  MDB_envinfo info{};
  mdb_env_info(env_, &info);
  return info.me_mapsize;
}

void TileStore::ReleaseMappedPages() const {
  // LMDB does not say where it mapped the file (mdb_env_info's address is that of MDB_FIXEDMAP
  // only), so the mappings of data.mdb are found in /proc/self/maps by device and inode.
  struct stat file {};
  if (::stat((directory_ + "/data.mdb").c_str(), &file) != 0) return;
  std::shared_lock gate(gate_);  // no resize moves the map meanwhile
  std::FILE* maps = std::fopen("/proc/self/maps", "r");
  if (!maps) return;
  char line[4096];
  while (std::fgets(line, sizeof line, maps)) {
    unsigned long start = 0, end = 0, offset = 0, inode = 0;
    unsigned major_id = 0, minor_id = 0;
    char perms[8] = {};
    if (std::sscanf(line, "%lx-%lx %7s %lx %x:%x %lu", &start, &end, perms, &offset, &major_id,
                    &minor_id, &inode) != 7)
      continue;
    if (inode != file.st_ino || major_id != major(file.st_dev) || minor_id != minor(file.st_dev))
      continue;
    // A shared, read-only file mapping: MADV_DONTNEED only unmaps; the data is the file's.
    ::madvise(reinterpret_cast<void*>(start), end - start, MADV_DONTNEED);
  }
  std::fclose(maps);
}

std::uint64_t TileStore::disk_bytes() const {
  struct stat st {};
  if (::stat((directory_ + "/data.mdb").c_str(), &st) != 0) return 0;
  return static_cast<std::uint64_t>(st.st_blocks) * 512;
}

namespace {

struct ReaderCount {
  int pid = 0;
  int active = 0;
};

// mdb_reader_list's callback: one line per slot in use, "pid thread txnid" (txnid "-" when the
// slot is idle), after a header line.
int CountReaderLine(const char* line, void* context) {
  auto* count = static_cast<ReaderCount*>(context);
  int pid = 0;
  unsigned long long thread = 0;
  char txn[32] = {};
  if (std::sscanf(line, "%d %llx %31s", &pid, &thread, txn) == 3 && pid == count->pid &&
      std::strcmp(txn, "-") != 0)
    ++count->active;
  return 0;
}

}  // namespace

int TileStore::ActiveReaders(int pid) const {
  if (lock_free_) return 0;  // no reader table without the lock file
  ReaderCount count{pid, 0};
  mdb_reader_list(env_, CountReaderLine, &count);
  return count.active;
}

Status TileStore::AdoptResizedMap() {
  resizes_waiting_.fetch_add(1);
  std::unique_lock exclusive(gate_);
  resizes_waiting_.fetch_sub(1);
  const int rc = mdb_env_set_mapsize(env_, 0);
  if (rc != 0) return LmdbError(rc, directory_ + ": adopt resized map");
  return Status::Ok();
}

Status TileStore::Grow(std::uint64_t at_least_extra) {
  resizes_waiting_.fetch_add(1);
  std::unique_lock exclusive(gate_);  // no transaction of this process is open past this line
  resizes_waiting_.fetch_sub(1);
  const std::uint64_t current = map_bytes();
  const std::uint64_t target = std::max(current * 2, current + 2 * at_least_extra + (1u << 20));
  const int rc = mdb_env_set_mapsize(env_, target);
  if (rc != 0) return LmdbError(rc, directory_ + ": grow map to " + std::to_string(target));
  map_growths_.fetch_add(1);
  return Status::Ok();
}

Result<ReadSnapshot> TileStore::Snapshot() const {
  // Without the lock file no reader slot protects a snapshot's pages from a writer: see the
  // header's rule. A data file that changed since the archive was opened means someone writes
  // it after all, and a new snapshot could read pages being reused.
  if (lock_free_ && DataFileStamp(directory_) != opened_data_)
    return Status::Unsupported(directory_ +
                               ": the archive changed while it was read without a lock file (it is "
                               "not writable here but someone writes it); reopen it");
  for (int attempt = 0; attempt < 8; ++attempt) {
    // Let a waiting resize go first (up to 50 ms: the caller may hold a snapshot it waits for).
    for (int ms = 0; ms < 50 && resizes_waiting_.load() > 0; ++ms)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    std::shared_lock gate(gate_);
    MDB_txn* txn = nullptr;
    const int rc = mdb_txn_begin(env_, nullptr, MDB_RDONLY, &txn);
    if (rc == 0) return ReadSnapshot(this, txn, std::move(gate));
    if (rc != MDB_MAP_RESIZED) return LmdbError(rc, directory_ + ": begin read");
    gate.unlock();
    // Another process grew the map; adopt its size and retry.
    ASBUILT_RETURN_IF_ERROR(const_cast<TileStore*>(this)->AdoptResizedMap());
  }
  return Status::IoError(directory_ + ": map keeps being resized by another process");
}

Result<std::uint64_t> TileStore::Apply(const WriteBatch& batch) {
  const WriteBatch* one[] = {&batch};
  return Apply(one);
}

Result<std::uint64_t> TileStore::Apply(std::span<const WriteBatch* const> batches) {
  ASBUILT_ASSIGN_OR_RETURN(const std::optional<std::uint64_t> txn_id,
                           ApplyGuarded(batches, nullptr));
  return *txn_id;  // no guard: always applied
}

Result<std::optional<std::uint64_t>> TileStore::ApplyIfUnchanged(
    const WriteBatch& batch, Db db, std::span<const std::uint8_t> key,
    const std::optional<std::vector<std::uint8_t>>& expected) {
  const WriteBatch* one[] = {&batch};
  const Guard guard{db, key, &expected};
  return ApplyGuarded(one, &guard);
}

// Whether the guard's entry holds what it expects, read inside the write transaction.
static Result<bool> GuardHolds(MDB_txn* txn, unsigned dbi, std::span<const std::uint8_t> key,
                               const std::optional<std::vector<std::uint8_t>>& expected) {
  MDB_val k = ToVal(key), v{};
  const int rc = mdb_get(txn, dbi, &k, &v);
  if (rc == MDB_NOTFOUND) return !expected.has_value();
  if (rc != 0) return LmdbError(rc, "guard read");
  if (!expected || v.mv_size != expected->size()) return false;
  return v.mv_size == 0 || std::memcmp(v.mv_data, expected->data(), v.mv_size) == 0;
}

Result<std::optional<std::uint64_t>> TileStore::ApplyGuarded(
    std::span<const WriteBatch* const> batches, const Guard* guard) {
  if (read_only_) return Status::InvalidArgument(directory_ + ": archive is open read-only");
  std::lock_guard writer(write_mutex_);
  std::uint64_t batch_bytes = 0;
  for (const WriteBatch* batch : batches)
    batch_bytes += batch->bytes();

  for (int attempt = 0; attempt < 64; ++attempt) {
    std::shared_lock gate(gate_);
    MDB_txn* txn = nullptr;
    int rc = mdb_txn_begin(env_, nullptr, 0, &txn);
    if (rc == MDB_MAP_RESIZED) {
      gate.unlock();
      ASBUILT_RETURN_IF_ERROR(AdoptResizedMap());
      continue;
    }
    if (rc != 0) return LmdbError(rc, directory_ + ": begin write");
    if (guard) {
      const Result<bool> holds =
          GuardHolds(txn, dbi_[static_cast<int>(guard->db)], guard->key, *guard->expected);
      if (!holds.ok() || !*holds) {
        mdb_txn_abort(txn);
        if (!holds.ok()) return holds.status().WithContext(directory_);
        return std::optional<std::uint64_t>();
      }
    }
    for (const WriteBatch* batch : batches) {
      for (const WriteBatch::Op& op : batch->ops_) {
        MDB_val k = ToVal(op.key);
        const unsigned dbi = dbi_[static_cast<int>(op.db)];
        if (op.erase) {
          rc = mdb_del(txn, dbi, &k, nullptr);
          if (rc == MDB_NOTFOUND) rc = 0;
        } else {
          MDB_val v = ToVal(op.value);
          rc = mdb_put(txn, dbi, &k, &v, 0);
        }
        if (rc != 0) break;
      }
      if (rc != 0) break;
    }
    std::uint64_t txn_id = 0;
    if (rc == 0) {
      txn_id = mdb_txn_id(txn);
      rc = mdb_txn_commit(txn);  // frees txn whatever the outcome
    } else {
      mdb_txn_abort(txn);
    }
    if (rc == 0) return std::optional<std::uint64_t>(txn_id);
    gate.unlock();
    if (rc == EIO)
      return Status::IoError(LmdbError(rc, directory_ + ": commit").message() +
                             ShortWriteCause(directory_));
    if (rc != MDB_MAP_FULL) return LmdbError(rc, directory_ + ": commit");
    // The whole transaction was discarded: grow with no transaction open and redo it.
    ASBUILT_RETURN_IF_ERROR(Grow(batch_bytes));
  }
  return Status::IoError(directory_ + ": batch does not fit even after growing the map 64 times");
}

}  // namespace asbuilt
