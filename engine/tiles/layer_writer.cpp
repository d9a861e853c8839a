#include "engine/tiles/layer_writer.hpp"

#include <algorithm>
#include <cassert>
#include <map>
#include <set>

#include "engine/tiles/well_known_layers.hpp"
#include "storage/tile_key.hpp"

namespace asbuilt {
namespace {

// Finished tiles handed to the writer at once, and how closely they must follow each other.
constexpr std::uint64_t kTilesPerSubmit = 16;
constexpr std::uint64_t kBytesPerSubmit = 1u << 20;
constexpr std::chrono::microseconds kQuickArrival{2000};

WriterOptions WriterOptionsFor(std::uint64_t memory_bytes) {
  WriterOptions options;
  options.queue_bytes = std::clamp<std::uint64_t>(memory_bytes / 8, 1u << 20, 64u << 20);
  options.max_txn_bytes = std::min<std::uint64_t>(32u << 20, options.queue_bytes);
  return options;
}

Status CheckJobs(const std::vector<LayerJob>& jobs) {
  std::set<std::string> names;
  for (const LayerJob& job : jobs) {
    if (job.layer.empty() || job.layer == layers::kPoints || !names.insert(job.layer).second)
      return Status::InvalidArgument(job.producer + " writes layer '" + job.layer +
                                     "', which is empty, the points layer or written twice");
    if (job.kind != LayerKind::kValues && job.kind != LayerKind::kMesh)
      return Status::InvalidArgument(job.producer + " writes a " +
                                     std::string(LayerKindName(job.kind)) + " layer");
  }
  return Status::Ok();
}

}  // namespace

LayerWriter::LayerWriter(TileStore& store, const ScanInfo& scan, std::vector<LayerJob> jobs,
                         LayerWriterOptions options)
    : store_(store), scan_(scan), jobs_(std::move(jobs)), options_(std::move(options)) {}

LayerWriter::~LayerWriter() = default;

Result<std::unique_ptr<LayerWriter>> LayerWriter::Begin(TileStore& store, const ScanInfo& scan,
                                                        std::vector<LayerJob> jobs,
                                                        LayerWriterOptions options) {
  ASBUILT_RETURN_IF_ERROR(CheckJobs(jobs));
  std::unique_ptr<LayerWriter> writer(
      new LayerWriter(store, scan, std::move(jobs), std::move(options)));
  ASBUILT_RETURN_IF_ERROR(writer->Prepare());
  writer->writer_ =
      std::make_unique<TileWriter>(store, WriterOptionsFor(writer->options_.memory_bytes));
  return writer;
}

// Step 1 of the protocol (see the header).
Status LayerWriter::Prepare() {
  WriteBatch head;              // new catalogue entries and the deletion of records that start over
  std::vector<bool> to_delete;  // per output: tiles of an earlier job to delete
  {
    ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store_.Snapshot());
    ASBUILT_ASSIGN_OR_RETURN(const std::vector<LayerInfo> catalogue, ReadLayers(snapshot));
    std::map<std::string, LayerInfo> by_name;
    std::uint16_t next_id = kFirstCustomLayer;
    for (const LayerInfo& layer : catalogue) {
      by_name[layer.name] = layer;
      if (layer.id >= next_id) next_id = static_cast<std::uint16_t>(layer.id + 1);
    }
    for (const LayerJob& job : jobs_) {
      Output output;
      if (const auto found = by_name.find(job.layer); found != by_name.end()) {
        if (found->second.kind != job.kind)
          return Status::InvalidArgument("layer '" + job.layer + "' exists and is not a " +
                                         std::string(LayerKindName(job.kind)) + " layer");
        output.layer = found->second;
      } else {
        if (next_id == 0xffff) return Status::Unsupported("the layer catalogue is full");
        output.layer = {next_id++, job.layer, job.kind};
        PutLayer(head, output.layer);
      }
      LayerJobRecord record{job.producer,    job.parameters,     job.layer,
                            scan_.tile_size, scan_.stats.points, false};
      const std::string key = LayerJobKey(scan_.id, output.layer.id);
      ASBUILT_ASSIGN_OR_RETURN(const auto stored, snapshot.Get(Db::kLedger, key));
      std::optional<LayerJobRecord> previous;
      // An unreadable record cannot vouch for the tiles: the job starts over.
      if (stored)
        if (auto decoded = DecodeLayerJobRecord(*stored); decoded.ok()) previous = *decoded;
      output.had_previous = stored.has_value();
      output.started_over =
          options_.resume == LayerResume::kStartOver || !previous || !previous->SameJob(record);
      if (output.started_over) {
        if (stored) head.Delete(Db::kLedger, key);
      } else {
        record.complete = output.complete = previous->complete;
      }
      outputs_.push_back(output);
      records_.push_back(std::move(record));
      // Tiles to delete before the new record may go in: an interruption between the two must
      // leave no record over another job's tiles.
      if (output.started_over) {
        bool any = false;
        ASBUILT_RETURN_IF_ERROR(
            snapshot.ForEachUntil(Db::kTiles, LayerKeyPrefix(scan_.id, output.layer.id), {},
                                  [&](auto, auto) -> Result<ReadSnapshot::Walk> {
                                    any = true;
                                    return ReadSnapshot::Walk::kStop;
                                  }));
        to_delete.push_back(any);
      } else {
        to_delete.push_back(false);
      }
    }
  }  // the snapshot ends before writing: a map growth waits for open snapshots
  WriteBatch started;
  for (std::size_t i = 0; i < outputs_.size(); ++i)
    if (outputs_[i].started_over)
      started.Put(Db::kLedger, LayerJobKey(scan_.id, outputs_[i].layer.id),
                  EncodeLayerJobRecord(records_[i]));
  const bool deletes = std::find(to_delete.begin(), to_delete.end(), true) != to_delete.end();
  if (!deletes) {
    // Nothing to delete (a new layer, or one without tiles): one transaction does it all.
    const WriteBatch* both[] = {&head, &started};
    if (!head.empty() || !started.empty()) ASBUILT_RETURN_IF_ERROR(store_.Apply(both).status());
    return Status::Ok();
  }
  if (!head.empty()) ASBUILT_RETURN_IF_ERROR(store_.Apply(head).status());
  for (std::size_t i = 0; i < outputs_.size(); ++i) {
    if (!to_delete[i]) continue;
    ASBUILT_RETURN_IF_ERROR(
        store_.DeletePrefix(Db::kTiles, LayerKeyPrefix(scan_.id, outputs_[i].layer.id)).status());
  }
  if (!started.empty()) ASBUILT_RETURN_IF_ERROR(store_.Apply(started).status());
  return Status::Ok();
}

