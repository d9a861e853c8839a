#include "algorithms/surface_tiles.hpp"

#include <algorithm>
#include <set>

#include "storage/layer_tile.hpp"
#include "storage/point_tile.hpp"
#include "storage/tile_key.hpp"

namespace asbuilt {

std::size_t SurfaceTile::MemoryBytes() const {
  return sizeof(*this) + point_at.capacity() * sizeof(point_at[0]) +
         cells.capacity() * sizeof(cells[0]) + positions.capacity() * sizeof(positions[0]) +
         normals.capacity() * sizeof(normals[0]) + confidence.capacity() * sizeof(float) +
         flags.capacity();
}

class SurfaceTiles::Impl {
 public:
  Impl(ReadSnapshot snapshot, const ScanInfo& scan, const TileGrid& grid, std::uint16_t normals,
       std::uint64_t cache_bytes)
      : snapshot_(std::move(snapshot)),
        scan_(scan),
        grid_(grid),
        normals_layer_(normals),
        cache_(cache_bytes) {}

  Result<std::shared_ptr<const SurfaceTile>> Tile(std::uint32_t index, std::uint64_t& decoded) {
    Recent& recent = recent_[index % kRecent];
    if (recent.index == index) return recent.tile;
    const TileCoord coord{static_cast<std::uint16_t>(index / grid_.tile_cols()),
                          static_cast<std::uint16_t>(index % grid_.tile_cols())};
    const TileKey key{scan_.id, kPointsLayer, coord.row, coord.col};
    std::shared_ptr<const SurfaceTile> tile;
    if (TileHandle found = cache_.Find(key)) {
      tile = std::static_pointer_cast<const SurfaceTile>(found);
    } else if (!absent_.count(index)) {
      ASBUILT_ASSIGN_OR_RETURN(tile, Load(coord, index));
      if (tile) {
        ++decoded;
        touched_.insert(index);
        cache_.Insert(key, tile, snapshot_.txn_id());
      } else {
        absent_.insert(index);
      }
    }
    recent.index = index;
    recent.tile = tile;
    return tile;
  }

  Result<std::shared_ptr<const SurfaceTile>> Load(TileCoord coord, std::uint32_t index) {
    const TileKey key{scan_.id, kPointsLayer, coord.row, coord.col};
    ASBUILT_ASSIGN_OR_RETURN(const auto blob, snapshot_.Get(Db::kTiles, EncodeTileKey(key)));
    if (!blob) return std::shared_ptr<const SurfaceTile>();
    auto points = DecodePointTile(*blob);
    if (!points.ok()) return points.status().WithContext(DescribeTileKey(key));
    const TileKey normals_key{scan_.id, normals_layer_, coord.row, coord.col};
    ASBUILT_ASSIGN_OR_RETURN(const auto normals_blob,
                             snapshot_.Get(Db::kTiles, EncodeTileKey(normals_key)));
    if (!normals_blob)
      return Status::NotFound(DescribeTileKey(normals_key) +
                              " is missing (run 'asbuilt normals' to the end)");
    auto layer = DecodeLayerTile(*normals_blob);
    if (!layer.ok()) return layer.status().WithContext(DescribeTileKey(normals_key));
    const std::size_t n = points->size();
    const LayerChannel* normal = layer->Find("normal");
    const LayerChannel* confidence = layer->Find("confidence");
    if (layer->count != n || !normal || !confidence || normal->components != 3 ||
        confidence->components != 1 || normal->type() != ChannelType::kFloat32 ||
        confidence->type() != ChannelType::kFloat32)
      return Status::Corruption(DescribeTileKey(normals_key) +
                                " does not hold float32 normal and confidence channels for the " +
                                std::to_string(n) + " points of its tile");
    auto tile = std::make_shared<SurfaceTile>();
    tile->coord = coord;
    tile->index = index;
    tile->width = grid_.TileWidth(coord);
    tile->height = grid_.TileHeight(coord);
    tile->point_at.assign(std::size_t{tile->width} * tile->height, -1);
    tile->cells = points->cells;
    tile->positions.resize(n);
    tile->normals.resize(n);
    tile->flags = points->flags;
    tile->confidence = std::get<std::vector<float>>(confidence->values);
    const auto& nv = std::get<std::vector<float>>(normal->values);
    for (std::size_t i = 0; i < n; ++i) {
      tile->point_at[points->cells[i]] = static_cast<std::int32_t>(i);
      tile->positions[i] = points->Position(i);
      tile->normals[i] = {nv[3 * i], nv[3 * i + 1], nv[3 * i + 2]};
    }
    return std::shared_ptr<const SurfaceTile>(std::move(tile));
  }

