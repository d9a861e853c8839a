#include "engine/mesh/mesh_view.hpp"

#include <algorithm>
#include <numeric>
#include <set>
#include <string>

#include "engine/tiles/scan_reader.hpp"
#include "engine/tiles/tile_decode.hpp"

namespace asbuilt {
namespace {

// A decoded mesh tile; for explicit meshes also its incidence: (vertex key, triangle) sorted.
class DecodedMesh final : public CachedTile {
 public:
  DecodedMesh(MeshTile tile, std::vector<std::pair<std::uint64_t, std::uint32_t>> incidence)
      : tile_(std::move(tile)), incidence_(std::move(incidence)) {}
  const MeshTile& tile() const { return tile_; }
  const std::vector<std::pair<std::uint64_t, std::uint32_t>>& incidence() const {
    return incidence_;
  }
  std::size_t MemoryBytes() const override {
    return tile_.MemoryBytes() + incidence_.capacity() * sizeof(incidence_[0]) + sizeof(*this);
  }

 private:
  MeshTile tile_;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> incidence_;
};

std::string CellText(CellCoord cell) {
  return "cell (" + std::to_string(cell.column) + ", " + std::to_string(cell.row) + ")";
}

std::string TileText(TileCoord tile) {
  return "tile (" + std::to_string(tile.row) + ", " + std::to_string(tile.col) + ")";
}

}  // namespace

class MeshView::Impl {
 public:
  Impl(std::unique_ptr<ScanReader> reader, std::uint16_t layer)
      : reader_(std::move(reader)), scan_(reader_->scan()), grid_(reader_->grid()), layer_(layer) {}

  // The decoded points of `tile`, or nullptr when the tile holds none.
  Result<std::shared_ptr<const DecodedPoints>> Points(TileCoord tile) {
    return reader_->Points(tile);
  }

  // The decoded mesh of `tile` with its incidence, or nullptr when the layer has no tile there.
  Result<std::shared_ptr<const DecodedMesh>> Mesh(TileCoord tile) {
    ASBUILT_ASSIGN_OR_RETURN(
        const TileHandle handle,
        reader_->Derived(kMeshForm, layer_, tile, [&]() -> Result<TileHandle> {
          ASBUILT_ASSIGN_OR_RETURN(const auto blob, reader_->Blob(layer_, tile));
          if (!blob) return TileHandle();
          ASBUILT_ASSIGN_OR_RETURN(
              MeshTile mesh, DecodeMeshAt(*blob, {scan_.id, layer_, tile.row, tile.col}, grid_));
          return LoadMesh(tile, std::move(mesh));
        }));
    return std::static_pointer_cast<const DecodedMesh>(handle);
  }

  Result<TileHandle> LoadMesh(TileCoord tile, MeshTile mesh) {
    std::vector<std::pair<std::uint64_t, std::uint32_t>> incidence;
    if (mesh.encoding == MeshEncoding::kExplicit) {
      incidence.reserve(mesh.corners.size());
      for (std::size_t c = 0; c < mesh.corners.size(); ++c) {
        ASBUILT_ASSIGN_OR_RETURN(const VertexHandle v, Resolve(tile, mesh.corners[c]));
        incidence.emplace_back(v.Key(), static_cast<std::uint32_t>(c / 3));
      }
      std::sort(incidence.begin(), incidence.end());
    }
    return TileHandle(std::make_shared<const DecodedMesh>(std::move(mesh), std::move(incidence)));
  }

  // An explicit corner reference of a triangle owned by `owner`, as a handle (id unchecked).
  Result<VertexHandle> Resolve(TileCoord owner, std::uint32_t corner) const {
    const std::uint32_t code = MeshCornerTile(corner);
    if (code == kOwnTileCode) return VertexHandle{owner, MeshCornerId(corner)};
    const auto neighbour = grid_.Neighbour(owner, static_cast<int>(code));
    if (!neighbour)
      return Status::Corruption("mesh " + TileText(owner) + " refers to neighbour " +
                                std::to_string(code) + ", outside the grid");
    return VertexHandle{*neighbour, MeshCornerId(corner)};
  }

