#include "engine/ingest/point_reader.hpp"

#include <oneapi/tbb/parallel_pipeline.h>
#include <oneapi/tbb/task_arena.h>

#include <mutex>

namespace asbuilt {
namespace {

struct Item {
  RawChunk chunk;
  PointBatch batch;
  Status status;
};

}  // namespace

void PointBatch::Clear() {
  xyz.clear();
  intensity.clear();
  rgb.clear();
  valid.clear();
  grid_column.clear();
  grid_row.clear();
  first_index = end_offset = 0;
  // q and cells keep their size: the pass resizes them, and a batch of about the same size
  // then neither reallocates nor zero-fills them again.
  records.clear();
  record_offsets.clear();
}

Status ForEachBatch(PointReader& reader, const PassOptions& options,
                    const std::function<Status(PointBatch&)>& parallel,
                    const std::function<Status(PointBatch&)>& serial) {
  Status failure;
  std::mutex failure_mutex;
  auto fail = [&](const Status& status) {
    std::lock_guard lock(failure_mutex);
    if (failure.ok()) failure = status;
  };
  auto failed = [&] {
    std::lock_guard lock(failure_mutex);
    return !failure.ok();
  };
  bool finished = false;
  // Items come back to this pool after the serial stage (at most `tokens` ever exist).
  std::vector<std::shared_ptr<Item>> pool;
  std::mutex pool_mutex;
  auto take = [&] {
    std::lock_guard lock(pool_mutex);
    if (pool.empty()) return std::make_shared<Item>();
    auto item = std::move(pool.back());
    pool.pop_back();
    item->status = Status::Ok();
    return item;
  };
  auto give_back = [&](std::shared_ptr<Item> item) {
    std::lock_guard lock(pool_mutex);
    pool.push_back(std::move(item));
  };
  const std::size_t tokens = 2 * std::size_t{std::max(1u, options.threads)} + 1;
  tbb::task_arena arena(static_cast<int>(std::max(1u, options.threads)));
  arena.execute([&] {
    tbb::parallel_pipeline(
        tokens, tbb::make_filter<void, std::shared_ptr<Item>>(
                    tbb::filter_mode::serial_in_order,
                    [&](tbb::flow_control& control) -> std::shared_ptr<Item> {
                      if (finished || failed() || (options.cancel && options.cancel->load())) {
                        control.stop();
                        return nullptr;
                      }
                      auto item = take();
                      auto more = reader.ReadChunk(item->chunk, options.chunk_bytes);
                      if (!more.ok()) {
                        // Travels down like data so an earlier chunk's parse error is reported
                        // first.
                        finished = true;
                        item->status = more.status();
                        return item;
                      }
                      if (!*more) {
                        control.stop();
                        return nullptr;
                      }
                      return item;
                    }) &
                    tbb::make_filter<std::shared_ptr<Item>, std::shared_ptr<Item>>(
                        tbb::filter_mode::parallel,
                        [&](std::shared_ptr<Item> item) {
                          if (!item->status.ok() || failed()) return item;
                          item->status = reader.ParseChunk(item->chunk, item->batch);
                          item->batch.first_index = item->chunk.first_index;
                          item->batch.end_offset = item->chunk.end_offset;
                          item->chunk.bytes.clear();
                          if (item->status.ok() && parallel) item->status = parallel(item->batch);
                          return item;
                        }) &
                    tbb::make_filter<std::shared_ptr<Item>, void>(
                        tbb::filter_mode::serial_in_order, [&](std::shared_ptr<Item> item) {
                          if (failed()) return;
                          if (!item->status.ok()) {
                            fail(item->status);
                            return;
                          }
                          if (Status s = serial(item->batch); !s.ok()) fail(s);
                          give_back(std::move(item));
                        }));
  });
  return failure;
}

}  // namespace asbuilt
