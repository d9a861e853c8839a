#include "algorithms/region_growing.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <numbers>
#include <unordered_set>

#include "algorithms/normals.hpp"

namespace asbuilt {
namespace {

double Dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// Position and one-ring normal of a vertex.
struct Sample {
  Vec3 position{};
  Vec3 normal{};
  bool has_normal = false;
};

class RegionSampler {
 public:
  explicit RegionSampler(MeshView& view) : view_(view) {}
  Result<Sample> At(VertexHandle v) {
    Sample s;
    ASBUILT_ASSIGN_OR_RETURN(s.position, view_.Position(v));
    ASBUILT_RETURN_IF_ERROR(view_.Neighbours(v, ring_));
    window_.clear();
    window_.push_back(s.position);
    for (const VertexHandle& n : ring_) {
      ASBUILT_ASSIGN_OR_RETURN(const Vec3 p, view_.Position(n));
      window_.push_back(p);
    }
    const NormalEstimate estimate = EstimateNormal(window_, s.position, {0, 0, 0});
    s.normal = estimate.normal;
    s.has_normal = estimate.estimated;
    return s;
  }

 private:
  MeshView& view_;
  std::vector<VertexHandle> ring_;
  std::vector<Vec3> window_;
};

Result<FitResult> FitSet(PrimitiveType type, const std::vector<Vec3>& points,
                         const std::vector<Vec3>& normals) {
  return FitPrimitive(type, points, normals);
}

// `auto`: the simplest type whose RMS is within 20 % of the best.
Result<std::pair<PrimitiveType, FitResult>> FitAuto(const std::vector<Vec3>& points,
                                                    const std::vector<Vec3>& normals) {
  const PrimitiveType order[] = {PrimitiveType::kPlane, PrimitiveType::kSphere,
                                 PrimitiveType::kCylinder, PrimitiveType::kCone};
  std::vector<std::pair<PrimitiveType, FitResult>> fits;
  for (PrimitiveType type : order) {
    auto fit = FitSet(type, points, normals);
    if (fit.ok() && fit->inliers >= points.size() / 2) fits.emplace_back(type, *fit);
  }
  if (fits.empty()) return Status::InvalidArgument("no surface type fits the seed");
  double best = INFINITY;
  for (const auto& [type, fit] : fits)
    best = std::min(best, fit.rms);
  for (const auto& candidate : fits)
    if (candidate.second.rms <= 1.2 * best) return candidate;
  return fits.front();
}

}  // namespace

Result<GrowResult> GrowRegion(MeshView& view, std::span<const CellCoord> seed,
                              const GrowOptions& options) {
  RegionSampler sampler(view);
  GrowResult result;
  std::unordered_set<std::uint64_t> in_region, rejected;
  std::vector<Vec3> points, normals;
  std::deque<VertexHandle> frontier;
  for (const CellCoord& cell : seed) {
    ASBUILT_ASSIGN_OR_RETURN(const auto v, view.VertexAt(cell));
    if (!v || !in_region.insert(v->Key()).second) continue;
    ASBUILT_ASSIGN_OR_RETURN(const Sample s, sampler.At(*v));
    result.vertices.push_back(*v);
    points.push_back(s.position);
    normals.push_back(s.has_normal ? s.normal : Vec3{0, 0, 0});
    frontier.push_back(*v);
  }
  PrimitiveType type = PrimitiveType::kPlane;
  if (options.type) {
    type = *options.type;
    auto fit = FitSet(type, points, normals);
    if (!fit.ok()) return fit.status().WithContext("the seed");
    result.seed_fit = *fit;
  } else {
    auto fit = FitAuto(points, normals);
    if (!fit.ok()) return fit.status().WithContext("the seed");
    type = fit->first;
    result.seed_fit = fit->second;
  }
  result.fit = result.seed_fit;
  result.distance_tolerance =
      options.distance_tolerance.value_or(std::max(0.003, 3 * result.seed_fit.scale));
  const double cos_angle = std::cos(options.angle_tolerance_degrees * std::numbers::pi / 180);
  if (options.grow) {
    Primitive surface = result.seed_fit.primitive;
    std::size_t last_fit_size = points.size();
    while (!frontier.empty() && result.vertices.size() < options.max_vertices) {
      const VertexHandle v = frontier.front();
      frontier.pop_front();
      std::vector<VertexHandle> ring;
      ASBUILT_RETURN_IF_ERROR(view.Neighbours(v, ring));
      for (const VertexHandle& n : ring) {
        if (in_region.count(n.Key()) || rejected.count(n.Key())) continue;
        ASBUILT_ASSIGN_OR_RETURN(const Sample s, sampler.At(n));
        const Vec3 surface_normal = SurfaceNormal(surface, s.position);
        const bool on_surface =
            std::abs(SignedDistance(surface, s.position)) <= result.distance_tolerance &&
            s.has_normal && std::abs(Dot(s.normal, surface_normal)) >= cos_angle;
        if (!on_surface) {
          rejected.insert(n.Key());  // checked against this surface; refits do not revisit
          continue;
        }
        in_region.insert(n.Key());
        result.vertices.push_back(n);
        points.push_back(s.position);
        normals.push_back(s.normal);
        frontier.push_back(n);
      }
      if (points.size() >= last_fit_size + last_fit_size / 2) {
        auto fit = FitSet(type, points, normals);
        if (fit.ok()) {
          surface = fit->primitive;
          ++result.refits;
        }
        last_fit_size = points.size();
      }
    }
    auto fit = FitSet(type, points, normals);
    if (!fit.ok()) return fit.status().WithContext("the grown region");
    result.fit = *fit;
  }
  if (options.snap && type == PrimitiveType::kCylinder) {
    ASBUILT_ASSIGN_OR_RETURN(result.snapped, FitSnappedCylinder(points, normals, *options.snap));
  }
  result.tiles = view.TouchedTiles();
  return result;
}

}  // namespace asbuilt
