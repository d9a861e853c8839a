#include "tools/io_bench/io_bench.hpp"

#include <fcntl.h>
#include <linux/magic.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/statfs.h>
#include <sys/statvfs.h>
#include <unistd.h>
#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <random>
#include <thread>

#include "engine/run/progress.hpp"
#include "storage/archive_meta.hpp"
#include "storage/blob_codec.hpp"
#include "storage/point_tile.hpp"
#include "storage/tile_key.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {
namespace {

using Clock = std::chrono::steady_clock;
constexpr std::size_t kChunk = 1 << 20;  // plain-file I/O unit; O_DIRECT needs it aligned
constexpr std::uint32_t kTileColumns = 64;
constexpr int kCommitsPerPass = 96;
constexpr std::size_t kRandomReadsPerPass = 3000;

double Seconds(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double Percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  return values[std::min(values.size() - 1, static_cast<std::size_t>(p * values.size()))];
}

Status Errno(const std::string& what) {
  return Status::IoError(what + ": " + std::strerror(errno));
}

bool Cancelled(const IoBenchOptions& options) {
  return options.cancel != nullptr && options.cancel->load(std::memory_order_relaxed);
}

// Runs work(id) on `threads` threads (the calling thread is one of them); the first error wins.
Status RunThreads(unsigned threads, const std::function<Status(unsigned)>& work) {
  std::vector<Status> results(threads);
  std::vector<std::thread> pool;
  for (unsigned id = 1; id < threads; ++id)
    pool.emplace_back([&, id] { results[id] = work(id); });
  results[0] = work(0);
  for (std::thread& thread : pool)
    thread.join();
  for (const Status& status : results)
    if (!status.ok()) return status;
  return Status::Ok();
}

// Removes the scratch directory whatever way the run ends.
struct ScratchGuard {
  std::string path;
  ~ScratchGuard() {
    std::error_code ignored;
    if (!path.empty()) std::filesystem::remove_all(path, ignored);
  }
};

std::string FileSystemName(const std::string& path) {
  struct statfs info {};
  if (statfs(path.c_str(), &info) != 0) return "unknown";
  switch (static_cast<unsigned long>(info.f_type)) {
    case EXT4_SUPER_MAGIC:
      return "ext4";
    case TMPFS_MAGIC:
      return "tmpfs";
    case OVERLAYFS_SUPER_MAGIC:
      return "overlay";
    case XFS_SUPER_MAGIC:
      return "xfs";
    case BTRFS_SUPER_MAGIC:
      return "btrfs";
    case NFS_SUPER_MAGIC:
      return "nfs";
    default: {
      char hex[32];
      std::snprintf(hex, sizeof hex, "0x%lx", static_cast<unsigned long>(info.f_type));
      return hex;
    }
  }
}

// Writes dirty pages out, then asks the kernel to drop the file's cached pages. Pages that are
// dirty or mapped stay; the caller measures what stayed (ResidentFraction).
Status DropCachedPages(const std::string& path) {
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Errno(path);
  Status status;
  if (fdatasync(fd) != 0) status = Errno(path + ": fdatasync");
  const int rc = posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED);
  if (status.ok() && rc != 0)
    status = Status::IoError(path + ": posix_fadvise: " + std::strerror(rc));
  close(fd);
  return status;
}

// Resident pages over all pages of `path`, by mincore() on a fresh read-only mapping.
Result<std::pair<std::uint64_t, std::uint64_t>> ResidentPages(const std::string& path) {
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Errno(path);
  struct stat info {};
  if (fstat(fd, &info) != 0 || info.st_size == 0) {
    close(fd);
    return std::pair<std::uint64_t, std::uint64_t>{0, 0};
  }
  const std::size_t bytes = static_cast<std::size_t>(info.st_size);
  void* map = mmap(nullptr, bytes, PROT_READ, MAP_SHARED, fd, 0);
  close(fd);
  if (map == MAP_FAILED) return Errno(path + ": mmap");
  const std::size_t page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  std::vector<unsigned char> resident((bytes + page - 1) / page);
  const int rc = mincore(map, bytes, resident.data());
  munmap(map, bytes);
  if (rc != 0) return Errno(path + ": mincore");
  std::uint64_t count = 0;
  for (unsigned char flag : resident)
    count += flag & 1u;
  return std::pair<std::uint64_t, std::uint64_t>{count, resident.size()};
}