Result<std::vector<bool>> LayerWriter::DoneTiles() const {
  ASBUILT_ASSIGN_OR_RETURN(
      const TileGrid grid,
      TileGrid::Create(scan_.columns, scan_.rows, scan_.tile_size, scan_.azimuth_wraps));
  std::vector<bool> done(grid.tile_count(), !outputs_.empty());
  ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store_.Snapshot());
  for (const Output& output : outputs_) {
    std::vector<bool> present(grid.tile_count(), false);
    ASBUILT_RETURN_IF_ERROR(snapshot.ForEach(
        Db::kTiles, LayerKeyPrefix(scan_.id, output.layer.id), [&](auto key_bytes, auto) {
          ASBUILT_ASSIGN_OR_RETURN(const TileKey key, DecodeTileKey(key_bytes));
          if (key.tile_row < grid.tile_rows() && key.tile_col < grid.tile_cols())
            present[std::size_t{key.tile_row} * grid.tile_cols() + key.tile_col] = true;
          return Status::Ok();
        }));
    for (std::size_t i = 0; i < done.size(); ++i)
      done[i] = done[i] && present[i];
  }
  return done;
}

Status LayerWriter::Put(TileCoord tile, std::vector<std::vector<std::uint8_t>> blobs,
                        std::uint64_t points) {
  assert(blobs.size() == outputs_.size());
  for (std::size_t i = 0; i < outputs_.size(); ++i)
    pending_.Put(Db::kTiles, EncodeTileKey({scan_.id, outputs_[i].layer.id, tile.row, tile.col}),
                 std::move(blobs[i]));
  ++pending_tiles_;
  pending_points_ += points;
  const auto now = std::chrono::steady_clock::now();
  const bool quick = now - last_arrival_ < kQuickArrival;
  last_arrival_ = now;
  if (!quick || pending_tiles_ >= kTilesPerSubmit || pending_.bytes() >= kBytesPerSubmit)
    return SubmitPending();
  return Status::Ok();
}

