#include "algorithms/update/distance_layer.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <vector>

#include "engine/mesh/mesh_view.hpp"
#include "engine/tiles/value_layer_pass.hpp"
#include "storage/layer_tile.hpp"

namespace asbuilt {
namespace {

std::array<double, 3> ToWorld(const std::array<double, 16>& m, const std::array<double, 3>& p) {
  return {m[0] * p[0] + m[1] * p[1] + m[2] * p[2] + m[3],
          m[4] * p[0] + m[5] * p[1] + m[6] * p[2] + m[7],
          m[8] * p[0] + m[9] * p[1] + m[10] * p[2] + m[11]};
}

// Which points of `tile` are corners of a mesh triangle: triangles owned by the tile or any of its
// neighbours (MeshView's ownership rules put every triangle with a corner here among them).
Result<std::vector<bool>> MeshVertices(MeshView& view, TileCoord tile, std::size_t points) {
  std::vector<bool> used(points, false);
  std::vector<TileCoord> owners{tile};
  for (int code = 0; code < 8; ++code)
    if (const auto n = view.grid().Neighbour(tile, code)) owners.push_back(*n);
  std::vector<TriangleHandle> triangles;
  for (const TileCoord owner : owners) {
    triangles.clear();
    ASBUILT_RETURN_IF_ERROR(view.OwnedTriangles(owner, triangles));
    for (const TriangleHandle& t : triangles) {
      ASBUILT_ASSIGN_OR_RETURN(const auto corners, view.Corners(t));
      for (const VertexHandle& v : corners)
        if (v.tile == tile && v.id < points) used[v.id] = true;
    }
  }
  return used;
}

// The distances of one tile's points (NaN where no mesh vertex).
Result<std::vector<float>> TileDistances(MeshView& view, const PointTile& points, TileCoord tile,
                                         const ScanInfo& scan, const DistanceModel& model) {
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<bool> used, MeshVertices(view, tile, points.size()));
  std::vector<std::array<double, 3>> world;
  std::vector<std::uint32_t> index;
  for (std::uint32_t i = 0; i < points.size(); ++i)
    if (used[i]) {
      world.push_back(ToWorld(scan.pose, points.Position(i)));
      index.push_back(i);
    }
  std::vector<double> distance(world.size());
  model.Distances(world, distance);
  std::vector<float> values(points.size(), std::numeric_limits<float>::quiet_NaN());
  for (std::size_t k = 0; k < index.size(); ++k)
    values[index[k]] = static_cast<float>(distance[k]);
  return values;
}

void AddFloats(DistanceAccumulator& accumulator, const std::vector<float>& values) {
  for (const float v : values)
    accumulator.Add(static_cast<double>(v));
}

// The layer's job parameters: the model's identity and the pose its distances were taken in.
std::string ParametersWithPose(const DistanceLayerOptions& options, const ScanInfo& scan) {
  std::string text = options.model_parameters + " pose=";
  char number[32];
  for (std::size_t i = 0; i < scan.pose.size(); ++i) {
    std::snprintf(number, sizeof number, i ? ",%.17g" : "%.17g", scan.pose[i]);
    text += number;
  }
  return text;
}

}  // namespace

std::string DistanceModelIdentity(const std::string& path, const SolidMesh& model, double chordal) {
  std::error_code error;
  const auto bytes = std::filesystem::file_size(path, error);
  char identity[320];
  std::snprintf(identity, sizeof identity,
                "model=%s bytes=%llu triangles=%zu volume=%.9g chordal=%g",
                std::filesystem::path(path).filename().string().c_str(),
                static_cast<unsigned long long>(error ? 0 : bytes), model.mesh.triangles.size(),
                SignedVolume(model.mesh), model.format == "step" ? chordal : 0.0);
  return identity;
}

Result<DistanceLayerReport> WriteDistanceLayer(TileStore& store, const ScanInfo& scan,
                                               const DistanceModel& model,
                                               const DistanceLayerOptions& options) {
  ASBUILT_RETURN_IF_ERROR(DistanceAccumulator::Check(options.bins));
  {  // The mesh must exist before a layer record is written.
    ASBUILT_ASSIGN_OR_RETURN(auto view, MeshView::Open(store, scan, "mesh", 1 << 20));
  }
  DistanceAccumulator accumulator(options.bins);
  std::unique_ptr<MeshView> view;  // one per tile row, beside the pass's snapshot of the row
  ValueLayerTiles tiles;
  tiles.begin_row = [&](std::uint16_t) -> Status {
    view.reset();
    ASBUILT_ASSIGN_OR_RETURN(view, MeshView::Open(store, scan, "mesh", options.cache_bytes));
    return Status::Ok();
  };
  tiles.end_row = [&] { view.reset(); };
  tiles.compute = [&](TileCoord coord,
                      const PointTile& points) -> Result<std::vector<LayerChannel>> {
    ASBUILT_ASSIGN_OR_RETURN(std::vector<float> values,
                             TileDistances(*view, points, coord, scan, model));
    AddFloats(accumulator, values);
    std::vector<LayerChannel> channels;
    channels.push_back({std::string(kDistanceChannel), 1, std::move(values)});
    return channels;
  };
  tiles.resumed = [&](TileCoord coord, const LayerTile& stored) -> Status {
    const LayerChannel* channel = stored.Find(kDistanceChannel);
    if (channel == nullptr || channel->type() != ChannelType::kFloat32)
      return Status::Corruption("distance layer tile " + std::to_string(coord.row) + "," +
                                std::to_string(coord.col) + " has no float32 channel 'distance'");
    AddFloats(accumulator, std::get<std::vector<float>>(channel->values));
    return Status::Ok();
  };
  ValueLayerPassOptions pass;
  pass.task = "distance";
  pass.memory_bytes = options.memory_bytes;
  pass.cancel = options.cancel;
  pass.progress = options.progress;
  Result<ValueLayerPassReport> written =
      WriteValueLayer(store, scan,
                      {std::string(kDistanceLayer), LayerKind::kValues,
                       std::string(kDistanceProducer), ParametersWithPose(options, scan)},
                      tiles, pass);
  if (!written.ok()) return written.status();
  DistanceLayerReport report;
  report.tiles = written->tiles;
  report.tiles_resumed = written->tiles_resumed;
  report.points = written->points;
  report.started_over = written->started_over;
  report.stats = accumulator.Finish();
  return report;
}

}  // namespace asbuilt