// A synthetic scan tile: a smooth wall with millimetre noise seen from a scanner, 3 % of cells
// without a return, so that the codec compresses it about as it compresses real scans.
PointTile SyntheticTile(std::uint32_t scan, std::uint16_t row, std::uint16_t col,
                        std::uint32_t size) {
  PointTile tile;
  tile.header = {{scan, kPointsLayer, row, col},
                 static_cast<std::uint16_t>(size),
                 static_cast<std::uint16_t>(size)};
  std::mt19937_64 rng((std::uint64_t{scan} << 40) ^ (std::uint64_t{row} << 20) ^ col);
  std::normal_distribution<double> noise(0.0, 0.0008);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double step = 0.0005;  // radians between beams
  for (std::uint32_t r = 0; r < size; ++r)
    for (std::uint32_t c = 0; c < size; ++c) {
      if (uniform(rng) < 0.03) continue;
      const double azimuth = (col * size + c) * step;
      const double zenith = 0.3 + (row * size + r) * step * 0.5;
      const double range =
          6.0 + 1.5 * std::sin(azimuth * 3.0) + 0.4 * std::cos(zenith * 5.0) + noise(rng);
      const double xyz[3] = {range * std::cos(azimuth) * std::sin(zenith),
                             range * std::sin(azimuth) * std::sin(zenith),
                             range * std::cos(zenith)};
      std::int64_t q[3];
      for (int i = 0; i < 3; ++i)
        q[i] = std::llround(xyz[i] / tile.quantum);
      const auto intensity =
          static_cast<std::uint16_t>(20000 + 8000 * std::sin(azimuth * 40.0) + 500 * uniform(rng));
      (void)AppendPoint(tile, q, r * size + c, intensity, nullptr);
    }
  return tile;
}

class Bench {
 public:
  Bench(const IoBenchOptions& options, IoBenchReport& report)
      : options_(options), report_(report) {}

  Status Run() {
    for (unsigned threads : report_.thread_counts) {
      ASBUILT_RETURN_IF_ERROR(PlainFiles(threads));
      Advance();
    }
    ASBUILT_RETURN_IF_ERROR(BuildArchive());
    Advance();
    for (unsigned threads : report_.thread_counts) {
      ASBUILT_RETURN_IF_ERROR(TileReads(threads));
      ASBUILT_RETURN_IF_ERROR(Commits(threads));
      Advance();
    }
    ASBUILT_RETURN_IF_ERROR(Decode());
    Advance();
    if (options_.cold) {
      const double warm = report_.Value("tile_sequential_read_warm", 1);
      const double cold = report_.Value("tile_sequential_read_cold", 1);
      report_.cold_effective = report_.resident_after_drop >= 0 &&
                               report_.resident_after_drop < 0.1 && cold > 0 && cold < warm;
    }
    return Status::Ok();
  }

 private:
  void Add(const std::string& measure, const std::string& unit, unsigned threads, double value) {
    report_.rows.push_back({measure, unit, threads, value});
  }
  void Advance() {
    if (options_.progress != nullptr) options_.progress->Advance(1);
  }
  std::string Path(const std::string& name) const { return report_.scratch_directory + "/" + name; }
  std::string ArchivePath() const { return Path("archive"); }

