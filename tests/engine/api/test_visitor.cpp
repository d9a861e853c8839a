#include "tests/engine/api/test_visitor.hpp"

#include "engine/tile_context.hpp"

namespace asbuilt::testing {
namespace {

class CopyIntensity final : public Visitor {
 public:
  explicit CopyIntensity(float scale) : scale_(scale) {}
  std::string name() const override { return "copy_intensity"; }
  std::string parameters() const override { return "scale=" + std::to_string(scale_); }
  std::string output() const override { return "intensity_copy"; }
  int halo() const override { return 0; }
  Status Visit(TileContext& context) const override {
    const PointTile& points = context.points();
    std::vector<float> values(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
      values[i] = scale_ * static_cast<float>(points.intensity[i]) / 65535.0f;
    context.output().channels.push_back({"intensity", 1, std::move(values)});
    return Status::Ok();
  }

 private:
  float scale_;
};

Result<std::unique_ptr<Visitor>> MakeCopyIntensity(const VisitorParameters& parameters) {
  ASBUILT_RETURN_IF_ERROR(parameters.OnlyKeys({"scale"}));
  ASBUILT_ASSIGN_OR_RETURN(const double scale, parameters.Number("scale", 1, 0, 1000));
  return std::unique_ptr<Visitor>(new CopyIntensity(static_cast<float>(scale)));
}

constexpr VisitorEntry kTable[] = {
    {"copy_intensity", "copies each point's intensity (times `scale`) into layer intensity_copy",
     MakeCopyIntensity},
};

}  // namespace

std::span<const VisitorEntry> TestVisitors() {
  return kTable;
}

}  // namespace asbuilt::testing
