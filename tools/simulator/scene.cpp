#include "tools/simulator/scene.hpp"

#include <algorithm>
#include <cmath>

namespace asbuilt::sim {
namespace {

template <typename... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
template <typename... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

constexpr double kDegree = kPi / 180.0;

}  // namespace

Status PrepareShape(Shape& shape) {
  return std::visit([](auto& s) { return s.Prepare(); }, shape);
}

bool IntersectShape(const Shape& shape, const Ray& ray, double tmin, double tmax, Hit& hit) {
  return std::visit([&](const auto& s) { return s.Intersect(ray, tmin, tmax, hit); }, shape);
}

std::optional<Aabb> ShapeBounds(const Shape& shape) {
  return std::visit(
      Overloaded{[](const PlaneShape&) -> std::optional<Aabb> { return std::nullopt; },
                 [](const auto& s) -> std::optional<Aabb> { return s.Bounds(); }},
      shape);
}

const char* ShapeTypeName(const Shape& shape) {
  return std::visit(
      Overloaded{[](const PlaneShape&) { return "plane"; },
                 [](const RectangleShape&) { return "rectangle"; },
                 [](const PolygonShape&) { return "polygon"; },
                 [](const BoxShape&) { return "box"; }, [](const SphereShape&) { return "sphere"; },
                 [](const CylinderShape&) { return "cylinder"; },
                 [](const ConeShape&) { return "cone"; }, [](const TorusShape&) { return "torus"; },
                 [](const HeightFieldShape&) { return "heightfield"; },
                 [](const PrismShape&) { return "prism"; }},
      shape);
}

Status ScannerSettings::Validate() const {
  if (columns < 1 || rows < 1) return Status::BadInput("grid needs at least 1 column and 1 row");
  if (Cells() > (std::uint64_t{1} << 32))
    return Status::BadInput("grid of " + std::to_string(Cells()) +
                            " cells exceeds the 2^32 cells of one scan");
  const double az = azimuth_end_deg - azimuth_start_deg;
  if (!(az > 0 && az <= 360)) return Status::BadInput("azimuth_deg must span (0°, 360°]");
  if (!(zenith_start_deg >= 0 && zenith_end_deg <= 180 && zenith_start_deg < zenith_end_deg))
    return Status::BadInput("zenith_deg must satisfy 0 <= start < end <= 180");
  if (!(min_range_m >= 0 && max_range_m > min_range_m))
    return Status::BadInput("ranges must satisfy 0 <= min_range_m < max_range_m");
  if (!(range_noise_a_m >= 0 && range_noise_b >= 0 && intensity_noise >= 0))
    return Status::BadInput("noise parameters must be non-negative");
  if (!(outlier_probability >= 0 && outlier_probability <= 1 && mixed_pixel_probability >= 0 &&
        mixed_pixel_probability <= 1))
    return Status::BadInput("probabilities must lie in [0, 1]");
  if (!(mixed_pixel_min_gap_m >= 0)) return Status::BadInput("mixed_pixel_min_gap_m must be >= 0");
  if (!(intensity_reference_range_m > 0))
    return Status::BadInput("intensity_reference_range_m must be positive");
  return Status::Ok();
}

double ScannerSettings::AzimuthStepRad() const {
  return (azimuth_end_deg - azimuth_start_deg) * kDegree / columns;
}

double ScannerSettings::ZenithStepRad() const {
  return (zenith_end_deg - zenith_start_deg) * kDegree / rows;
}

bool ScannerSettings::FullCircle() const {
  return std::abs(azimuth_end_deg - azimuth_start_deg - 360.0) < 1e-9;
}

Result<std::vector<Station>> PlaceStations(const Scene& scene, int count,
                                           const ScannerSettings& settings) {
  if (count < 1) return Status::InvalidArgument("the station count must be at least 1");
  std::vector<Station> stations;
  if (static_cast<std::size_t>(count) <= scene.stations.size()) {
    stations.assign(scene.stations.begin(), scene.stations.begin() + count);
    return stations;
  }
  if (!scene.station_area)
    return Status::InvalidArgument(
        "scene '" + scene.name + "' has " + std::to_string(scene.stations.size()) +
        " stations and no station_area to place " + std::to_string(count));
  const StationArea& area = *scene.station_area;
  const Vec2 extent = (area.max - area.min).cwiseMax(1e-9);
  // Lattice with about square cells: nx/ny ≈ extent.x/extent.y and nx·ny ≥ count.
  int nx = std::max(1, static_cast<int>(std::ceil(std::sqrt(count * extent.x() / extent.y()))));
  nx = std::min(nx, count);
  const int ny = (count + nx - 1) / nx;
  for (int k = 0; k < count; ++k) {
    const int ix = k % nx, iy = k / nx;
    Station station;
    station.name = scene.name + "-" + std::to_string(k);
    station.position = Vec3(area.min.x() + (ix + 0.5) * extent.x() / nx,
                            area.min.y() + (iy + 0.5) * extent.y() / ny, area.height);
    station.rotation = AxisAngleRotation(Vec3::UnitZ(), std::fmod(23.0 * k, 360.0) * kDegree);
    station.scanner = settings;
    stations.push_back(std::move(station));
  }
  return stations;
}

Result<std::vector<Station>> PlaceStationsAround(const Scene& scene, int count,
                                                 const ScannerSettings& settings, double margin_m) {
  if (count < 1) return Status::InvalidArgument("the station count must be at least 1");
  Aabb box;
  for (const SceneObject& object : scene.objects)
    if (const auto bounds = ShapeBounds(object.shape)) {
      box.Extend(bounds->min);
      box.Extend(bounds->max);
    }
  if (!(box.min.x() <= box.max.x()))
    return Status::InvalidArgument("scene '" + scene.name +
                                   "' has no bounded object to place stations around");
  const Vec2 centre = 0.5 * (box.min + box.max).head<2>();
  const double radius = 0.5 * (box.max - box.min).head<2>().norm() + margin_m;
  const double height = scene.station_area ? scene.station_area->height : 1.6;
  std::vector<Station> stations;
  for (int k = 0; k < count; ++k) {
    const double angle = -0.5 * kPi + 2 * kPi * k / count;  // from −y, anticlockwise
    Station station;
    station.name = scene.name + "-around-" + std::to_string(k);
    station.position =
        Vec3(centre.x() + radius * std::cos(angle), centre.y() + radius * std::sin(angle), height);
    station.rotation = AxisAngleRotation(Vec3::UnitZ(), std::fmod(23.0 * k, 360.0) * kDegree);
    station.scanner = settings;
    stations.push_back(std::move(station));
  }
  return stations;
}

}  // namespace asbuilt::sim
