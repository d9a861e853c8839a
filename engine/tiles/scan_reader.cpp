#include "engine/tiles/scan_reader.hpp"

#include <algorithm>
#include <cassert>
#include <string>

#include "engine/tiles/halo_tiles.hpp"
#include "engine/tiles/tile_decode.hpp"
#include "storage/tile_key.hpp"

namespace asbuilt {

struct ScanReader::Owned {
  ReadSnapshot snapshot;
  ScanInfo scan;
  TileGrid grid;
};

Result<std::unique_ptr<ScanReader>> ScanReader::Open(const TileStore& store, const ScanInfo& scan,
                                                     Options options) {
  ASBUILT_ASSIGN_OR_RETURN(
      const TileGrid grid,
      TileGrid::Create(scan.columns, scan.rows, scan.tile_size, scan.azimuth_wraps));
  ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store.Snapshot());
  auto owned = std::make_unique<Owned>(Owned{std::move(snapshot), scan, grid});
  return std::unique_ptr<ScanReader>(new ScanReader(std::move(owned), options));
}

ScanReader::ScanReader(std::unique_ptr<Owned> owned, Options options)
    : ScanReader(owned->snapshot, owned->scan, owned->grid, options) {
  owned_ = std::move(owned);
}

ScanReader::ScanReader(const ReadSnapshot& snapshot, const ScanInfo& scan, const TileGrid& grid,
                       Options options)
    : snapshot_(&snapshot), scan_(&scan), grid_(&grid), recent_size_(options.recent) {
  if (options.shared_cache) {
    cache_ = options.shared_cache;
  } else if (options.cache_bytes > 0) {
    own_cache_ = std::make_unique<TileCache>(options.cache_bytes);
    cache_ = own_cache_.get();
  }
}

ScanReader::~ScanReader() = default;

Result<std::optional<LayerInfo>> ScanReader::FindLayer(std::string_view name) const {
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<LayerInfo> layers, ReadLayers(*snapshot_));
  for (const LayerInfo& layer : layers)
    if (layer.name == name) return std::optional<LayerInfo>(layer);
  return std::optional<LayerInfo>();
}

Result<LayerInfo> ScanReader::RequireLayer(std::string_view name, LayerKind kind,
                                           std::string_view missing_hint) const {
  ASBUILT_ASSIGN_OR_RETURN(const std::optional<LayerInfo> layer, FindLayer(name));
  if (!layer)
    return Status::NotFound("layer '" + std::string(name) + "' does not exist in this archive" +
                            (missing_hint.empty() ? "" : " (" + std::string(missing_hint) + ")"));
  if (layer->kind != kind)
    return Status::InvalidArgument("layer '" + std::string(name) + "' is a " +
                                   std::string(LayerKindName(layer->kind)) + " layer, not a " +
                                   std::string(LayerKindName(kind)) + " layer");
  return *layer;
}

Result<std::vector<bool>> ScanReader::PresentTiles(std::uint16_t layer) const {
  std::vector<bool> present(grid_->tile_count(), false);
  ASBUILT_RETURN_IF_ERROR(
      snapshot_->ForEach(Db::kTiles, LayerKeyPrefix(scan_->id, layer), [&](auto key_bytes, auto) {
        ASBUILT_ASSIGN_OR_RETURN(const TileKey key, DecodeTileKey(key_bytes));
        if (key.tile_row < grid_->tile_rows() && key.tile_col < grid_->tile_cols())
          present[std::size_t{key.tile_row} * grid_->tile_cols() + key.tile_col] = true;
        return Status::Ok();
      }));
  return present;
}

Result<std::optional<std::span<const std::uint8_t>>> ScanReader::Blob(std::uint16_t layer,
                                                                      TileCoord tile) const {
  return snapshot_->Get(Db::kTiles, EncodeTileKey({scan_->id, layer, tile.row, tile.col}));
}

