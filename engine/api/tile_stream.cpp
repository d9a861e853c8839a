#include "engine/api/tile_stream.hpp"

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <string>

#include "engine/api/call_support.hpp"
#include "engine/tiles/scan_reader.hpp"
#include "engine/tiles/tile_decode.hpp"
#include "index/tile_grid.hpp"
#include "storage/tile_key.hpp"

// GCC 12 reports false maybe-uninitialized warnings when kj's Maybe moves a value holding a
// std::string (as GCC bug 105651 for -Wrestrict).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

namespace asbuilt::api {
namespace {

using kj::Exception;

struct TileItem {
  TileKey key;
  std::vector<std::uint8_t> raw;
  std::optional<PointTile> points;
  std::optional<LayerTile> values;
};

struct TileChunk {
  std::vector<TileItem> tiles;
  std::uint64_t bytes = 0;
};

// Chunks from the worker that reads a stream's tiles to the event loop that sends them; at most
// two wait, so a slow receiver stops the reader instead of filling memory.
class TileChannel {
 public:
  explicit TileChannel(std::atomic<std::uint64_t>& buffered) : buffered_(buffered) {}
  ~TileChannel() { Release(); }

  // Worker: false when the receiving side is gone (the call was cancelled).
  bool Push(TileChunk chunk) {
    std::unique_lock lock(mutex_);
    space_.wait(lock, [&] { return cancelled_ || queue_.size() < kQueued; });
    if (cancelled_) return false;
    buffered_.fetch_add(chunk.bytes);
    queue_.push_back(std::move(chunk));
    WakeLocked();
    return true;
  }
  // Worker: the stream's end (after the last Push).
  void Finish(Answer<StreamOutcome> outcome) {
    std::lock_guard lock(mutex_);
    outcome_.emplace(std::move(outcome));
    WakeLocked();
  }

  enum class Next { kChunk, kDone, kWait };
  // Event loop: the next chunk, or the outcome once the worker finished and the queue is empty,
  // or a promise that resolves when either may have arrived.
  Next Take(TileChunk& chunk, std::optional<Answer<StreamOutcome>>& outcome,
            kj::Promise<void>& arrived) {
    std::lock_guard lock(mutex_);
    if (!queue_.empty()) {
      chunk = std::move(queue_.front());
      queue_.pop_front();
      space_.notify_one();
      return Next::kChunk;
    }
    if (outcome_) {
      outcome.emplace(std::move(*outcome_));
      outcome_.reset();
      return Next::kDone;
    }
    auto paf = kj::newPromiseAndCrossThreadFulfiller<void>();
    wake_ = kj::mv(paf.fulfiller);
    arrived = kj::mv(paf.promise);
    return Next::kWait;
  }
  // Event loop: the chunk left the server's hands (its bytes are in a message now).
  void Sent(const TileChunk& chunk) { buffered_.fetch_sub(chunk.bytes); }
  // Event loop: the call is gone; the worker stops at its next Push.
  void Cancel() {
    std::lock_guard lock(mutex_);
    cancelled_ = true;
    wake_ = nullptr;
    space_.notify_all();
  }

 private:
  static constexpr std::size_t kQueued = 2;
  void WakeLocked() {
    if (wake_) {
      wake_->fulfill();
      wake_ = nullptr;
    }
  }
  void Release() {
    for (const TileChunk& chunk : queue_)
      buffered_.fetch_sub(chunk.bytes);
    queue_.clear();
  }

  std::atomic<std::uint64_t>& buffered_;
  std::mutex mutex_;
  std::condition_variable space_;
  std::deque<TileChunk> queue_;
  std::optional<Answer<StreamOutcome>> outcome_;
  kj::Own<kj::CrossThreadPromiseFulfiller<void>> wake_;
  bool cancelled_ = false;
};

// Worker: reads the stream's tiles from one snapshot (held until the last chunk is queued, so
// the whole stream is one consistent archive) and queues them in chunks.
Answer<StreamOutcome> ProduceTiles(const ServerCore& core, const TilesQuery& query,
                                   TileChannel& channel) {
  // The store holding the scan (the base, or a shard of an unmerged --cluster job); the stream
  // is one snapshot of it.
  ASBUILT_ASSIGN_OR_RETURN(const FederatedArchive::Located found,
                           core.archive.FindScan(query.scan));
  ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, found.store->Snapshot());
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<ScanInfo> scans, ReadScans(snapshot));
  ASBUILT_ASSIGN_OR_RETURN(const ScanInfo scan, FindScan(scans, std::to_string(found.scan.id)));
  ASBUILT_ASSIGN_OR_RETURN(
      const TileGrid grid,
      TileGrid::Create(scan.columns, scan.rows, scan.tile_size, scan.azimuth_wraps));
  const ScanReader reader(snapshot, scan, grid, {.recent = 0});
  ASBUILT_ASSIGN_OR_RETURN(const std::optional<LayerInfo> layer, reader.FindLayer(query.layer));
  if (!layer) {
    ASBUILT_ASSIGN_OR_RETURN(const std::vector<LayerInfo> layers, ReadLayers(snapshot));
    std::string names;
    for (const LayerInfo& l : layers)
      names += (names.empty() ? "" : ", ") + l.name;
    return Status::NotFound("no layer '" + query.layer + "'; layers: " + names);
  }
  if (!query.raw && layer->kind == LayerKind::kMesh)
    return Status::Unsupported("layer '" + layer->name +
                               "' holds mesh tiles, which are offered raw only (or as mesh())");
  const std::uint16_t row_end = std::min(query.row_end, grid.tile_rows());
  const std::uint16_t col_end = std::min(query.col_end, grid.tile_cols());
  const ServerLimits& limits = core.options.limits;
  StreamOutcome outcome{snapshot.txn_id(), scan.id, layer->id, 0, 0};
  TileChunk chunk;
  for (std::uint16_t row = query.row_begin; row < row_end; ++row) {
    for (std::uint16_t col = query.col_begin; col < col_end; ++col) {
      const TileKey key{scan.id, layer->id, row, col};
      ASBUILT_ASSIGN_OR_RETURN(const auto blob, reader.Blob(layer->id, {row, col}));
      if (!blob) continue;
      TileItem item{key, {}, {}, {}};
      std::uint64_t payload = 0, bytes = 0;
      if (query.raw) {
        item.raw.assign(blob->begin(), blob->end());
        payload = item.raw.size();
        bytes = payload + 64;
      } else if (layer->kind == LayerKind::kPoints) {
        ASBUILT_ASSIGN_OR_RETURN(PointTile tile, DecodePointsAt(*blob, key, grid));
        payload = ColumnBytes(tile);
        bytes = WireBytes(tile);
        item.points = std::move(tile);
      } else {
        ASBUILT_ASSIGN_OR_RETURN(LayerTile tile, DecodeValuesAt(*blob, key, grid));
        payload = ColumnBytes(tile);
        bytes = WireBytes(tile);
        item.values = std::move(tile);
      }
      if (bytes > limits.max_result_bytes)
        return Answer<StreamOutcome>::TooLarge(DescribeTileKey(key) + " is " + MiB(bytes) +
                                               ", over the server's per-call limit of " +
                                               MiB(limits.max_result_bytes));
      ++outcome.tiles;
      outcome.bytes += payload;
      chunk.bytes += bytes;
      chunk.tiles.push_back(std::move(item));
      if (chunk.bytes >= limits.stream_chunk_bytes) {
        if (!channel.Push(std::move(chunk))) return Status::Cancelled("the stream was cancelled");
        chunk = {};
      }
    }
  }
  if (!chunk.tiles.empty() && !channel.Push(std::move(chunk)))
    return Status::Cancelled("the stream was cancelled");
  return outcome;
}

