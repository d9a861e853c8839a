#include "engine/tiles/value_layer_pass.hpp"

#include <memory>
#include <optional>

#include "engine/tiles/scan_reader.hpp"
#include "index/tile_grid.hpp"

namespace asbuilt {
namespace {

// The tiles of `scan` that hold points, by tile index.
Result<std::vector<bool>> PresentTiles(TileStore& store, const ScanInfo& scan) {
  ASBUILT_ASSIGN_OR_RETURN(auto reader, ScanReader::Open(store, scan, {}));
  return reader->PresentTiles(0);
}

Result<std::vector<std::uint8_t>> EncodeTile(const ScanInfo& scan, const TileGrid& grid,
                                             std::uint16_t layer, TileCoord coord,
                                             std::uint32_t count,
                                             std::vector<LayerChannel> channels) {
  LayerTile tile;
  tile.header.key = {scan.id, layer, coord.row, coord.col};
  tile.header.width = static_cast<std::uint16_t>(grid.TileWidth(coord));
  tile.header.height = static_cast<std::uint16_t>(grid.TileHeight(coord));
  tile.count = count;
  tile.channels = std::move(channels);
  return EncodeLayerTile(tile);
}

}  // namespace

Result<ValueLayerPassReport> WriteValueLayer(TileStore& store, const ScanInfo& scan,
                                             const LayerJob& job, const ValueLayerTiles& tiles,
                                             const ValueLayerPassOptions& options) {
  ASBUILT_ASSIGN_OR_RETURN(
      const TileGrid grid,
      TileGrid::Create(scan.columns, scan.rows, scan.tile_size, scan.azimuth_wraps));
  LayerWriterOptions writer_options;
  writer_options.memory_bytes = options.memory_bytes;
  ASBUILT_ASSIGN_OR_RETURN(std::unique_ptr<LayerWriter> writer,
                           LayerWriter::Begin(store, scan, {job}, writer_options));
  ValueLayerPassReport report;
  report.layer = writer->outputs()[0].layer;
  report.started_over = writer->outputs()[0].started_over;
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<bool> done, writer->DoneTiles());
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<bool> present, PresentTiles(store, scan));
  for (const bool p : present)
    report.tiles += p ? 1 : 0;
  // Ends the pass with `status` after committing what is queued (whole, valid tiles).
  const auto stop = [&](Status status) {
    if (tiles.end_row) tiles.end_row();
    const Status flushed = writer->Flush();
    return flushed.ok() ? status : Status(status.code(), status.message() + " (flush failed)");
  };
  std::uint64_t finished = 0;
  for (std::uint16_t row = 0; row < grid.tile_rows(); ++row) {
    ASBUILT_ASSIGN_OR_RETURN(auto reader, ScanReader::Open(store, scan, {}));
    if (tiles.begin_row)
      if (Status s = tiles.begin_row(row); !s.ok()) {
        reader.reset();
        return stop(s);
      }
    for (std::uint16_t col = 0; col < grid.tile_cols(); ++col) {
      const TileCoord coord{row, col};
      const std::size_t index = std::size_t{row} * grid.tile_cols() + col;
      if (index >= present.size() || !present[index]) continue;
      if (options.cancel != nullptr && options.cancel->load()) {
        reader.reset();
        return stop(Status::Cancelled(options.task + ": interrupted"));
      }
      ASBUILT_ASSIGN_OR_RETURN(const std::optional<PointTile> points, reader->ReadPoints(coord));
      if (!points) continue;
      report.points += points->size();
      const auto count = static_cast<std::uint32_t>(points->size());
      Status status;
      if (index < done.size() && done[index]) {
        ++report.tiles_resumed;
        if (tiles.resumed) {
          Result<LayerTile> stored = reader->ReadValues(report.layer, coord, count);
          status = stored.ok() ? tiles.resumed(coord, *stored) : stored.status();
        }
      } else {
        Result<std::vector<LayerChannel>> channels = tiles.compute(coord, *points);
        Result<std::vector<std::uint8_t>> blob =
            channels.ok()
                ? EncodeTile(scan, grid, report.layer.id, coord, count, std::move(*channels))
                : Result<std::vector<std::uint8_t>>(channels.status());
        if (blob.ok()) {
          std::vector<std::vector<std::uint8_t>> blobs;
          blobs.push_back(std::move(*blob));
          status = writer->Put(coord, std::move(blobs), points->size());
        } else {
          status = blob.status();
        }
      }
      if (!status.ok()) {
        reader.reset();
        return stop(status);
      }
      if (options.progress) options.progress(++finished, report.tiles);
    }
    reader.reset();
    if (tiles.end_row) tiles.end_row();
  }
  ASBUILT_RETURN_IF_ERROR(writer->Finish());
  return report;
}

}  // namespace asbuilt
