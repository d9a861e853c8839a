#include "algorithms/update/sector_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "algorithms/update/distance_layer.hpp"
#include "engine/mesh/mesh_export.hpp"
#include "engine/tiles/layer_writer.hpp"
#include "engine/tiles/scan_reader.hpp"
#include "storage/vec3.hpp"

namespace asbuilt {
namespace {

using vec3::Cross;
using vec3::Dot;
using vec3::Norm;
using vec3::Sub;

// K of every vertex of one scan's part of the sector, read tile by tile.
Status ReadK(const TileStore& store, const ScanInfo& scan, const std::vector<VertexHandle>& handles,
             std::size_t first, std::vector<double>& k) {
  ASBUILT_ASSIGN_OR_RETURN(auto reader, ScanReader::Open(store, scan, {}));
  ASBUILT_ASSIGN_OR_RETURN(
      const LayerInfo layer,
      reader->RequireLayer(kDistanceLayer, LayerKind::kValues,
                           "run asbuilt distance --scan " + std::to_string(scan.id) + " first"));
  ASBUILT_ASSIGN_OR_RETURN(const bool complete, LayerComplete(reader->snapshot(), scan,
                                                              kDistanceLayer, kDistanceProducer));
  if (!complete)
    return Status::BadInput(
        "scan " + scan.name +
        ": layer 'distance' was not written to the end; rerun asbuilt distance");
  // Vertices by tile, so that each tile's values are decoded once.
  std::map<std::uint64_t, std::vector<std::size_t>> by_tile;
  for (std::size_t v = first; v < first + handles.size(); ++v) {
    const VertexHandle& h = handles[v - first];
    by_tile[(std::uint64_t{h.tile.row} << 16) | h.tile.col].push_back(v);
  }
  std::uint64_t missing = 0;
  for (const auto& [key, vertices] : by_tile) {
    const TileCoord coord{static_cast<std::uint16_t>(key >> 16),
                          static_cast<std::uint16_t>(key & 0xffff)};
    ASBUILT_ASSIGN_OR_RETURN(const std::optional<PointTile> points, reader->ReadPoints(coord));
    if (!points)
      return Status::Corruption("scan " + scan.name +
                                ": a mesh vertex in a tile "
                                "without points");
    ASBUILT_ASSIGN_OR_RETURN(
        const LayerTile tile,
        reader->ReadValues(layer, coord, static_cast<std::uint32_t>(points->size()),
                           "rerun asbuilt distance"));
    const LayerChannel* channel = tile.Find(kDistanceChannel);
    if (channel == nullptr || channel->type() != ChannelType::kFloat32)
      return Status::Corruption("distance layer tile " + std::to_string(coord.row) + "," +
                                std::to_string(coord.col) + " has no float32 channel 'distance'");
    const auto& values = std::get<std::vector<float>>(channel->values);
    for (const std::size_t v : vertices) {
      const std::uint32_t id = handles[v - first].id;
      k[v] = id < values.size() ? static_cast<double>(values[id]) : std::nan("");
      missing += std::isnan(k[v]) ? 1 : 0;
    }
  }
  if (missing > 0)
    return Status::BadInput("scan " + scan.name + ": " + std::to_string(missing) +
                            " mesh vertices have no distance (the layer is older than the mesh: "
                            "rerun asbuilt distance)");
  return Status::Ok();
}

}  // namespace

std::vector<Vec3> VertexNormals(const TriangleMesh& mesh) {
  std::vector<Vec3> normal(mesh.vertices.size(), Vec3{0, 0, 0});
  for (const auto& t : mesh.triangles) {
    const Vec3 face = Cross(Sub(mesh.vertices[t[1]], mesh.vertices[t[0]]),
                            Sub(mesh.vertices[t[2]], mesh.vertices[t[0]]));
    const double length = Norm(face);
    if (length == 0) continue;
    for (int c = 0; c < 3; ++c) {
      const Vec3 a = Sub(mesh.vertices[t[(c + 1) % 3]], mesh.vertices[t[c]]);
      const Vec3 b = Sub(mesh.vertices[t[(c + 2) % 3]], mesh.vertices[t[c]]);
      const double na = Norm(a), nb = Norm(b);
      if (na == 0 || nb == 0) continue;
      const double angle = std::acos(std::clamp(Dot(a, b) / (na * nb), -1.0, 1.0));
      for (int i = 0; i < 3; ++i)
        normal[t[c]][i] += angle * face[i] / length;
    }
  }
  for (Vec3& n : normal) {
    const double length = Norm(n);
    if (length > 0)
      for (double& x : n)
        x /= length;
  }
  return normal;
}

Result<SectorMesh> ReadSectorMesh(const TileStore& store, const std::vector<ScanInfo>& scans,
                                  const SectorMeshOptions& options) {
  SectorMesh sector;
  MeshRegion region;
  region.rect = options.rect;
  region.box = options.box;
  for (const ScanInfo& scan : scans) {
    StitchedMesh part;
    {
      ASBUILT_ASSIGN_OR_RETURN(auto view, MeshView::Open(store, scan, "mesh", options.cache_bytes));
      const std::uint64_t room = options.max_triangles - sector.mesh.triangles.size();
      auto collected = CollectMesh(*view, region, CoordinateFrame::kWorld, room);
      if (!collected.ok()) return collected.status().WithContext("scan " + scan.name);
      part = std::move(collected).value();
      const std::size_t first = sector.size();
      sector.cell.resize(first + part.handles.size());
      for (std::size_t v = 0; v < part.handles.size(); ++v) {
        ASBUILT_ASSIGN_OR_RETURN(sector.cell[first + v], view->CellOf(part.handles[v]));
      }
      sector.mesh_tiles_read += view->counters().mesh_tiles_loaded;
    }
    const std::size_t first = sector.size();
    sector.k.resize(first + part.vertices.size());
    ASBUILT_RETURN_IF_ERROR(ReadK(store, scan, part.handles, first, sector.k));
    TriangleMesh mesh;
    mesh.vertices = std::move(part.vertices);
    mesh.triangles = std::move(part.triangles);
    sector.mesh.Append(mesh);
    sector.scan.resize(sector.size(), scan.id);
    sector.handle.insert(sector.handle.end(), part.handles.begin(), part.handles.end());
  }
  if (sector.mesh.triangles.empty())
    return Status::InvalidArgument("the sector holds no mesh triangle (check --rect / --bbox)");
  sector.normal = VertexNormals(sector.mesh);
  return sector;
}

}  // namespace asbuilt