// Event loop: sends a stream's chunks to the client's TileSink as they come, each `put` waiting
// for the flow-control window, with the stall timeout.
class TileStream {
 public:
  TileStream(ServerCore& core, kj::Timer& timer, wire::TileSink::Client sink,
             std::shared_ptr<TileChannel> channel)
      : core_(core), timer_(timer), sink_(kj::mv(sink)), channel_(std::move(channel)) {}
  ~TileStream() { channel_->Cancel(); }
  TileStream(const TileStream&) = delete;
  TileStream& operator=(const TileStream&) = delete;

  kj::Promise<StreamOutcome> Pump() {
    TileChunk chunk;
    std::optional<Answer<StreamOutcome>> outcome;
    kj::Promise<void> arrived = nullptr;
    switch (channel_->Take(chunk, outcome, arrived)) {
      case TileChannel::Next::kChunk: {
        auto request = sink_.putRequest(capnp::MessageSize{chunk.bytes / 8 + 64, 0});
        auto tiles = request.initTiles(static_cast<unsigned>(chunk.tiles.size()));
        for (unsigned i = 0; i < chunk.tiles.size(); ++i) {
          TileItem& item = chunk.tiles[i];
          auto key = tiles[i].initKey();
          key.setScan(item.key.scan);
          key.setLayer(item.key.layer);
          key.setRow(item.key.tile_row);
          key.setCol(item.key.tile_col);
          if (item.points)
            FillPointTile(*item.points, tiles[i].initPoints());
          else if (item.values)
            FillLayerTile(*item.values, tiles[i].initValues());
          else
            tiles[i].setRaw(capnp::Data::Reader(item.raw.data(), item.raw.size()));
        }
        channel_->Sent(chunk);
        chunk = {};
        return Stalled(request.send()).then([this] { return Pump(); });
      }
      case TileChannel::Next::kDone: {
        const StreamOutcome done = outcome->Take();
        return Stalled(sink_.doneRequest().send().ignoreResult()).then([done] { return done; });
      }
      case TileChannel::Next::kWait:
        break;
    }
    return arrived.then([this] { return Pump(); });
  }

 private:
  kj::Promise<void> Stalled(kj::Promise<void> sent) {
    const std::uint32_t seconds = core_.options.limits.stream_stall_seconds;
    return sent.exclusiveJoin(
        timer_.afterDelay(seconds * kj::SECONDS).then([seconds]() -> kj::Promise<void> {
          Fail(Exception::Type::FAILED, "cancelled",
               "the receiver took nothing for " + std::to_string(seconds) +
                   " s; the stream is ended");
        }));
  }

  ServerCore& core_;
  kj::Timer& timer_;
  wire::TileSink::Client sink_;
  std::shared_ptr<TileChannel> channel_;
};

}  // namespace

kj::Promise<StreamOutcome> StreamTiles(ServerCore& core, kj::Timer& timer, TilesQuery query,
                                       wire::TileSink::Client sink) {
  auto channel = std::make_shared<TileChannel>(core.counters.buffered_bytes);
  auto stream = kj::heap<TileStream>(core, timer, kj::mv(sink), channel);
  const ServerCore& reader = core;
  core.pool.Submit([&reader, query = std::move(query), channel](bool dropped) {
    if (dropped) {
      channel->Finish(Status::Cancelled("the server is stopping"));
      return;
    }
    channel->Finish(ProduceTiles(reader, query, *channel));
  });
  auto pumped = stream->Pump();
  return pumped.attach(kj::mv(stream));
}

}  // namespace asbuilt::api
