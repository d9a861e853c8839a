#include "tests/support/mixed_truth.hpp"

#include "engine/tiles/scan_reader.hpp"
#include "engine/tiles/tile_decode.hpp"
#include "engine/tiles/well_known_layers.hpp"
#include "storage/archive_meta.hpp"
#include "tools/simulator/beam_model.hpp"
#include "tools/simulator/labels_file.hpp"

namespace asbuilt::testing {
namespace {

// One scan's lattice points against its station's labels, added to `score`.
Status ScoreScan(const TileStore& store, const ScanInfo& scan, const sim::LabelsScan& truth,
                 MixedPixelScore& score) {
  if (truth.columns != scan.columns || truth.rows != scan.rows)
    return Status::BadInput("labels of " + std::to_string(truth.columns) + " x " +
                            std::to_string(truth.rows) + " for scan " + std::to_string(scan.id) +
                            " of " + std::to_string(scan.columns) + " x " +
                            std::to_string(scan.rows));
  ASBUILT_ASSIGN_OR_RETURN(const auto reader, ScanReader::Open(store, scan, {.recent = 0}));
  ASBUILT_ASSIGN_OR_RETURN(const LayerInfo layer,
                           reader->RequireLayer(layers::kMixed, LayerKind::kValues));
  const TileGrid& grid = reader->grid();
  auto label = [&](std::int64_t c, std::int64_t r) {
    if (c < 0 || r < 0 || c >= truth.columns || r >= truth.rows) return sim::kLabelNoReturn;
    return truth.labels[std::size_t(c) * truth.rows + std::size_t(r)];
  };
  for (std::uint32_t t = 0; t < grid.tile_count(); ++t) {
    const TileCoord coord{static_cast<std::uint16_t>(t / grid.tile_cols()),
                          static_cast<std::uint16_t>(t % grid.tile_cols())};
    ASBUILT_ASSIGN_OR_RETURN(const auto points, reader->ReadPoints(coord));
    if (!points) continue;
    ASBUILT_ASSIGN_OR_RETURN(
        const LayerTile tile,
        reader->ReadValues(layer, coord, static_cast<std::uint32_t>(points->size())));
    ASBUILT_ASSIGN_OR_RETURN(const auto* flags, Uint8Channel(tile, channels::kFlags, 1));
    for (std::size_t i = 0; i < points->size(); ++i) {
      if (i > 0 && points->cells[i] == points->cells[i - 1]) continue;  // its lattice point only
      const CellCoord cell = grid.CellAt(coord, points->cells[i]);
      const std::int32_t l = label(cell.column, cell.row);
      if (l == sim::kLabelNoReturn) continue;
      const bool mixed = (l & sim::kLabelMixedBit) != 0;
      const bool flagged = ((*flags)[i] & kFlagMixedPixel) != 0;
      ++score.returns;
      score.mixed += mixed;
      score.flagged += flagged;
      score.flagged_mixed += mixed && flagged;
      if (flagged && !mixed) ++score.false_by_object[l & sim::kLabelObjectMask];
      bool edge = false;
      for (const auto& [dc, dr] : {std::pair{-1, 0}, {1, 0}, {0, -1}, {0, 1}}) {
        const std::int32_t n = label(std::int64_t{cell.column} + dc, std::int64_t{cell.row} + dr);
        edge |=
            n != sim::kLabelNoReturn && (n & sim::kLabelObjectMask) != (l & sim::kLabelObjectMask);
      }
      score.edge_cells += edge;
      score.flagged_edge_cells += edge && flagged;
    }
  }
  return Status::Ok();
}

}  // namespace

Result<MixedPixelScore> ScoreMixedPixels(const std::string& archive,
                                         const std::string& labels_file) {
  ASBUILT_ASSIGN_OR_RETURN(const auto truth, sim::ReadLabelsFile(labels_file));
  ASBUILT_ASSIGN_OR_RETURN(const auto store, OpenArchive(archive, {.read_only = true}));
  ASBUILT_ASSIGN_OR_RETURN(const auto scans, ReadScans(*store));
  if (scans.size() != truth.size())
    return Status::BadInput(labels_file + ": " + std::to_string(truth.size()) +
                            " stations for the archive's " + std::to_string(scans.size()) +
                            " scans");
  MixedPixelScore score;
  for (std::size_t k = 0; k < scans.size(); ++k)
    ASBUILT_RETURN_IF_ERROR(ScoreScan(*store, scans[k], truth[k], score));
  return score;
}

}  // namespace asbuilt::testing