  // `cell` moved by (dc, dr), wrapping in azimuth; nullopt outside the grid.
  std::optional<CellCoord> Offset(CellCoord cell, int dc, int dr) const {
    const std::int64_t row = std::int64_t{cell.row} + dr;
    std::int64_t column = std::int64_t{cell.column} + dc;
    const std::int64_t columns = grid_.columns();
    if (row < 0 || row >= std::int64_t{grid_.rows()}) return std::nullopt;
    if (column < 0 || column >= columns) {
      if (!grid_.azimuth_wraps()) return std::nullopt;
      column = ((column % columns) + columns) % columns;
    }
    return CellCoord{static_cast<std::uint32_t>(column), static_cast<std::uint32_t>(row)};
  }

  Result<std::optional<VertexHandle>> VertexAt(CellCoord cell) {
    const TileCoord tile = grid_.TileOf(cell);
    ASBUILT_ASSIGN_OR_RETURN(const auto points, Points(tile));
    if (!points) return std::optional<VertexHandle>();
    const std::int32_t id = points->PointAt(grid_.CellIndexInTile(cell));
    if (id < 0) return std::optional<VertexHandle>();
    return std::optional<VertexHandle>(VertexHandle{tile, static_cast<std::uint32_t>(id)});
  }

  Result<std::shared_ptr<const DecodedPoints>> PointsOf(VertexHandle v) {
    if (v.tile.row >= grid_.tile_rows() || v.tile.col >= grid_.tile_cols())
      return Status::NotFound("vertex of " + TileText(v.tile) + ", outside the grid");
    ASBUILT_ASSIGN_OR_RETURN(auto points, Points(v.tile));
    if (!points || v.id >= points->tile().size())
      return Status::NotFound("vertex " + std::to_string(v.id) + " of " + TileText(v.tile) +
                              " does not exist");
    return points;
  }

  Result<CellCoord> CellOf(VertexHandle v) {
    ASBUILT_ASSIGN_OR_RETURN(const auto points, PointsOf(v));
    return grid_.CellAt(v.tile, points->tile().cells[v.id]);
  }

  // Lattice quad corner cells from the top-left cell (TL, TR, BL, BR); nullopt outside the grid.
  std::array<std::optional<CellCoord>, 4> QuadCells(CellCoord tl) const {
    return {tl, Offset(tl, 1, 0), Offset(tl, 0, 1), Offset(tl, 1, 1)};
  }

