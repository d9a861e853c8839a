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
                      auto item = std::make_shared<Item>();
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
                          item->chunk.bytes.shrink_to_fit();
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
                        }));
  });
  return failure;
}

}  // namespace asbuilt
