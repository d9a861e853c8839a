#include "algorithms/surface_tiles.hpp"

#include <algorithm>
#include <set>

#include "engine/tiles/scan_reader.hpp"
#include "engine/tiles/tile_decode.hpp"
#include "engine/tiles/well_known_layers.hpp"
#include "storage/layer_tile.hpp"
#include "storage/point_tile.hpp"

namespace asbuilt {

std::size_t SurfaceTile::MemoryBytes() const {
  return sizeof(*this) + point_at.capacity() * sizeof(point_at[0]) +
         cells.capacity() * sizeof(cells[0]) + positions.capacity() * sizeof(positions[0]) +
         normals.capacity() * sizeof(normals[0]) + confidence.capacity() * sizeof(float) +
         flags.capacity();
}

class SurfaceTiles::Impl {
 public:
  Impl(const TileStore& store, std::unique_ptr<ScanReader> reader, LayerInfo normals)
      : store_(store), reader_(std::move(reader)), normals_(std::move(normals)) {}

  Result<std::shared_ptr<const SurfaceTile>> Tile(std::uint32_t index) {
    const TileGrid& grid = reader_->grid();
    const TileCoord coord{static_cast<std::uint16_t>(index / grid.tile_cols()),
                          static_cast<std::uint16_t>(index % grid.tile_cols())};
    ASBUILT_ASSIGN_OR_RETURN(
        const TileHandle handle,
        reader_->Derived(kSurfaceForm, kPointsLayer, coord, [&] { return Load(coord, index); }));
    return std::static_pointer_cast<const SurfaceTile>(handle);
  }

  // The points and their normals, decoded into one flat tile (nullptr without points).
  Result<TileHandle> Load(TileCoord coord, std::uint32_t index) {
    ASBUILT_ASSIGN_OR_RETURN(const std::optional<PointTile> points, reader_->ReadPoints(coord));
    if (!points) return TileHandle();
    const std::size_t n = points->size();
    ASBUILT_ASSIGN_OR_RETURN(const LayerTile layer,
                             reader_->ReadValues(normals_, coord, static_cast<std::uint32_t>(n),
                                                 "run 'asbuilt normals' to the end"));
    ASBUILT_ASSIGN_OR_RETURN(const std::vector<float>* normal,
                             FloatChannel(layer, channels::kNormal, 3));
    ASBUILT_ASSIGN_OR_RETURN(const std::vector<float>* confidence,
                             FloatChannel(layer, channels::kConfidence, 1));
    const TileGrid& grid = reader_->grid();
    auto tile = std::make_shared<SurfaceTile>();
    tile->coord = coord;
    tile->index = index;
    tile->width = grid.TileWidth(coord);
    tile->height = grid.TileHeight(coord);
    tile->point_at.assign(std::size_t{tile->width} * tile->height, -1);
    tile->cells = points->cells;
    tile->positions.resize(n);
    tile->normals.resize(n);
    tile->flags = points->flags;
    tile->confidence = *confidence;
    const std::vector<float>& nv = *normal;
    for (std::size_t i = 0; i < n; ++i) {
      // A cell's first point is its lattice point; those stacked behind it are not grown over.
      if (tile->point_at[points->cells[i]] < 0)
        tile->point_at[points->cells[i]] = static_cast<std::int32_t>(i);
      tile->positions[i] = points->Position(i);
      tile->normals[i] = {nv[3 * i], nv[3 * i + 1], nv[3 * i + 2]};
    }
    // The archive's pages read so far leave the resident set (they stay in the page cache).
    points_since_release_ += n;
    if (points_since_release_ >= kReleaseEveryPoints) {
      store_.ReleaseMappedPages();
      points_since_release_ = 0;
    }
    return TileHandle(std::move(tile));
  }

  static constexpr TileForm kSurfaceForm = ScanReader::kFirstDerivedForm + 1;
  // About 17 bytes of points and normals tiles a point: some 4 MB of the map between releases.
  static constexpr std::uint64_t kReleaseEveryPoints = 1u << 18;
  const TileStore& store_;
  std::uint64_t points_since_release_ = 0;
  std::unique_ptr<ScanReader> reader_;  // the snapshot, cache and recent front
  LayerInfo normals_;
};

Result<std::unique_ptr<SurfaceTiles>> SurfaceTiles::Open(const TileStore& store,
                                                         const ScanInfo& scan,
                                                         std::uint64_t cache_bytes,
                                                         const std::string& normals_layer) {
  ASBUILT_ASSIGN_OR_RETURN(std::unique_ptr<ScanReader> reader,
                           ScanReader::Open(store, scan, {.cache_bytes = cache_bytes}));
  auto normals = reader->RequireLayer(normals_layer, LayerKind::kValues);
  if (!normals.ok())
    return Status::NotFound("the archive has no value layer '" + normals_layer +
                            "' (run 'asbuilt normals' first)");
  const TileGrid grid = reader->grid();
  auto impl = std::make_unique<Impl>(store, std::move(reader), *normals);
  return std::unique_ptr<SurfaceTiles>(new SurfaceTiles(scan, grid, std::move(impl)));
}

SurfaceTiles::SurfaceTiles(const ScanInfo& scan, const TileGrid& grid, std::unique_ptr<Impl> impl)
    : scan_(scan), grid_(grid), impl_(std::move(impl)) {}
SurfaceTiles::~SurfaceTiles() = default;

Result<std::shared_ptr<const SurfaceTile>> SurfaceTiles::Tile(std::uint32_t tile_index) {
  return impl_->Tile(tile_index);
}

std::uint64_t SurfaceTiles::tiles_decoded() const {
  return impl_->reader_->decoded(Impl::kSurfaceForm);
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
  std::vector<std::uint32_t> indices;
  for (const TileCoord& tile : impl_->reader_->TouchedTiles())
    indices.push_back(std::uint32_t{tile.row} * grid_.tile_cols() + tile.col);
  return indices;
}

}  // namespace asbuilt