  // Corners and their cells.
  Status Corners(TriangleHandle t, std::array<VertexHandle, 3>& corners,
                 std::array<CellCoord, 3>& cells) {
    ASBUILT_ASSIGN_OR_RETURN(const auto mesh, Mesh(t.owner));
    if (!mesh) return Status::NotFound("no mesh tile at " + TileText(t.owner));
    const MeshTile& tile = mesh->tile();
    if (tile.encoding == MeshEncoding::kExplicit) {
      if (std::size_t{t.slot} * 3 >= tile.corners.size())
        return Status::NotFound("triangle " + std::to_string(t.slot) + " of " + TileText(t.owner) +
                                " does not exist");
      for (int k = 0; k < 3; ++k) {
        ASBUILT_ASSIGN_OR_RETURN(corners[k], Resolve(t.owner, tile.corners[3 * t.slot + k]));
        auto cell = CellOf(corners[k]);
        if (!cell.ok())
          return Status::Corruption("mesh " + TileText(t.owner) + " triangle " +
                                    std::to_string(t.slot) + ": " + cell.status().message());
        cells[k] = *cell;
      }
      return Status::Ok();
    }
    const std::uint32_t index = t.slot / 3, which = t.slot % 3;
    if (index >= tile.quads.size())
      return Status::NotFound("triangle slot " + std::to_string(t.slot) + " of " +
                              TileText(t.owner) + " does not exist");
    const std::uint8_t code = tile.quads[index];
    const std::uint8_t bit = which == 0   ? mesh_quad::kFirst
                             : which == 1 ? mesh_quad::kSecond
                                          : mesh_quad::kLone;
    if (!(code & bit))
      return Status::NotFound("triangle slot " + std::to_string(t.slot) + " of " +
                              TileText(t.owner) + " is empty");
    const CellCoord stored = grid_.CellAt(t.owner, index);
    std::optional<CellCoord> tl = which == 2 ? Offset(stored, -1, 0) : std::optional(stored);
    const auto quad = tl ? QuadCells(*tl) : std::array<std::optional<CellCoord>, 4>{};
    const auto shape = which == 2
                           ? QuadTriangle(true, 1)
                           : QuadTriangle(code & mesh_quad::kDiagonal, static_cast<int>(which));
    for (int k = 0; k < 3; ++k) {
      const auto cell = quad[shape[k]];
      std::optional<VertexHandle> v;
      if (cell) {
        ASBUILT_ASSIGN_OR_RETURN(v, VertexAt(*cell));
      }
      if (!v)
        return Status::Corruption(
            "mesh " + TileText(t.owner) + " slot " + std::to_string(t.slot) + " uses " +
            (cell ? CellText(*cell) : std::string("a cell outside the grid")) +
            ", which has no point");
      corners[k] = *v;
      cells[k] = *cell;
    }
    return Status::Ok();
  }

  Status Owned(TileCoord tile, std::vector<TriangleHandle>& out) {
    ASBUILT_ASSIGN_OR_RETURN(const auto mesh, Mesh(tile));
    if (!mesh) return Status::Ok();
    const MeshTile& m = mesh->tile();
    if (m.encoding == MeshEncoding::kExplicit) {
      for (std::uint32_t t = 0; t < m.corners.size() / 3; ++t)
        out.push_back({tile, t});
      return Status::Ok();
    }
    for (std::uint32_t i = 0; i < m.quads.size(); ++i) {
      const std::uint8_t code = m.quads[i];
      if (code & mesh_quad::kFirst) out.push_back({tile, 3 * i});
      if (code & mesh_quad::kSecond) out.push_back({tile, 3 * i + 1});
      if (code & mesh_quad::kLone) out.push_back({tile, 3 * i + 2});
    }
    return Status::Ok();
  }

