#include "engine/archive/archive_verify.hpp"

#include <map>

#include "engine/tiles/tile_decode.hpp"
#include "index/tile_grid.hpp"
#include "storage/archive_meta.hpp"
#include "storage/blob_codec.hpp"
#include "storage/layer_tile.hpp"
#include "storage/mesh_tile.hpp"
#include "storage/model_store.hpp"
#include "storage/overview_blob.hpp"
#include "storage/point_tile.hpp"
#include "storage/pose_history.hpp"

namespace asbuilt {
namespace {

// The placement problem of a decoded tile, or "" (engine/tiles/tile_decode.hpp's checks).
std::string CheckPlacement(const TileKey& stored, const TileHeader& inside, const TileGrid& grid) {
  const Status placed = CheckTilePlacement(stored, inside, grid);
  return placed.ok() ? std::string() : placed.message();
}

}  // namespace

Result<VerifyReport> VerifyArchive(const TileStore& store, ProgressReporter* progress) {
  VerifyReport report;
  ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store.Snapshot());
  if (auto settings = ReadSettings(snapshot); !settings.ok())
    report.meta_problems.push_back(settings.status().message());
  std::map<std::uint32_t, TileGrid> grids;
  if (auto scans = ReadScans(snapshot); !scans.ok()) {
    report.meta_problems.push_back(scans.status().message());
  } else {
    for (const ScanInfo& scan : *scans) {
      auto grid = TileGrid::Create(scan.columns, scan.rows, scan.tile_size, scan.azimuth_wraps);
      if (!grid.ok())
        report.meta_problems.push_back("scan " + std::to_string(scan.id) + ": " +
                                       grid.status().message());
      else
        grids.emplace(scan.id, *grid);
    }
  }
  std::map<std::uint16_t, LayerKind> layers;
  std::map<std::uint16_t, std::string> names;
  if (auto catalogue = ReadLayers(snapshot); !catalogue.ok())
    report.meta_problems.push_back(catalogue.status().message());
  else
    for (const LayerInfo& layer : *catalogue) {
      layers[layer.id] = layer.kind;
      names[layer.id] = layer.name;
    }

  // The feature model's records (storage/model_store.hpp) are archive data too.
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<std::string> model_problems,
                           CheckModelRecords(snapshot));
  report.meta_problems.insert(report.meta_problems.end(), model_problems.begin(),
                              model_problems.end());
  // So are the scans' pose history's (storage/pose_history.hpp).
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<std::string> pose_problems,
                           CheckPoseRecords(snapshot));
  report.meta_problems.insert(report.meta_problems.end(), pose_problems.begin(),
                              pose_problems.end());
  // And the scans' stored overviews (storage/overview_blob.hpp).
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<std::string> overview_problems,
                           CheckOverviewRecords(snapshot));
  report.meta_problems.insert(report.meta_problems.end(), overview_problems.begin(),
                              overview_problems.end());

  std::vector<std::uint8_t> scratch;
  ASBUILT_RETURN_IF_ERROR(snapshot.ForEach(Db::kTiles, {}, [&](auto key_bytes, auto value) {
    ++report.tiles_checked;
    if (progress) progress->Advance(1);
    auto key = DecodeTileKey(key_bytes);
    if (!key.ok()) {
      report.tile_problems.push_back(
          {TileKey{}, "undecodable key: " + key.status().message(), "a tile key"});
      return Status::Ok();
    }
    auto problem = [&](std::string text) {
      const auto name = names.find(key->layer);
      const std::string layer_name = name != names.end()
                                         ? "'" + name->second + "'"
                                         : std::to_string(key->layer) + " (not in the catalogue)";
      report.tile_problems.push_back({*key, std::move(text),
                                      "scan " + std::to_string(key->scan) + " layer " + layer_name +
                                          " tile (" + std::to_string(key->tile_row) + ", " +
                                          std::to_string(key->tile_col) + ")"});
    };
    const auto grid = grids.find(key->scan);
    const auto layer = layers.find(key->layer);
    // Tiles of a scan whose meta is not committed yet (an ingest in progress) are not damage:
    // they become visible with the scan's final commit. Only tiles of a known scan are placed.
    if (layer == layers.end()) {
      problem("layer " + std::to_string(key->layer) + " is not in the catalogue");
      return Status::Ok();
    }
    if (grid != grids.end() &&
        (key->tile_row >= grid->second.tile_rows() || key->tile_col >= grid->second.tile_cols())) {
      problem("tile lies outside the scan's " + std::to_string(grid->second.tile_rows()) + " x " +
              std::to_string(grid->second.tile_cols()) + " tiles");
      return Status::Ok();
    }
    if (layer->second == LayerKind::kPoints) {
      auto tile = DecodePointTile(value);
      if (!tile.ok()) {
        problem(tile.status().message());
        return Status::Ok();
      }
      report.points_checked += tile->size();
      if (grid != grids.end())
        if (std::string placed = CheckPlacement(*key, tile->header, grid->second); !placed.empty())
          problem(placed);
    } else if (layer->second == LayerKind::kValues || layer->second == LayerKind::kMesh) {
      // Derived layers: decode, then the header must name this tile's place in the grid.
      auto check = [&](const auto& tile) {
        if (!tile.ok()) {
          problem(tile.status().message());
        } else if (grid != grids.end()) {
          if (std::string placed = CheckPlacement(*key, tile->header, grid->second);
              !placed.empty())
            problem(placed);
        }
      };
      if (layer->second == LayerKind::kValues)
        check(DecodeLayerTile(value));
      else
        check(DecodeMeshTile(value));
    } else if (Status decoded = DecodeBlob(value, scratch); !decoded.ok()) {
      problem(decoded.message());
    }
    return Status::Ok();
  }));
  if (progress) progress->Finish();
  return report;
}

}  // namespace asbuilt
