#include "storage/tile_writer.hpp"

#include <vector>

namespace asbuilt {

TileWriter::TileWriter(TileStore& store, WriterOptions options)
    : store_(store), options_(options), thread_([this] { Run(); }) {}

TileWriter::~TileWriter() {
  (void)Flush();
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_writer_.notify_all();
  thread_.join();
}

Status TileWriter::Submit(WriteBatch batch, std::function<void()> on_commit) {
  std::unique_lock lock(mutex_);
  // A batch larger than the whole queue still goes in when the queue is empty.
  wake_submitters_.wait(lock, [&] {
    return !failure_.ok() || queued_bytes_ == 0 ||
           queued_bytes_ + batch.bytes() <= options_.queue_bytes;
  });
  if (!failure_.ok()) return failure_;
  queued_bytes_ += batch.bytes();
  queue_.push_back({std::move(batch), std::move(on_commit)});
  ++submitted_;
  lock.unlock();
  wake_writer_.notify_one();
  return Status::Ok();
}

Status TileWriter::Flush() {
  std::unique_lock lock(mutex_);
  const std::uint64_t target = submitted_;
  ++flush_waiters_;
  wake_writer_.notify_one();
  wake_submitters_.wait(lock, [&] { return !failure_.ok() || committed_ >= target; });
  --flush_waiters_;
  return failure_;
}

std::uint64_t TileWriter::transactions() const {
  std::lock_guard lock(mutex_);
  return transactions_;
}

std::uint64_t TileWriter::batches_committed() const {
  std::lock_guard lock(mutex_);
  return committed_;
}

void TileWriter::Run() {
  std::unique_lock lock(mutex_);
  while (true) {
    wake_writer_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
    if (queue_.empty()) {
      if (stopping_) return;
      continue;
    }
    // Gather whole batches up to the size bound, waiting up to max_txn_delay for more to arrive.
    std::vector<Pending> group;
    std::uint64_t group_bytes = 0;
    const auto deadline = std::chrono::steady_clock::now() + options_.max_txn_delay;
    while (true) {
      while (!queue_.empty() && (group.empty() || group_bytes + queue_.front().batch.bytes() <=
                                                      options_.max_txn_bytes)) {
        group_bytes += queue_.front().batch.bytes();
        group.push_back(std::move(queue_.front()));
        queue_.pop_front();
      }
      // Commit now when the group is full, the next batch does not fit, or someone waits.
      if (!queue_.empty() || group_bytes >= options_.max_txn_bytes || stopping_ ||
          flush_waiters_ > 0)
        break;
      if (wake_writer_.wait_until(lock, deadline) == std::cv_status::timeout) break;
    }
    queued_bytes_ -= group_bytes;
    lock.unlock();
    wake_submitters_.notify_all();

    std::vector<const WriteBatch*> batches;
    batches.reserve(group.size());
    for (const Pending& pending : group)
      batches.push_back(&pending.batch);
    const Result<std::uint64_t> committed = store_.Apply(batches);
    if (committed.ok())
      for (Pending& pending : group)
        if (pending.on_commit) pending.on_commit();

    lock.lock();
    if (!committed.ok()) {
      failure_ = committed.status();
      queue_.clear();
      queued_bytes_ = 0;
    } else {
      committed_ += group.size();
      ++transactions_;
    }
    wake_submitters_.notify_all();
    if (!failure_.ok() && stopping_) return;
  }
}

}  // namespace asbuilt