  Status Incident(VertexHandle v, std::vector<TriangleHandle>& out) {
    ASBUILT_ASSIGN_OR_RETURN(const CellCoord cell, CellOf(v));
    ASBUILT_ASSIGN_OR_RETURN(const auto own_mesh, Mesh(v.tile));
    const bool explicit_mesh = own_mesh && own_mesh->tile().encoding == MeshEncoding::kExplicit;
    if (explicit_mesh) {
      std::vector<TileCoord> owners{v.tile};
      for (int code = 0; code < 8; ++code)
        if (const auto n = grid_.Neighbour(v.tile, code);
            n && std::find(owners.begin(), owners.end(), *n) == owners.end())
          owners.push_back(*n);
      for (TileCoord owner : owners) {
        ASBUILT_ASSIGN_OR_RETURN(const auto mesh, Mesh(owner));
        if (!mesh) continue;
        const auto& incidence = mesh->incidence();
        auto it = std::lower_bound(incidence.begin(), incidence.end(),
                                   std::pair<std::uint64_t, std::uint32_t>{v.Key(), 0});
        for (; it != incidence.end() && it->first == v.Key(); ++it)
          out.push_back({owner, it->second});
      }
      return Status::Ok();
    }
    // Lattice: the quads with top-left corners (c−1..c, r−1..r); v is corner k of each.
    for (int dr = -1; dr <= 0; ++dr)
      for (int dc = -1; dc <= 0; ++dc) {
        const auto tl = Offset(cell, dc, dr);
        if (!tl) continue;
        const auto quad = QuadCells(*tl);
        if (!quad[kBottomRight]) continue;                    // the quad leaves the grid
        const int k = (dc == 0 ? 0 : 1) + (dr == 0 ? 0 : 2);  // TL=0, TR=1, BL=2, BR=3
        ASBUILT_ASSIGN_OR_RETURN(const auto tl_vertex, VertexAt(*tl));
        auto contains = [k](std::array<QuadCorner, 3> shape) {
          return std::find(shape.begin(), shape.end(), k) != shape.end();
        };
        if (tl_vertex) {
          ASBUILT_ASSIGN_OR_RETURN(const auto mesh, Mesh(tl_vertex->tile));
          if (!mesh) continue;
          const std::uint32_t index = grid_.CellIndexInTile(*tl);
          const std::uint8_t code = mesh->tile().quads.at(index);
          for (int which = 0; which < 2; ++which)
            if ((code & (which == 0 ? mesh_quad::kFirst : mesh_quad::kSecond)) &&
                contains(QuadTriangle(code & mesh_quad::kDiagonal, which)))
              out.push_back({tl_vertex->tile, 3 * index + static_cast<std::uint32_t>(which)});
        } else if (k != kTopLeft) {
          const CellCoord tr = *quad[kTopRight];
          const TileCoord tr_tile = grid_.TileOf(tr);
          ASBUILT_ASSIGN_OR_RETURN(const auto mesh, Mesh(tr_tile));
          if (!mesh) continue;
          const std::uint32_t index = grid_.CellIndexInTile(tr);
          if ((mesh->tile().quads.at(index) & mesh_quad::kLone) && contains(QuadTriangle(true, 1)))
            out.push_back({tr_tile, 3 * index + 2});
        }
      }
    return Status::Ok();
  }

  Result<std::vector<TileCoord>> OwnerTiles(const CellRect& region) const {
    std::vector<TileCoord> tiles;
    if (region.column0 >= region.column1 || region.row0 >= region.row1) return tiles;
    if (region.column1 > grid_.columns() || region.row1 > grid_.rows())
      return Status::InvalidArgument("region reaches past the " + std::to_string(grid_.columns()) +
                                     " x " + std::to_string(grid_.rows()) + " grid");
    std::vector<std::uint16_t> tile_cols;
    const std::uint32_t t = grid_.tile_size();
    for (std::uint32_t c = region.column0 / t; c <= (region.column1 - 1) / t; ++c)
      tile_cols.push_back(static_cast<std::uint16_t>(c));
    if (const auto left = Offset({region.column0, region.row0}, -1, 0)) {
      const auto left_col = static_cast<std::uint16_t>(left->column / t);
      if (std::find(tile_cols.begin(), tile_cols.end(), left_col) == tile_cols.end())
        tile_cols.push_back(left_col);
    }
    std::sort(tile_cols.begin(), tile_cols.end());
    for (std::uint32_t r = region.row0 / t; r <= (region.row1 - 1) / t; ++r)
      for (std::uint16_t c : tile_cols)
        tiles.push_back({static_cast<std::uint16_t>(r), c});
    return tiles;
  }

  Status TrianglesIn(const CellRect& region, std::vector<TriangleHandle>& out) {
    ASBUILT_ASSIGN_OR_RETURN(const std::vector<TileCoord> owners, OwnerTiles(region));
    std::vector<TriangleHandle> owned;
    std::array<VertexHandle, 3> corners;
    std::array<CellCoord, 3> cells;
    for (const TileCoord owner : owners) {
      owned.clear();
      ASBUILT_RETURN_IF_ERROR(Owned(owner, owned));
      for (const TriangleHandle& h : owned) {
        ASBUILT_RETURN_IF_ERROR(Corners(h, corners, cells));
        if (region.Contains(cells[0]) && region.Contains(cells[1]) && region.Contains(cells[2]))
          out.push_back(h);
      }
    }
    return Status::Ok();
  }

  // A mesh tile with its incidence, as ScanReader caches it (the points are its own form).
  static constexpr TileForm kMeshForm = ScanReader::kFirstDerivedForm;