Status LayerWriter::SubmitPending() {
  if (pending_tiles_ == 0) return Status::Ok();
  const std::uint64_t tiles = pending_tiles_, points = pending_points_;
  std::function<void()> on_commit;
  if (options_.committed) on_commit = [this, tiles, points] { options_.committed(tiles, points); };
  Status status = writer_->Submit(std::move(pending_), std::move(on_commit));
  pending_ = WriteBatch();
  pending_tiles_ = pending_points_ = 0;
  return status;
}

Status LayerWriter::Flush() {
  Status submitted = SubmitPending();
  Status flushed = writer_->Flush();
  return submitted.ok() ? flushed : submitted;
}

Status LayerWriter::Finish() {
  ASBUILT_RETURN_IF_ERROR(Flush());
  WriteBatch finish;
  for (std::size_t i = 0; i < outputs_.size(); ++i) {
    if (records_[i].complete) continue;
    records_[i].complete = outputs_[i].complete = true;
    finish.Put(Db::kLedger, LayerJobKey(scan_.id, outputs_[i].layer.id),
               EncodeLayerJobRecord(records_[i]));
  }
  if (finish.empty()) return Status::Ok();
  return store_.Apply(finish).status();
}

Result<bool> LayerComplete(const ReadSnapshot& snapshot, const ScanInfo& scan,
                           std::string_view layer, std::string_view producer) {
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<LayerInfo> catalogue, ReadLayers(snapshot));
  const auto found = std::find_if(catalogue.begin(), catalogue.end(),
                                  [&](const LayerInfo& info) { return info.name == layer; });
  if (found == catalogue.end()) return false;
  ASBUILT_ASSIGN_OR_RETURN(const auto stored,
                           snapshot.Get(Db::kLedger, LayerJobKey(scan.id, found->id)));
  if (!stored) return false;
  ASBUILT_ASSIGN_OR_RETURN(const LayerJobRecord record, DecodeLayerJobRecord(*stored));
  return record.visitor == producer && record.complete && record.points == scan.stats.points;
}

Result<bool> LayerJobsComplete(const ReadSnapshot& snapshot, const ScanInfo& scan,
                               const std::vector<LayerJob>& jobs) {
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<LayerInfo> catalogue, ReadLayers(snapshot));
  for (const LayerJob& job : jobs) {
    const auto found = std::find_if(catalogue.begin(), catalogue.end(),
                                    [&](const LayerInfo& info) { return info.name == job.layer; });
    if (found == catalogue.end() || found->kind != job.kind) return false;
    ASBUILT_ASSIGN_OR_RETURN(const auto stored,
                             snapshot.Get(Db::kLedger, LayerJobKey(scan.id, found->id)));
    if (!stored) return false;
    const auto record = DecodeLayerJobRecord(*stored);
    const LayerJobRecord wanted{job.producer,   job.parameters,    job.layer,
                                scan.tile_size, scan.stats.points, true};
    if (!record.ok() || !record->complete || !record->SameJob(wanted)) return false;
  }
  return true;
}

Status RequireCompleteLayer(const ReadSnapshot& snapshot, const std::vector<ScanInfo>& scans,
                            std::string_view layer, std::string_view producer,
                            std::string_view command) {
  std::string missing;
  std::size_t count = 0;
  for (const ScanInfo& scan : scans) {
    ASBUILT_ASSIGN_OR_RETURN(const bool complete, LayerComplete(snapshot, scan, layer, producer));
    if (complete) continue;
    if (++count <= 8)
      missing += (missing.empty() ? "" : ", ") + std::to_string(scan.id) + " (" + scan.name + ")";
  }
  if (count == 0) return Status::Ok();
  if (count > 8) missing += " and " + std::to_string(count - 8) + " more";
  return Status::NotFound(std::string(count == 1 ? "scan " : "scans ") + missing +
                          (count == 1 ? " has" : " have") + " no complete '" + std::string(layer) +
                          "' layer: run 'asbuilt " + std::string(command) + "' on " +
                          (count == 1 ? "it" : "them") + " first");
}

}  // namespace asbuilt
