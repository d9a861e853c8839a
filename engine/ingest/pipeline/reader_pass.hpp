// RunPass: one pass over a PointReader as a TBB pipeline whose stages are the named members of a
// PassStages:
//   read chunks (serial) → decode: the reader's ParseChunk, then Decode (parallel)
//   → Place (serial, in file order; may close bands of cells) → Finish each closed band
//   (parallel) → Commit each (serial, in order)
// with a bounded number of chunks in flight (2 · threads + 2), so a pass over any file runs in
// bounded memory; decoded batches are reused, so a pass allocates their arrays about once a thread.
// The first failure ends the pass and is returned (a reader's error travels down the pipeline
// like data, so the one earliest in the file is reported first); a raised cancel flag stops
// taking chunks and lets those in flight finish, without an error: callers check it.
// Also ForEachBatch (a pass that only decodes and looks at each batch in order) and ByteProgress.
// Thread-safety: RunPass runs its stages on the threads of its own arena; a PassStages object
// gets Decode and Finish calls from several threads at once, Place and Commit from one at a time.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

#include "engine/ingest/formats/point_reader.hpp"
#include "engine/ingest/pipeline/band_unit.hpp"
#include "engine/run/progress.hpp"

namespace asbuilt {

struct PassOptions {
  unsigned threads = 2;
  std::size_t chunk_bytes = 4u << 20;
  const std::atomic<bool>* cancel = nullptr;  // stops the pass early (no error by itself)

  // The chunk size of the ingest passes: 1/64 of the memory budget, 256 KiB to 8 MiB.
  static PassOptions ForBudget(unsigned threads, std::uint64_t memory_bytes,
                               const std::atomic<bool>* cancel);
};

class PassStages {
 public:
  virtual ~PassStages() = default;
  // Any thread: per-point work on a decoded batch.
  virtual Status Decode(PointBatch& /*batch*/) { return Status::Ok(); }
  // In file order, one batch at a time; bands it completes go to `closed`, in order.
  virtual Status Place(PointBatch& batch, std::vector<BandUnit>& closed) = 0;
  // Any thread: a closed band made ready to commit.
  virtual Status Finish(BandUnit& /*unit*/) { return Status::Ok(); }
  // In order, one band at a time.
  virtual Status Commit(BandUnit& /*unit*/) { return Status::Ok(); }
};

Status RunPass(PointReader& reader, const PassOptions& options, PassStages& stages);

// A pass that calls `parallel` on each decoded batch on any thread and `serial` on each batch in
// file order (either may be empty).
Status ForEachBatch(PointReader& reader, const PassOptions& options,
                    const std::function<Status(PointBatch&)>& parallel,
                    const std::function<Status(PointBatch&)>& serial);

// Progress in bytes of one pass over a reader's data: a batch's end offset (a file offset)
// counts from the reader's data_offset(), at most its data_bytes(), so a pass advances the
// reporter by at most data_bytes() whatever lies before the data (a LAS or PLY header, earlier
// PTX scans) and the passes' sum never exceeds the total of passes × data_bytes() (a stream of
// unknown length, data_bytes() 0, is not bounded).
struct ByteProgress {
  ProgressReporter* reporter = nullptr;
  std::uint64_t begin = 0, span = 0, last = 0;
  void Start(std::uint64_t data_offset, std::uint64_t data_bytes) {
    begin = data_offset;
    span = data_bytes;
    last = 0;
  }
  void Start(const PointReader& reader) { Start(reader.data_offset(), reader.data_bytes()); }
  void To(std::uint64_t offset, std::uint64_t points) {
    if (!reporter) return;
    std::uint64_t at = offset > begin ? offset - begin : 0;
    if (span > 0) at = std::min(at, span);  // 0: a stream of unknown length
    reporter->Advance(at > last ? at - last : 0, points);
    last = std::max(last, at);
  }
};

}  // namespace asbuilt