  std::unique_ptr<ScanReader> reader_;  // the view's snapshot, cache and recent front
  const ScanInfo& scan_;
  const TileGrid& grid_;
  std::uint16_t layer_;
};

Result<std::unique_ptr<MeshView>> MeshView::Open(const TileStore& store, const ScanInfo& scan,
                                                 std::string_view layer,
                                                 std::uint64_t cache_bytes) {
  // The last 16 tiles of each form are held in front of the cache: traversals and exports ask
  // for the same few tiles millions of times, and the cache's lookup takes a lock.
  ASBUILT_ASSIGN_OR_RETURN(std::unique_ptr<ScanReader> reader,
                           ScanReader::Open(store, scan, {.cache_bytes = cache_bytes}));
  ASBUILT_ASSIGN_OR_RETURN(const ArchiveSettings settings, ReadSettings(reader->snapshot()));
  auto found = reader->RequireLayer(layer, LayerKind::kMesh);
  if (!found.ok()) {
    ASBUILT_ASSIGN_OR_RETURN(const auto other, reader->FindLayer(layer));
    if (other)
      return Status::InvalidArgument(
          "layer '" + std::string(layer) +
          "' holds per-point values, not a mesh: export-points --layer " + std::string(layer) +
          " writes them");
    return Status::NotFound("the archive has no mesh layer '" + std::string(layer) +
                            "' (run 'asbuilt mesh' first)");
  }
  const TileGrid grid = reader->grid();
  auto impl = std::make_unique<Impl>(std::move(reader), found->id);
  return std::unique_ptr<MeshView>(new MeshView(scan, grid, settings.quantum, std::move(impl)));
}

MeshView::MeshView(const ScanInfo& scan, const TileGrid& grid, double quantum,
                   std::unique_ptr<Impl> impl)
    : scan_(scan), grid_(grid), quantum_(quantum), impl_(std::move(impl)) {}
MeshView::~MeshView() = default;

Result<std::optional<VertexHandle>> MeshView::VertexAt(CellCoord cell) {
  return impl_->VertexAt(cell);
}

Result<CellCoord> MeshView::CellOf(VertexHandle vertex) {
  return impl_->CellOf(vertex);
}

Result<std::array<double, 3>> MeshView::Position(VertexHandle vertex) {
  ASBUILT_ASSIGN_OR_RETURN(const auto points, impl_->PointsOf(vertex));
  return points->tile().Position(vertex.id);
}

Result<float> MeshView::Intensity(VertexHandle vertex) {
  ASBUILT_ASSIGN_OR_RETURN(const auto points, impl_->PointsOf(vertex));
  return static_cast<float>(points->tile().intensity[vertex.id]) / 65535.0f;
}

Status MeshView::OwnedTriangles(TileCoord tile, std::vector<TriangleHandle>& out) {
  return impl_->Owned(tile, out);
}

Result<std::array<VertexHandle, 3>> MeshView::Corners(TriangleHandle triangle) {
  std::array<VertexHandle, 3> corners;
  std::array<CellCoord, 3> cells;
  ASBUILT_RETURN_IF_ERROR(impl_->Corners(triangle, corners, cells));
  return corners;
}

Status MeshView::CornersWithCells(TriangleHandle triangle, std::array<VertexHandle, 3>& corners,
                                  std::array<CellCoord, 3>& cells) {
  return impl_->Corners(triangle, corners, cells);
}

Status MeshView::IncidentTriangles(VertexHandle vertex, std::vector<TriangleHandle>& out) {
  return impl_->Incident(vertex, out);
}

Status MeshView::Neighbours(VertexHandle vertex, std::vector<VertexHandle>& out) {
  out.clear();
  std::vector<TriangleHandle> triangles;
  ASBUILT_RETURN_IF_ERROR(impl_->Incident(vertex, triangles));
  for (const TriangleHandle& t : triangles) {
    ASBUILT_ASSIGN_OR_RETURN(const auto corners, Corners(t));
    for (const VertexHandle& v : corners)
      if (!(v == vertex)) out.push_back(v);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return Status::Ok();
}

Result<std::vector<TileCoord>> MeshView::OwnerTiles(const CellRect& region) const {
  return impl_->OwnerTiles(region);
}

Status MeshView::TrianglesIn(const CellRect& region, std::vector<TriangleHandle>& out) {
  return impl_->TrianglesIn(region, out);
}

Result<std::vector<std::pair<VertexHandle, VertexHandle>>> MeshView::BoundaryEdges(
    const CellRect& region) {
  std::vector<TriangleHandle> triangles;
  ASBUILT_RETURN_IF_ERROR(impl_->TrianglesIn(region, triangles));
  struct Edge {
    std::uint64_t lo, hi;
    VertexHandle from, to;
  };
  std::vector<Edge> edges;
  edges.reserve(3 * triangles.size());
  for (const TriangleHandle& t : triangles) {
    ASBUILT_ASSIGN_OR_RETURN(const auto c, Corners(t));
    for (int k = 0; k < 3; ++k) {
      const VertexHandle a = c[k], b = c[(k + 1) % 3];
      edges.push_back({std::min(a.Key(), b.Key()), std::max(a.Key(), b.Key()), a, b});
    }
  }
  std::sort(edges.begin(), edges.end(),
            [](const Edge& x, const Edge& y) { return x.lo != y.lo ? x.lo < y.lo : x.hi < y.hi; });
  std::vector<std::pair<VertexHandle, VertexHandle>> boundary;
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi)
      ++j;
    if (j - i == 1) boundary.emplace_back(edges[i].from, edges[i].to);
    i = j;
  }
  return boundary;
}

