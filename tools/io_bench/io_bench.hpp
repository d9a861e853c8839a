// IoBench: what the storage of this machine and the engine on it sustain (`asbuilt bench io`).
//
// Owns: one benchmark run on a scratch directory it creates (mkdtemp under a parent directory)
// and always removes, also on error and when `cancel` is raised (the CLI raises it on SIGINT).
// Nothing outside the scratch directory is written, read or advised. Measures, at 1 and N
// threads: sequential write with fsync of plain files; their sequential read (the raw-read
// baseline); sequential (key order) and random read of tiles from an LMDB archive of synthetic
// point tiles encoded with the real codec; tile decode against raw Zstd decode of the same
// frames; LMDB commit latency (p50/p99, each commit synced). Warm reads follow a pass that loaded
// the files; cold reads follow posix_fadvise(POSIX_FADV_DONTNEED) on every scratch file (the
// archive closed, so that no mapping pins its pages), or O_DIRECT for the plain files where the
// file system allows it. Whether the drop worked is measured, not assumed: mincore() counts the
// pages still resident after it, and the cold figures are compared against the warm ones.
// Thread-safety: RunIoBench may be called from one thread at a time per scratch parent; it
// starts and joins its own threads.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "storage/status.hpp"

namespace asbuilt {

class ProgressReporter;

struct IoBenchOptions {
  std::string parent_directory;               // the scratch directory is created inside it
  std::uint64_t size_bytes = 1ull << 30;      // bound on scratch data (plain files + archive)
  std::uint32_t tile_size = 64;               // synthetic tiles are tile_size × tile_size cells
  bool cold = false;                          // also measure with a dropped page cache
  unsigned threads = 1;                       // N (the second column); 1 measures one column
  std::uint64_t memory_bytes = 1ull << 30;    // in-memory frames for the decode rows stay below 1/4
  const std::atomic<bool>* cancel = nullptr;  // raised: stop, clean up, return kCancelled
  ProgressReporter* progress = nullptr;       // advanced once per measurement phase
};

// One figure: `measure` ("tile_random_read_cold") in `unit` at `threads` threads.
struct IoBenchRow {
  std::string measure;
  std::string unit;
  unsigned threads = 1;
  double value = 0;
};

struct IoBenchReport {
  std::string scratch_directory;    // removed when RunIoBench returns
  std::string file_system;          // "ext4", "tmpfs", "overlay", ... (statfs), or its magic
  std::uint64_t plain_bytes = 0;    // bytes of plain files written per pass
  std::uint64_t archive_bytes = 0;  // stored tile bytes in the archive
  std::uint64_t tiles = 0, points = 0;
  std::uint32_t tile_size = 0;
  std::vector<unsigned> thread_counts;  // {1} or {1, N}
  // Cold-cache method of the archive (LMDB maps its file, so never O_DIRECT) and of the plain
  // files ("o_direct" where open(O_DIRECT) works there, else "fadvise"); empty without --cold.
  std::string archive_cold_method, plain_cold_method;
  // Fraction of the archive's pages still resident after the drop (mincore), 0 = all dropped.
  double resident_after_drop = -1;
  // The drop worked: under 10 % of pages resident and the cold sequential tile read slower than
  // the warm one.
  bool cold_effective = false;
  std::vector<IoBenchRow> rows;

  // The value of `measure` at `threads`, or a negative number when it was not measured.
  double Value(const std::string& measure, unsigned threads) const;
};

// REQUIRES: options.tile_size in 8..1024, options.threads >= 1.
// kBadInput when the parent directory does not exist or is not a directory (naming it),
// kInvalidArgument when size_bytes is under 8 MiB or over the free space there,
// kIoError when the file system refuses, kCancelled when `cancel` was raised.
Result<IoBenchReport> RunIoBench(const IoBenchOptions& options);

}  // namespace asbuilt
