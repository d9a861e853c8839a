#include "algorithms/binned_mesh.hpp"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "index/angular_grid.hpp"

namespace asbuilt {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<std::uint32_t, Kernel>;
using DataStructure =
    CGAL::Triangulation_data_structure_2<VertexBase, CGAL::Triangulation_face_base_2<Kernel>>;
using Delaunay = CGAL::Delaunay_triangulation_2<Kernel, DataStructure>;

struct HaloPoint {
  const PointTile* tile = nullptr;
  std::uint32_t code = kOwnTileCode;  // neighbour code of its tile, or own
  std::uint32_t id = 0;
  std::uint64_t cell = 0;  // global cell index, row · columns + column
  std::array<double, 3> position{};
};

}  // namespace

Status TriangulateBinnedTile(const TileContext& context, const TriangleFilter& filter,
                             MeshTile& out) {
  const ScanInfo& scan = context.scan();
  const TileGrid& grid = context.grid();
  const TileCoord coord = context.coord();
  const double columns = grid.columns();
  const CellCoord first = grid.FirstCell(coord);
  const double t = grid.tile_size();
  // The cell range the 9 tiles cover; open (infinite) towards grid edges, where no points lie.
  double u_min = -std::numeric_limits<double>::infinity(), u_max = -u_min;
  double v_min = u_min, v_max = u_max;
  std::vector<HaloPoint> points;
  std::vector<std::pair<Kernel::Point_2, std::uint32_t>> sites;
  auto add_tile = [&](const PointTile* tile, std::uint32_t code, TileCoord at, int d_col) {
    const double centre_column = first.column + d_col * t + 0.5 * grid.TileWidth(at);
    for (std::uint32_t i = 0; i < tile->size(); ++i) {
      // Each cell's nearest point only: the points stacked behind it (nearly the same direction,
      // farther away) would fold the surface onto itself, and the owner rule needs one per cell.
      if (i > 0 && tile->cells[i] == tile->cells[i - 1]) continue;
      const CellCoord cell = grid.CellAt(at, tile->cells[i]);
      HaloPoint p{tile, code, i, std::uint64_t{cell.row} * grid.columns() + cell.column,
                  tile->Position(i)};
      const Direction d = DirectionOf(p.position[0], p.position[1], p.position[2]);
      double u = (d.azimuth - scan.azimuth_start) / scan.azimuth_step;
      const double v = (d.zenith - scan.zenith_start) / scan.zenith_step;
      // The point lies in its own cell: keep u there, then shift by full turns towards the
      // tile's place around the visited one (the wrap).
      if (!(u >= cell.column - 1.0 && u <= cell.column + 2.0)) u = cell.column + 0.5;
      if (grid.azimuth_wraps()) u += columns * std::round((centre_column - u) / columns);
      sites.emplace_back(Kernel::Point_2(u, v), static_cast<std::uint32_t>(points.size()));
      points.push_back(p);
    }
  };
  add_tile(&context.points(), kOwnTileCode, coord, 0);
  bool has[3][3] = {{false, false, false}, {false, true, false}, {false, false, false}};
  for (int code = 0; code < 8; ++code) {
    const auto neighbour = grid.Neighbour(coord, code);
    if (!neighbour || *neighbour == coord) continue;
    has[kNeighbourOffsets[code].d_row + 1][kNeighbourOffsets[code].d_col + 1] = true;
    if (const PointTile* tile = context.Neighbour(code))
      add_tile(tile, static_cast<std::uint32_t>(code), *neighbour, kNeighbourOffsets[code].d_col);
  }
  // Bounds: a side is closed where a neighbour tile exists beyond it.
  const auto width = static_cast<double>(grid.TileWidth(coord));
  const auto height = static_cast<double>(grid.TileHeight(coord));
  auto neighbour_width = [&](int code) {
    const auto n = grid.Neighbour(coord, code);
    return n ? static_cast<double>(grid.TileWidth(*n)) : 0.0;
  };
  auto neighbour_height = [&](int code) {
    const auto n = grid.Neighbour(coord, code);
    return n ? static_cast<double>(grid.TileHeight(*n)) : 0.0;
  };
  if (has[1][0]) u_min = first.column - neighbour_width(3);
  if (has[1][2]) u_max = first.column + width + neighbour_width(4);
  if (has[0][1]) v_min = first.row - neighbour_height(1);
  if (has[2][1]) v_max = first.row + height + neighbour_height(6);

  Delaunay triangulation;
  triangulation.insert(sites.begin(), sites.end());
  std::vector<std::uint32_t>& corners = out.corners;
  out.encoding = MeshEncoding::kExplicit;
  out.quads.clear();
  corners.clear();
  for (auto face = triangulation.finite_faces_begin(); face != triangulation.finite_faces_end();
       ++face) {
    const std::uint32_t k[3] = {face->vertex(0)->info(), face->vertex(1)->info(),
                                face->vertex(2)->info()};
    const HaloPoint* owner = &points[k[0]];
    for (int j = 1; j < 3; ++j)
      if (points[k[j]].cell < owner->cell) owner = &points[k[j]];
    if (owner->code != kOwnTileCode) continue;
    // The circumcircle must lie where every point of the scan was triangulated.
    const auto p0 = face->vertex(0)->point(), p1 = face->vertex(1)->point(),
               p2 = face->vertex(2)->point();
    const Kernel::Point_2 centre = CGAL::circumcenter(p0, p1, p2);
    const double radius = std::sqrt(CGAL::squared_distance(centre, p0));
    if (centre.x() - radius < u_min || centre.x() + radius > u_max || centre.y() - radius < v_min ||
        centre.y() + radius > v_max)
      continue;
    std::uint8_t flags = 0;
    for (int j = 0; j < 3; ++j)
      flags |= points[k[j]].tile->flags[points[k[j]].id];
    // CGAL's faces are counter-clockwise in (u, v) = (column, row): facing the scanner, as the
    // lattice triangles of storage/mesh_tile.hpp.
    if (!filter.Keep(points[k[0]].position, points[k[1]].position, points[k[2]].position, flags))
      continue;
    for (int j = 0; j < 3; ++j)
      corners.push_back(PackMeshCorner(points[k[j]].code, points[k[j]].id));
  }
  return Status::Ok();
}

}  // namespace asbuilt