Result<std::vector<std::vector<VertexHandle>>> MeshView::ConnectedComponents(
    const CellRect& region) {
  std::vector<TriangleHandle> triangles;
  ASBUILT_RETURN_IF_ERROR(impl_->TrianglesIn(region, triangles));
  std::vector<std::array<VertexHandle, 3>> corners;
  corners.reserve(triangles.size());
  std::vector<VertexHandle> vertices;
  for (const TriangleHandle& t : triangles) {
    ASBUILT_ASSIGN_OR_RETURN(const auto c, Corners(t));
    corners.push_back(c);
    vertices.insert(vertices.end(), c.begin(), c.end());
  }
  std::sort(vertices.begin(), vertices.end());
  vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
  auto index_of = [&](const VertexHandle& v) {
    return static_cast<std::size_t>(std::lower_bound(vertices.begin(), vertices.end(), v) -
                                    vertices.begin());
  };
  std::vector<std::size_t> parent(vertices.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](std::size_t x) {
    while (parent[x] != x)
      x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& c : corners) {
    const std::size_t a = root(index_of(c[0]));
    for (int k = 1; k < 3; ++k) {
      const std::size_t b = root(index_of(c[k]));
      if (a != b) parent[b] = a;
    }
  }
  std::vector<std::vector<VertexHandle>> groups(vertices.size());
  for (std::size_t i = 0; i < vertices.size(); ++i)
    groups[root(i)].push_back(vertices[i]);
  std::vector<std::vector<VertexHandle>> components;
  for (auto& group : groups)
    if (!group.empty()) components.push_back(std::move(group));
  std::stable_sort(components.begin(), components.end(),
                   [](const auto& x, const auto& y) { return x.size() > y.size(); });
  return components;
}

MeshViewCounters MeshView::counters() const {
  MeshViewCounters counters;
  counters.point_tiles_loaded = impl_->reader_->decoded(ScanReader::kPointsForm);
  counters.mesh_tiles_loaded = impl_->reader_->decoded(Impl::kMeshForm);
  counters.cache = impl_->reader_->cache_counters();
  return counters;
}

std::vector<TileCoord> MeshView::TouchedTiles() const {
  return impl_->reader_->TouchedTiles();
}

}  // namespace asbuilt