  static constexpr std::uint32_t kRecent = 16;
  struct Recent {
    std::uint32_t index = UINT32_MAX;
    std::shared_ptr<const SurfaceTile> tile;
  };
  std::array<Recent, kRecent> recent_;
  ReadSnapshot snapshot_;
  ScanInfo scan_;
  TileGrid grid_;
  std::uint16_t normals_layer_;
  TileCache cache_;
  std::set<std::uint32_t> touched_, absent_;
};

Result<std::unique_ptr<SurfaceTiles>> SurfaceTiles::Open(const TileStore& store,
                                                         const ScanInfo& scan,
                                                         std::uint64_t cache_bytes,
                                                         const std::string& normals_layer) {
  ASBUILT_ASSIGN_OR_RETURN(
      const TileGrid grid,
      TileGrid::Create(scan.columns, scan.rows, scan.tile_size, scan.azimuth_wraps));
  ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store.Snapshot());
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<LayerInfo> layers, ReadLayers(snapshot));
  const auto found = std::find_if(layers.begin(), layers.end(), [&](const LayerInfo& info) {
    return info.name == normals_layer && info.kind == LayerKind::kValues;
  });
  if (found == layers.end())
    return Status::NotFound("the archive has no value layer '" + normals_layer +
                            "' (run 'asbuilt normals' first)");
  auto impl = std::make_unique<Impl>(std::move(snapshot), scan, grid, found->id, cache_bytes);
  return std::unique_ptr<SurfaceTiles>(new SurfaceTiles(scan, grid, std::move(impl)));
}

SurfaceTiles::SurfaceTiles(const ScanInfo& scan, const TileGrid& grid, std::unique_ptr<Impl> impl)
    : scan_(scan), grid_(grid), impl_(std::move(impl)) {}
SurfaceTiles::~SurfaceTiles() = default;

Result<std::shared_ptr<const SurfaceTile>> SurfaceTiles::Tile(std::uint32_t tile_index) {
  return impl_->Tile(tile_index, tiles_decoded_);
}

Result<std::optional<SurfacePoint>> SurfaceTiles::LatticeNeighbour(
    const SurfaceTile& tile, std::uint32_t p, int dc, int dr,
    std::shared_ptr<const SurfaceTile>& out) {
  const std::uint32_t cell = tile.cells[p];
  const std::int64_t local_col = std::int64_t{cell % tile.width} + dc;
  const std::int64_t local_row = std::int64_t{cell / tile.width} + dr;
  if (local_col >= 0 && local_row >= 0 && local_col < tile.width && local_row < tile.height) {
    // The common case: the neighbour lies in the same tile.
    const std::int32_t q = tile.point_at[local_row * tile.width + local_col];
    out.reset();
    if (q < 0) return std::optional<SurfacePoint>();
    return std::optional<SurfacePoint>(SurfacePoint{tile.index, static_cast<std::uint32_t>(q)});
  }
  const CellCoord first = grid_.FirstCell(tile.coord);
  const std::int64_t row = std::int64_t{first.row} + local_row;
  std::int64_t column = std::int64_t{first.column} + local_col;
  const std::int64_t columns = grid_.columns();
  if (row < 0 || row >= std::int64_t{grid_.rows()}) return std::optional<SurfacePoint>();
  if (column < 0 || column >= columns) {
    if (!grid_.azimuth_wraps()) return std::optional<SurfacePoint>();
    column = ((column % columns) + columns) % columns;
  }
  const CellCoord target{static_cast<std::uint32_t>(column), static_cast<std::uint32_t>(row)};
  const TileCoord t = grid_.TileOf(target);
  const std::uint32_t index = std::uint32_t{t.row} * grid_.tile_cols() + t.col;
  ASBUILT_ASSIGN_OR_RETURN(out, Tile(index));
  if (!out) return std::optional<SurfacePoint>();
  const std::int32_t q = out->point_at[grid_.CellIndexInTile(target)];
  if (q < 0) return std::optional<SurfacePoint>();
  return std::optional<SurfacePoint>(SurfacePoint{index, static_cast<std::uint32_t>(q)});
}

std::vector<std::uint32_t> SurfaceTiles::TouchedTiles() const {
  return {impl_->touched_.begin(), impl_->touched_.end()};
}

}  // namespace asbuilt
