#include "engine/archive/band_fold.hpp"

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <span>

#include "engine/run/archive_lock.hpp"
#include "engine/tiles/layer_job_record.hpp"
#include "engine/tiles/layer_writer.hpp"
#include "engine/tiles/scan_reader.hpp"
#include "index/tile_grid.hpp"
#include "storage/tile_key.hpp"

namespace asbuilt {
namespace {

std::string Describe(const JobBand& band) {
  return "tile rows " + std::to_string(band.row_begin) + "-" + std::to_string(band.row_end - 1) +
         " of scan " + std::to_string(band.scan) + " in " + band.directory;
}

// The complete job record of `layer` for `scan` in `store`, if it holds one.
Result<std::optional<LayerJobRecord>> CompleteRecord(const TileStore& store, std::uint32_t scan,
                                                     std::uint16_t layer) {
  ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, store.Snapshot());
  ASBUILT_ASSIGN_OR_RETURN(const auto stored, snapshot.Get(Db::kLedger, LayerJobKey(scan, layer)));
  std::optional<LayerJobRecord> record;
  if (stored)
    if (auto decoded = DecodeLayerJobRecord(*stored); decoded.ok() && decoded->complete)
      record = *decoded;
  return record;
}

// The job each planned layer records, the same in every band. A band holding no record of it
// skipped its rows because the scan's store held this job complete already (RunVisitorBand):
// that store's record stands in for it, and its tiles are the store's own.
Result<std::vector<LayerJob>> BandJobs(
    const std::vector<LayerInfo>& layers, std::span<const JobBand> bands, const TileStore& home,
    const std::map<std::string, std::unique_ptr<TileStore>>& stores) {
  std::vector<LayerJob> jobs;
  for (const LayerInfo& layer : layers) {
    std::optional<LayerJobRecord> agreed;
    for (const JobBand& band : bands) {
      const auto store = stores.find(band.directory);
      if (store == stores.end())
        return Status::NotFound(Describe(band) + " was never started: run the job again");
      ASBUILT_ASSIGN_OR_RETURN(auto record, CompleteRecord(*store->second, band.scan, layer.id));
      if (!record) {
        ASBUILT_ASSIGN_OR_RETURN(record, CompleteRecord(home, band.scan, layer.id));
      }
      if (!record)
        return Status::NotFound(Describe(band) + " holds no complete '" + layer.name +
                                "' layer: run the job again to finish it");
      if (agreed && !agreed->SameJob(*record))
        return Status::BadInput(Describe(band) + " was written by another job than its scan's " +
                                "other bands ('" + record->visitor + "')");
      agreed = record;
    }
    jobs.push_back({layer.name, layer.kind, agreed->visitor, agreed->parameters});
  }
  return jobs;
}

// The bands of one scan (all of it, in row order) folded into the scan's store.
Status FoldScan(const std::vector<LayerInfo>& layers, std::span<const JobBand> bands,
                std::uint64_t memory_bytes, BandFoldReport& report) {
  const std::string& home_directory = bands.front().home;
  ASBUILT_ASSIGN_OR_RETURN(auto home, OpenArchive(home_directory, StoreOptions{}));
  ASBUILT_ASSIGN_OR_RETURN(const ArchiveLock lock,
                           ArchiveLock::Acquire(home_directory, "fold of row bands"));
  ASBUILT_RETURN_IF_ERROR(EnsureJobLayers(*home, layers));
  std::optional<ScanInfo> scan;
  {
    ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, home->Snapshot());
    ASBUILT_ASSIGN_OR_RETURN(scan, ReadScan(snapshot, bands.front().scan));
  }
  if (!scan)
    return Status::NotFound(home_directory + ": holds no scan " +
                            std::to_string(bands.front().scan));
  std::map<std::string, std::unique_ptr<TileStore>> stores;
  for (const JobBand& band : bands) {
    if (stores.count(band.directory)) continue;
    auto store = OpenArchive(band.directory, {.read_only = true});
    if (store.ok())
      stores[band.directory] = std::move(store).value();
    else if (store.status().code() != StatusCode::kNotFound)
      return store.status();  // a band never started is named where its record is looked for
  }
  ASBUILT_ASSIGN_OR_RETURN(std::vector<LayerJob> jobs, BandJobs(layers, bands, *home, stores));
  LayerWriterOptions options;
  options.memory_bytes = memory_bytes;
  ASBUILT_ASSIGN_OR_RETURN(const auto writer,
                           LayerWriter::Begin(*home, *scan, std::move(jobs), options));
  ++report.scans;
  bool complete = true;
  for (const LayerWriter::Output& output : writer->outputs())
    complete = complete && output.complete;
  if (complete) return Status::Ok();
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<bool> done, writer->DoneTiles());
  ASBUILT_ASSIGN_OR_RETURN(
      const TileGrid grid,
      TileGrid::Create(scan->columns, scan->rows, scan->tile_size, scan->azimuth_wraps));
  std::vector<bool> with_points;  // each band must hold every tile of its rows that has points
  {
    ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, home->Snapshot());
    ASBUILT_ASSIGN_OR_RETURN(with_points,
                             ScanReader(snapshot, *scan, grid, {}).PresentTiles(kPointsLayer));
  }
  for (const JobBand& band : bands) {
    ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, stores.at(band.directory)->Snapshot());
    for (std::uint32_t row = band.row_begin; row < band.row_end && row < grid.tile_rows(); ++row)
      for (std::uint32_t col = 0; col < grid.tile_cols(); ++col) {
        const std::size_t index = std::size_t{row} * grid.tile_cols() + col;
        if (done[index]) continue;
        std::vector<std::vector<std::uint8_t>> blobs;
        for (const LayerWriter::Output& output : writer->outputs()) {
          const TileKey key{scan->id, output.layer.id, static_cast<std::uint16_t>(row),
                            static_cast<std::uint16_t>(col)};
          ASBUILT_ASSIGN_OR_RETURN(const auto blob, snapshot.Get(Db::kTiles, EncodeTileKey(key)));
          if (blob) blobs.emplace_back(blob->begin(), blob->end());
        }
        if (blobs.empty() && !with_points[index]) continue;
        const std::string tile = ": tile " + std::to_string(row) + "," + std::to_string(col);
        if (blobs.empty())
          return Status::NotFound(Describe(band) + tile + " is not written: run the job again");
        if (blobs.size() != writer->outputs().size())
          return Status::Corruption(Describe(band) + tile + " lacks one of the job's layers");
        ASBUILT_RETURN_IF_ERROR(
            writer->Put({static_cast<std::uint16_t>(row), static_cast<std::uint16_t>(col)},
                        std::move(blobs), 0));
        ++report.tiles;
      }
  }
  return writer->Finish();
}

}  // namespace

Result<BandFoldReport> FoldBands(const ShardedJobPlan& plan, std::uint64_t memory_bytes) {
  BandFoldReport report;
  const std::span<const JobBand> bands(plan.bands);
  for (std::size_t begin = 0; begin < bands.size();) {
    std::size_t end = begin;
    while (end < bands.size() && bands[end].scan == bands[begin].scan)
      ++end;
    ASBUILT_RETURN_IF_ERROR(
        FoldScan(plan.layers, bands.subspan(begin, end - begin), memory_bytes, report));
    begin = end;
  }
  // Every band is in its scan's store: the band stores go, and their folder when it is empty.
  std::set<std::string> directories;
  for (const JobBand& band : plan.bands)
    directories.insert(band.directory);
  for (const std::string& directory : directories) {
    std::error_code error;
    std::filesystem::remove_all(directory, error);
    if (error) return Status::IoError(directory + ": " + error.message());
    std::error_code ignored;  // another worker's band store may still be there
    std::filesystem::remove(std::filesystem::path(directory).parent_path(), ignored);
  }
  return report;
}

}  // namespace asbuilt