  // Plain files: sequential write + fsync, then warm and (with --cold) cold sequential read.
  Status PlainFiles(unsigned threads) {
    const std::uint64_t per_thread = report_.plain_bytes / threads / kChunk * kChunk;
    std::vector<std::string> files;
    for (unsigned id = 0; id < threads; ++id)
      files.push_back(Path("plain-" + std::to_string(threads) + "-" + std::to_string(id)));
    std::vector<std::uint8_t> pattern(kChunk);
    std::mt19937_64 rng(7);
    for (std::size_t i = 0; i < pattern.size(); i += 8) {
      const std::uint64_t word = rng();
      std::memcpy(pattern.data() + i, &word, 8);
    }
    auto start = Clock::now();
    ASBUILT_RETURN_IF_ERROR(RunThreads(threads, [&](unsigned id) -> Status {
      const int fd = open(files[id].c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
      if (fd < 0) return Errno(files[id]);
      Status status;
      for (std::uint64_t done = 0; done < per_thread && status.ok(); done += kChunk) {
        if (Cancelled(options_))
          status = Status::Cancelled("bench io interrupted");
        else if (write(fd, pattern.data(), kChunk) != static_cast<ssize_t>(kChunk))
          status = Errno(files[id] + ": write");
      }
      if (status.ok() && fsync(fd) != 0) status = Errno(files[id] + ": fsync");
      close(fd);
      return status;
    }));
    const double total = static_cast<double>(per_thread * threads);
    Add("plain_sequential_write_fsync", "MB/s", threads, total / 1e6 / Seconds(start));

    auto read_all = [&](bool direct) -> Status {
      return RunThreads(threads, [&](unsigned id) -> Status {
        const int fd = open(files[id].c_str(), O_RDONLY | O_CLOEXEC | (direct ? O_DIRECT : 0));
        if (fd < 0) return Errno(files[id]);
        void* buffer = std::aligned_alloc(4096, kChunk);
        Status status;
        for (std::uint64_t done = 0; done < per_thread && status.ok(); done += kChunk) {
          if (Cancelled(options_))
            status = Status::Cancelled("bench io interrupted");
          else if (pread(fd, buffer, kChunk, static_cast<off_t>(done)) !=
                   static_cast<ssize_t>(kChunk))
            status = Errno(files[id] + ": read");
        }
        std::free(buffer);
        close(fd);
        return status;
      });
    };
    start = Clock::now();
    ASBUILT_RETURN_IF_ERROR(read_all(false));
    Add("plain_sequential_read_warm", "MB/s", threads, total / 1e6 / Seconds(start));

    if (options_.cold) {
      if (report_.plain_cold_method.empty()) report_.plain_cold_method = ProbeDirect(files[0]);
      const bool direct = report_.plain_cold_method == "o_direct";
      if (!direct)
        for (const std::string& file : files)
          ASBUILT_RETURN_IF_ERROR(DropCachedPages(file));
      start = Clock::now();
      ASBUILT_RETURN_IF_ERROR(read_all(direct));
      Add("plain_sequential_read_cold", "MB/s", threads, total / 1e6 / Seconds(start));
    }
    for (const std::string& file : files)
      std::filesystem::remove(file);
    return Status::Ok();
  }

  // "o_direct" when an aligned O_DIRECT read of `file` works on this file system, else "fadvise".
  static std::string ProbeDirect(const std::string& file) {
    const int fd = open(file.c_str(), O_RDONLY | O_CLOEXEC | O_DIRECT);
    if (fd < 0) return "fadvise";
    void* buffer = std::aligned_alloc(4096, kChunk);
    const bool ok = pread(fd, buffer, kChunk, 0) == static_cast<ssize_t>(kChunk);
    std::free(buffer);
    close(fd);
    return ok ? "o_direct" : "fadvise";
  }

  // The archive: synthetic tiles encoded with the real codec, committed in batches of ~4 MiB,
  // until the data file's allocated bytes (LMDB pages, overhead included), plus what the commit
  // passes will add, reach the budget.
  Status BuildArchive() {
    ASBUILT_ASSIGN_OR_RETURN(store_, TileStore::Open(ArchivePath(), {.create = true}));
    ASBUILT_ASSIGN_OR_RETURN(commit_blob_, EncodePointTile(SyntheticTile(1, 0, 0, CommitTile())));
    const std::uint64_t page_rounded = (commit_blob_.size() / 4096 + 2) * 4096;
    const std::uint64_t reserve = page_rounded * kCommitsPerPass * report_.thread_counts.size();
    const std::uint64_t budget = options_.size_bytes - report_.plain_bytes;
    // Estimated data file bytes: allocated after the last commit, plus pending values with
    // LMDB's overflow-page rounding.
    std::uint64_t committed = store_->disk_bytes(), pending = 0;
    auto full = [&] { return committed + pending + reserve >= budget; };
    std::uint16_t row = 0;
    while (!full() && row < 0xffff) {
      WriteBatch batch;
      for (std::uint32_t col = 0; col < kTileColumns && !full(); ++col) {
        if (Cancelled(options_)) return Status::Cancelled("bench io interrupted");
        PointTile tile = SyntheticTile(0, row, static_cast<std::uint16_t>(col), report_.tile_size);
        ASBUILT_ASSIGN_OR_RETURN(std::vector<std::uint8_t> blob, EncodePointTile(tile));
        report_.archive_bytes += blob.size();
        pending += (blob.size() / 4096 + 1) * 4096;
        report_.points += tile.size();
        keys_.push_back(tile.header.key);
        batch.Put(Db::kTiles, EncodeTileKey(tile.header.key), std::move(blob));
        if (batch.bytes() >= (4u << 20)) {
          ASBUILT_RETURN_IF_ERROR(store_->Apply(batch).status());
          batch = WriteBatch();
          committed = store_->disk_bytes();
          pending = 0;
        }
      }
      if (!batch.empty()) ASBUILT_RETURN_IF_ERROR(store_->Apply(batch).status());
      committed = store_->disk_bytes();
      pending = 0;
      if (!keys_.empty() && keys_.back().tile_row == row) ++row;
    }
    if (keys_.empty())
      return Status::InvalidArgument("--size " + std::to_string(options_.size_bytes >> 20) +
                                     " MiB leaves no room for tiles of " +
                                     std::to_string(report_.tile_size) + "; give more");
    rows_ = row;
    report_.tiles = keys_.size();
    return Status::Ok();
  }

  // Commit-latency tiles stay small whatever --tile: the figure is the synced commit's.
  std::uint32_t CommitTile() const { return std::min<std::uint32_t>(report_.tile_size, 32); }

  // Closes the archive, drops its pages, measures what stayed resident, reopens it.
  Status DropArchive() {
    store_.reset();
    std::uint64_t resident = 0, pages = 0;
    for (const auto& entry : std::filesystem::directory_iterator(ArchivePath())) {
      ASBUILT_RETURN_IF_ERROR(DropCachedPages(entry.path().string()));
      if (entry.path().filename() == "data.mdb") {
        ASBUILT_ASSIGN_OR_RETURN(auto counts, ResidentPages(entry.path().string()));
        resident += counts.first;
        pages += counts.second;
      }
    }
    const double fraction = pages == 0 ? 0 : static_cast<double>(resident) / pages;
    report_.resident_after_drop = std::max(report_.resident_after_drop, fraction);
    ASBUILT_ASSIGN_OR_RETURN(store_, TileStore::Open(ArchivePath(), {}));
    return Status::Ok();
  }

  // One pass over every tile in key order (rows dealt round-robin to the threads), each fetched
  // from LMDB and fully decoded.
  Status SequentialTiles(unsigned threads, double& seconds) {
    const auto start = Clock::now();
    ASBUILT_RETURN_IF_ERROR(RunThreads(threads, [&](unsigned id) -> Status {
      ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store_->Snapshot());
      for (std::uint32_t row = id; row < rows_; row += threads) {
        const auto key = EncodeTileKey({0, kPointsLayer, static_cast<std::uint16_t>(row), 0});
        ASBUILT_RETURN_IF_ERROR(
            snapshot.ForEach(Db::kTiles, std::span<const std::uint8_t>(key.data(), 8),
                             [&](auto, std::span<const std::uint8_t> value) -> Status {
                               if (Cancelled(options_))
                                 return Status::Cancelled("bench io interrupted");
                               return DecodePointTile(value).status();
                             }));
      }
      return Status::Ok();
    }));
    seconds = Seconds(start);
    return Status::Ok();
  }

