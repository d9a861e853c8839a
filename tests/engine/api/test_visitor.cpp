#include "tests/engine/api/test_visitor.hpp"

#include <chrono>
#include <thread>

#include "engine/visit/tile_context.hpp"

namespace asbuilt::testing {
namespace {

class CopyIntensity final : public Visitor {
 public:
  CopyIntensity(float scale, long delay_ms) : scale_(scale), delay_ms_(delay_ms) {}
  std::string name() const override { return "copy_intensity"; }
  // The delay does not change the results.
  std::string parameters() const override { return "scale=" + std::to_string(scale_); }
  std::string output() const override { return "intensity_copy"; }
  int halo() const override { return 0; }
  Status Visit(TileContext& context) const override {
    if (delay_ms_ > 0) std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms_));
    const PointTile& points = context.points();
    std::vector<float> values(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
      values[i] = scale_ * static_cast<float>(points.intensity[i]) / 65535.0f;
    context.output().channels.push_back({"intensity", 1, std::move(values)});
    return Status::Ok();
  }

 private:
  float scale_;
  long delay_ms_;
};

// A plain grid mesh: both triangles of every quad whose four corners have a return, split along
// TL–BR (storage/mesh_tile.hpp), in mesh layer `mesh`.
class QuadMesh final : public Visitor {
 public:
  std::string name() const override { return "quad_mesh"; }
  std::string parameters() const override { return ""; }
  std::string output() const override { return "mesh"; }
  LayerKind output_kind() const override { return LayerKind::kMesh; }
  int halo() const override { return 1; }
  Status Visit(TileContext& context) const override {
    MeshTile& mesh = context.mesh_output();
    const TileCoord coord = context.coord();
    const CellCoord first = context.grid().FirstCell(coord);
    const std::uint32_t width = context.grid().TileWidth(coord);
    const std::uint32_t height = context.grid().TileHeight(coord);
    for (std::uint32_t r = 0; r < height; ++r)
      for (std::uint32_t c = 0; c < width; ++c) {
        const std::int64_t column = first.column + c, row = first.row + r;
        if (context.At(column, row) && context.At(column + 1, row) && context.At(column, row + 1) &&
            context.At(column + 1, row + 1))
          mesh.quads[r * width + c] = mesh_quad::kFirst | mesh_quad::kSecond;
      }
    return Status::Ok();
  }
};

Result<std::unique_ptr<Visitor>> MakeQuadMesh(const ParameterValues&) {
  return std::unique_ptr<Visitor>(new QuadMesh());
}

constexpr ParameterSpec kCopyIntensityParameters[] = {
    {.name = "scale",
     .type = ParameterType::kNumber,
     .default_text = "1",
     .help = "Factor of the copied intensity",
     .min = 0,
     .max = 1000},
    {.name = "delay_ms",
     .type = ParameterType::kInteger,
     .default_text = "0",
     .help = "Time taken per tile, milliseconds",
     .min = 0,
     .max = 10000},
};

Result<std::unique_ptr<Visitor>> MakeCopyIntensity(const ParameterValues& values) {
  return std::unique_ptr<Visitor>(
      new CopyIntensity(static_cast<float>(values.Number("scale")), values.Integer("delay_ms")));
}

constexpr VisitorEntry kTable[] = {
    {"copy_intensity",
     "copies each point's intensity (times `scale`) into layer intensity_copy, taking `delay_ms` "
     "per tile",
     kCopyIntensityParameters, MakeCopyIntensity},
    {"quad_mesh",
     "both triangles of every quad with four returns, in mesh layer `mesh`",
     {},
     MakeQuadMesh},
};

}  // namespace

std::span<const VisitorEntry> TestVisitors() {
  return kTable;
}

}  // namespace asbuilt::testing