Result<std::optional<PointTile>> ScanReader::ReadPoints(TileCoord tile) const {
  ASBUILT_ASSIGN_OR_RETURN(const auto blob, Blob(kPointsLayer, tile));
  if (!blob) return std::optional<PointTile>();  // a tile without returns is not stored
  ASBUILT_ASSIGN_OR_RETURN(
      PointTile points,
      DecodePointsAt(*blob, {scan_->id, kPointsLayer, tile.row, tile.col}, *grid_));
  return std::optional<PointTile>(std::move(points));
}

Result<LayerTile> ScanReader::ReadValues(const LayerInfo& layer, TileCoord tile,
                                         std::uint32_t points,
                                         std::string_view missing_hint) const {
  const TileKey key{scan_->id, layer.id, tile.row, tile.col};
  ASBUILT_ASSIGN_OR_RETURN(const auto blob, Blob(layer.id, tile));
  if (!blob)
    return Status::NotFound("layer '" + layer.name + "' has no " + DescribeTileKey(key) +
                            (missing_hint.empty() ? "" : " (" + std::string(missing_hint) + ")"));
  return DecodeValuesAt(*blob, key, *grid_, points);
}

Result<TileHandle> ScanReader::Cached(TileForm form, std::uint16_t layer, TileCoord tile,
                                      const Build& build) {
  assert(form < kTileForms);
  const std::uint32_t index = std::uint32_t{tile.row} * grid_->tile_cols() + tile.col;
  const std::uint64_t slot = (std::uint64_t{layer} << 32) | index;
  Recent* recent = nullptr;
  if (recent_size_ > 0) {
    std::vector<Recent>& front = recent_[form];
    if (front.empty()) front.resize(recent_size_);
    recent = &front[index % recent_size_];
    if (recent->slot == slot) return recent->tile;
  }
  const TileKey key{scan_->id, layer, tile.row, tile.col};
  TileHandle handle = cache_ ? cache_->Find(key, form) : nullptr;
  if (!handle && !absent_[form].count(slot)) {
    ASBUILT_ASSIGN_OR_RETURN(handle, build());
    if (handle) {
      ++decoded_[form];
      touched_.insert(index);
      if (cache_) cache_->Insert(key, handle, snapshot_->txn_id(), form);
    } else {
      absent_[form].insert(slot);
    }
  }
  if (recent) *recent = {slot, handle};
  return handle;
}

Result<std::shared_ptr<const DecodedPoints>> ScanReader::Points(TileCoord tile) {
  ASBUILT_ASSIGN_OR_RETURN(
      const TileHandle handle, Cached(kPointsForm, kPointsLayer, tile, [&]() -> Result<TileHandle> {
        ASBUILT_ASSIGN_OR_RETURN(std::optional<PointTile> points, ReadPoints(tile));
        if (!points) return TileHandle();
        return TileHandle(std::make_shared<const DecodedPoints>(std::move(*points)));
      }));
  return std::static_pointer_cast<const DecodedPoints>(handle);
}

Status ScanReader::Halo(TileCoord tile, int halo, std::vector<TileCoord>& coords,
                        std::vector<std::shared_ptr<const DecodedPoints>>& tiles) {
  coords = HaloTiles(*grid_, tile, halo);
  tiles.assign(coords.size(), nullptr);
  for (std::size_t i = 0; i < coords.size(); ++i) {
    ASBUILT_ASSIGN_OR_RETURN(tiles[i], Points(coords[i]));
  }
  return Status::Ok();
}

Result<TileHandle> ScanReader::Derived(TileForm form, std::uint16_t layer, TileCoord tile,
                                       const Build& build) {
  assert(form >= kFirstDerivedForm);
  return Cached(form, layer, tile, build);
}

CacheCounters ScanReader::cache_counters() const {
  return cache_ ? cache_->counters() : CacheCounters{};
}

std::vector<TileCoord> ScanReader::TouchedTiles() const {
  std::vector<std::uint32_t> indices(touched_.begin(), touched_.end());
  std::sort(indices.begin(), indices.end());
  std::vector<TileCoord> tiles;
  tiles.reserve(indices.size());
  for (std::uint32_t index : indices)
    tiles.push_back({static_cast<std::uint16_t>(index / grid_->tile_cols()),
                     static_cast<std::uint16_t>(index % grid_->tile_cols())});
  return tiles;
}

}  // namespace asbuilt
