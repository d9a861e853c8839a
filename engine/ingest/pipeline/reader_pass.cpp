#include "engine/ingest/pipeline/reader_pass.hpp"

#include <oneapi/tbb/parallel_pipeline.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <memory>
#include <mutex>

#include "engine/run/first_error.hpp"

namespace asbuilt {
namespace {

// A chunk on its way through the pipeline, with what became of it. Its raw bytes are held from
// reading to decoding and then freed (as many chunks as the reader runs ahead, each a fresh
// buffer, as a stream's text always was); its batch is held from decoding to placing and then
// goes back to a pool, so decoded arrays are allocated about once per thread. Items waiting for
// their bands to be cut and committed hold those bands only.
struct Item {
  std::unique_ptr<RawChunk> chunk;
  std::unique_ptr<PointBatch> batch;
  std::vector<BandUnit> closed;
  Status status;
};

// Buffers handed out and taken back from any thread. It keeps as many as the pass has threads; a
// buffer given back beyond them (after a burst) is freed, so a burst does not stay in memory for
// the rest of the pass.
template <typename T>
class Pool {
 public:
  explicit Pool(std::size_t keep) : keep_(keep) {}
  std::unique_ptr<T> Take() {
    std::lock_guard lock(mutex_);
    if (free_.empty()) return std::make_unique<T>();
    auto buffer = std::move(free_.back());
    free_.pop_back();
    return buffer;
  }
  void GiveBack(std::unique_ptr<T> buffer) {
    if (!buffer) return;
    std::lock_guard lock(mutex_);
    if (free_.size() < keep_) free_.push_back(std::move(buffer));
  }

 private:
  const std::size_t keep_;
  std::mutex mutex_;
  std::vector<std::unique_ptr<T>> free_;
};

// The plumbing of one pass: the stages of the TBB pipeline around those of `stages`.
class Pass {
 public:
  Pass(PointReader& reader, const PassOptions& options, PassStages& stages)
      : reader_(reader),
        options_(options),
        stages_(stages),
        batches_(std::max(1u, options.threads)) {}

  Status Run() {
    const unsigned threads = std::max(1u, options_.threads);
    using Ptr = std::shared_ptr<Item>;
    tbb::task_arena arena(static_cast<int>(threads));
    arena.execute([&] {
      tbb::parallel_pipeline(
          2 * std::size_t{threads} + 2,
          tbb::make_filter<void, Ptr>(tbb::filter_mode::serial_in_order, [&](tbb::flow_control& c) {
            return Read(c);
          }) & tbb::make_filter<Ptr, Ptr>(tbb::filter_mode::parallel, [&](Ptr item) {
            return Decode(std::move(item));
          }) & tbb::make_filter<Ptr, Ptr>(tbb::filter_mode::serial_in_order, [&](Ptr item) {
            return Place(std::move(item));
          }) & tbb::make_filter<Ptr, Ptr>(tbb::filter_mode::parallel, [&](Ptr item) {
            return Finish(std::move(item));
          }) & tbb::make_filter<Ptr, void>(tbb::filter_mode::serial_in_order, [&](Ptr item) {
            Commit(std::move(item));
          }));
    });
    return error_.status();
  }

 private:
  std::shared_ptr<Item> Read(tbb::flow_control& control) {
    if (finished_ || error_.failed() || CancelRequested(options_.cancel)) {
      control.stop();
      return nullptr;
    }
    auto item = std::make_shared<Item>();
    item->chunk = std::make_unique<RawChunk>();
    auto more = reader_.ReadChunk(*item->chunk, options_.chunk_bytes);
    if (!more.ok()) {
      // Travels down like data so that an earlier chunk's parse error is reported first.
      finished_ = true;
      item->status = more.status();
      return item;
    }
    if (!*more) {
      control.stop();
      return nullptr;
    }
    return item;
  }

  std::shared_ptr<Item> Decode(std::shared_ptr<Item> item) {
    if (!item->status.ok() || error_.failed()) return item;
    const RawChunk& chunk = *item->chunk;
    item->batch = batches_.Take();
    PointBatch& batch = *item->batch;
    item->status = reader_.ParseChunk(chunk, batch);
    batch.first_index = chunk.first_index;
    batch.end_offset = chunk.end_offset;
    batch.first_line = chunk.first_line;
    batch.end_line = chunk.end_line;
    item->chunk.reset();
    if (item->status.ok()) item->status = stages_.Decode(batch);
    return item;
  }

  std::shared_ptr<Item> Place(std::shared_ptr<Item> item) {
    if (error_.failed()) return item;
    if (item->status.ok()) item->status = stages_.Place(*item->batch, item->closed);
    if (!item->status.ok()) error_.Set(item->status);
    batches_.GiveBack(std::move(item->batch));
    return item;
  }

  std::shared_ptr<Item> Finish(std::shared_ptr<Item> item) {
    if (error_.failed()) return item;
    for (BandUnit& unit : item->closed)
      if (unit.status.ok()) unit.status = stages_.Finish(unit);
    return item;
  }

  void Commit(std::shared_ptr<Item> item) {
    for (BandUnit& unit : item->closed) {
      if (error_.failed()) break;
      const Status status = unit.status.ok() ? stages_.Commit(unit) : unit.status;
      if (!status.ok()) error_.Set(status);
    }
  }

  PointReader& reader_;
  const PassOptions& options_;
  PassStages& stages_;
  FirstError error_;
  bool finished_ = false;  // read stage only
  Pool<PointBatch> batches_;
};

// ForEachBatch's stages: two callbacks, no bands.
class CallbackStages final : public PassStages {
 public:
  CallbackStages(const std::function<Status(PointBatch&)>& parallel,
                 const std::function<Status(PointBatch&)>& serial)
      : parallel_(parallel), serial_(serial) {}
  Status Decode(PointBatch& batch) override { return parallel_ ? parallel_(batch) : Status::Ok(); }
  Status Place(PointBatch& batch, std::vector<BandUnit>& /*closed*/) override {
    return serial_ ? serial_(batch) : Status::Ok();
  }

 private:
  const std::function<Status(PointBatch&)>& parallel_;
  const std::function<Status(PointBatch&)>& serial_;
};

}  // namespace

PassOptions PassOptions::ForBudget(unsigned threads, std::uint64_t memory_bytes,
                                   const std::atomic<bool>* cancel) {
  PassOptions options;
  options.threads = threads;
  options.chunk_bytes = std::clamp<std::uint64_t>(memory_bytes / 64, 256u << 10, 8u << 20);
  options.cancel = cancel;
  return options;
}

Status RunPass(PointReader& reader, const PassOptions& options, PassStages& stages) {
  return Pass(reader, options, stages).Run();
}

Status ForEachBatch(PointReader& reader, const PassOptions& options,
                    const std::function<Status(PointBatch&)>& parallel,
                    const std::function<Status(PointBatch&)>& serial) {
  CallbackStages stages(parallel, serial);
  return RunPass(reader, options, stages);
}

}  // namespace asbuilt