  // Random gets of tiles, each fetched and decoded; per-read latencies in microseconds.
  Status RandomTiles(unsigned threads, std::vector<double>& latencies_us, double& seconds) {
    std::vector<std::vector<double>> per_thread(threads);
    const std::size_t reads = std::min<std::size_t>(kRandomReadsPerPass, keys_.size() * 2);
    const auto start = Clock::now();
    ASBUILT_RETURN_IF_ERROR(RunThreads(threads, [&](unsigned id) -> Status {
      ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store_->Snapshot());
      std::mt19937_64 rng(100 + id);
      for (std::size_t i = id; i < reads; i += threads) {
        if (Cancelled(options_)) return Status::Cancelled("bench io interrupted");
        const auto read_start = Clock::now();
        const TileKey& key = keys_[rng() % keys_.size()];
        ASBUILT_ASSIGN_OR_RETURN(auto blob, snapshot.Get(Db::kTiles, EncodeTileKey(key)));
        if (!blob) return Status::Internal("bench io: a written tile is missing");
        ASBUILT_RETURN_IF_ERROR(DecodePointTile(*blob).status());
        per_thread[id].push_back(Seconds(read_start) * 1e6);
      }
      return Status::Ok();
    }));
    seconds = Seconds(start);
    latencies_us.clear();
    for (const auto& values : per_thread)
      latencies_us.insert(latencies_us.end(), values.begin(), values.end());
    return Status::Ok();
  }

  Status TileReads(unsigned threads) {
    const double mb = static_cast<double>(report_.archive_bytes) / 1e6;
    const double tiles = static_cast<double>(report_.tiles);
    struct Mode {
      const char* suffix;
      bool cold;
    };
    std::vector<Mode> modes;
    if (options_.cold) modes.push_back({"_cold", true});
    modes.push_back({"_warm", false});
    for (const Mode& mode : modes) {
      double seconds = 0;
      if (mode.cold) {
        ASBUILT_RETURN_IF_ERROR(DropArchive());
        report_.archive_cold_method = "fadvise";
      } else {
        ASBUILT_RETURN_IF_ERROR(SequentialTiles(threads, seconds));  // loads the pages
      }
      ASBUILT_RETURN_IF_ERROR(SequentialTiles(threads, seconds));
      Add(std::string("tile_sequential_read") + mode.suffix, "MB/s", threads, mb / seconds);
      Add(std::string("tile_sequential_read") + mode.suffix + "_tiles", "tiles/s", threads,
          tiles / seconds);
      if (mode.cold) ASBUILT_RETURN_IF_ERROR(DropArchive());
      std::vector<double> latencies;
      ASBUILT_RETURN_IF_ERROR(RandomTiles(threads, latencies, seconds));
      Add(std::string("tile_random_read") + mode.suffix, "tiles/s", threads,
          static_cast<double>(latencies.size()) / seconds);
      Add(std::string("tile_random_read") + mode.suffix + "_p50", "us", threads,
          Percentile(latencies, 0.5));
      Add(std::string("tile_random_read") + mode.suffix + "_p99", "us", threads,
          Percentile(latencies, 0.99));
    }
    return Status::Ok();
  }

  // Synced commits of one tile each (another scan, so the archive's tiles stay as they are),
  // `threads` committers at once; latency includes waiting for the other committers.
  Status Commits(unsigned threads) {
    const std::vector<std::uint8_t>& blob = commit_blob_;
    std::vector<std::vector<double>> per_thread(threads);
    const auto start = Clock::now();
    ASBUILT_RETURN_IF_ERROR(RunThreads(threads, [&](unsigned id) -> Status {
      for (int i = static_cast<int>(id); i < kCommitsPerPass; i += static_cast<int>(threads)) {
        if (Cancelled(options_)) return Status::Cancelled("bench io interrupted");
        WriteBatch batch;
        batch.Put(Db::kTiles,
                  EncodeTileKey({1 + threads, kPointsLayer, 0, static_cast<std::uint16_t>(i)}),
                  blob);
        const auto commit_start = Clock::now();
        ASBUILT_RETURN_IF_ERROR(store_->Apply(batch).status());
        per_thread[id].push_back(Seconds(commit_start) * 1e3);
      }
      return Status::Ok();
    }));
    const double seconds = Seconds(start);
    std::vector<double> latencies;
    for (const auto& values : per_thread)
      latencies.insert(latencies.end(), values.begin(), values.end());
    Add("lmdb_commit", "commits/s", threads, kCommitsPerPass / seconds);
    Add("lmdb_commit_p50", "ms", threads, Percentile(latencies, 0.5));
    Add("lmdb_commit_p99", "ms", threads, Percentile(latencies, 0.99));
    return Status::Ok();
  }

  // Tile decode of frames held in memory against Zstd-decoding the same frames (the baseline:
  // no checksum, no message parsing), best of three rounds each, at every thread count.
  Status Decode() {
    const std::uint64_t limit =
        std::min<std::uint64_t>({options_.memory_bytes / 4, 64ull << 20, report_.archive_bytes});
    std::vector<std::vector<std::uint8_t>> blobs;
    std::uint64_t held = 0, raw = 0, points = 0;
    {
      ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store_->Snapshot());
      const Status status =
          snapshot.ForEach(Db::kTiles, {}, [&](auto, std::span<const std::uint8_t> value) {
            if (held >= limit) return Status::Cancelled("enough frames held");
            blobs.emplace_back(value.begin(), value.end());
            held += value.size();
            ASBUILT_ASSIGN_OR_RETURN(const std::uint64_t size, PeekBlobRawSize(value));
            raw += size;
            return Status::Ok();
          });
      if (!status.ok() && status.code() != StatusCode::kCancelled) return status;
    }
    if (blobs.empty()) return Status::Internal("bench io: no tiles to decode");
    for (const auto& blob : blobs) {
      ASBUILT_ASSIGN_OR_RETURN(PointTile tile, DecodePointTile(blob));
      points += tile.size();
    }
    for (unsigned threads : report_.thread_counts) {
      double engine_s = 1e30, zstd_s = 1e30;
      for (int round = 0; round < 3; ++round) {
        auto start = Clock::now();
        ASBUILT_RETURN_IF_ERROR(RunThreads(threads, [&](unsigned id) -> Status {
          for (std::size_t i = id; i < blobs.size(); i += threads) {
            if (Cancelled(options_)) return Status::Cancelled("bench io interrupted");
            ASBUILT_RETURN_IF_ERROR(DecodePointTile(blobs[i]).status());
          }
          return Status::Ok();
        }));
        engine_s = std::min(engine_s, Seconds(start));
        start = Clock::now();
        ASBUILT_RETURN_IF_ERROR(RunThreads(threads, [&](unsigned id) -> Status {
          ZSTD_DCtx* context = ZSTD_createDCtx();
          std::vector<std::uint8_t> out;
          Status status;
          for (std::size_t i = id; i < blobs.size() && status.ok(); i += threads) {
            const auto size = PeekBlobRawSize(blobs[i]);
            if (!size.ok()) {
              status = size.status();
              break;
            }
            out.resize(*size);
            const std::size_t rc = ZSTD_decompressDCtx(context, out.data(), out.size(),
                                                       blobs[i].data() + kBlobHeaderSize,
                                                       blobs[i].size() - kBlobHeaderSize);
            if (ZSTD_isError(rc)) status = Status::Internal("bench io: zstd refused a frame");
          }
          ZSTD_freeDCtx(context);
          return status;
        }));
        zstd_s = std::min(zstd_s, Seconds(start));
      }
      const double raw_mb = static_cast<double>(raw) / 1e6;
      Add("tile_decode", "MB/s", threads, raw_mb / engine_s);
      Add("tile_decode_points", "Mpoints/s", threads, static_cast<double>(points) / 1e6 / engine_s);
      Add("zstd_decode", "MB/s", threads, raw_mb / zstd_s);
    }
    return Status::Ok();
  }

  const IoBenchOptions& options_;
  IoBenchReport& report_;
  std::unique_ptr<TileStore> store_;
  std::vector<TileKey> keys_;
  std::vector<std::uint8_t> commit_blob_;
  std::uint32_t rows_ = 0;
};

}  // namespace

