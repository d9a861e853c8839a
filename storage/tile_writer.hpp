// TileWriter: the single writer thread of an archive.
//
// Owns: a bounded queue of WriteBatches and the thread that commits them. Consecutive batches are
// grouped into one LMDB transaction up to `max_txn_bytes` or `max_txn_delay`, whichever comes
// first; a batch is never split, so after a crash each batch is entirely present or absent.
// Memory: at most `queue_bytes` of batches wait in the queue (Submit blocks beyond that), plus
// the transaction being committed.
// Thread-safety: Submit/Flush may be called from any thread. After the first failed commit the
// writer stops; every later Submit/Flush returns that error.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>

#include "storage/tile_store.hpp"

namespace asbuilt {

struct WriterOptions {
  std::uint64_t queue_bytes = 64ull << 20;
  std::uint64_t max_txn_bytes = 32ull << 20;
  std::chrono::milliseconds max_txn_delay{250};
};

class TileWriter {
 public:
  TileWriter(TileStore& store, WriterOptions options = {});
  ~TileWriter();  // Flush()es and joins; a failure then is lost: call Flush() to see it
  TileWriter(const TileWriter&) = delete;
  TileWriter& operator=(const TileWriter&) = delete;

  // Queues `batch`; blocks while the queue holds queue_bytes or more. `on_commit`, if set, runs on
  // the writer thread after the transaction holding the batch committed.
  Status Submit(WriteBatch batch, std::function<void()> on_commit = {});
  // Waits until every batch submitted so far is committed.
  Status Flush();

  std::uint64_t transactions() const;
  std::uint64_t batches_committed() const;

 private:
  struct Pending {
    WriteBatch batch;
    std::function<void()> on_commit;
  };
  void Run();

  TileStore& store_;
  const WriterOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable wake_writer_, wake_submitters_;
  std::deque<Pending> queue_;
  std::uint64_t queued_bytes_ = 0;
  std::uint64_t submitted_ = 0, committed_ = 0, transactions_ = 0;
  int flush_waiters_ = 0;
  bool stopping_ = false;
  Status failure_;
  std::thread thread_;
};

}  // namespace asbuilt