double IoBenchReport::Value(const std::string& measure, unsigned threads) const {
  for (const IoBenchRow& row : rows)
    if (row.measure == measure && row.threads == threads) return row.value;
  return -1;
}

Result<IoBenchReport> RunIoBench(const IoBenchOptions& options) {
  std::error_code error;
  if (!std::filesystem::is_directory(options.parent_directory, error))
    return Status::BadInput(options.parent_directory + ": no such directory (--dir)");
  if (options.size_bytes < (8ull << 20))
    return Status::InvalidArgument("--size must be at least 8M");
  struct statvfs space {};
  if (statvfs(options.parent_directory.c_str(), &space) != 0)
    return Errno(options.parent_directory);
  const std::uint64_t free_bytes = std::uint64_t{space.f_bavail} * space.f_frsize;
  if (options.size_bytes + options.size_bytes / 4 > free_bytes)
    return Status::InvalidArgument(options.parent_directory + ": --size " +
                                   std::to_string(options.size_bytes >> 20) + " MiB does not fit " +
                                   std::to_string(free_bytes >> 20) + " MiB free");

  IoBenchReport report;
  std::string pattern =
      (std::filesystem::path(options.parent_directory) / "asbuilt-bench-io-XXXXXX").string();
  if (mkdtemp(pattern.data()) == nullptr) return Errno(options.parent_directory + ": mkdtemp");
  ScratchGuard guard{pattern};
  report.scratch_directory = pattern;
  report.file_system = FileSystemName(pattern);
  report.tile_size = options.tile_size;
  report.thread_counts = {1};
  if (options.threads > 1) report.thread_counts.push_back(options.threads);
  report.plain_bytes = options.size_bytes / 2 / kChunk * kChunk;
  if (options.progress != nullptr) options.progress->SetTotal(2 * report.thread_counts.size() + 2);

  Bench bench(options, report);
  ASBUILT_RETURN_IF_ERROR(bench.Run());
  return report;
}

}  // namespace asbuilt
