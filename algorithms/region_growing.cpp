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

// `auto` compares the types on regions of at most this many vertices.
constexpr std::uint64_t kAutoTrialVertices = 20000;

// Position and one-ring normal of a vertex.
struct Sample {
  Vec3 position{};
  Vec3 normal{};
  bool has_normal = false;
  std::vector<VertexHandle> ring;  // the mesh neighbours the normal came from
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
    s.ring = ring_;
    return s;
  }

 private:
  MeshView& view_;
  std::vector<VertexHandle> ring_;
  std::vector<Vec3> window_;
};

// The seed's vertices with their samples.
struct SeedSet {
  std::vector<VertexHandle> vertices;
  std::vector<Vec3> points, normals;
  std::vector<std::vector<VertexHandle>> rings;
};

// Seed fit with `type`, then growth (when asked) and the final fit.
Result<GrowResult> GrowTyped(RegionSampler& sampler, const SeedSet& seed, PrimitiveType type,
                             const GrowOptions& options) {
  GrowResult result;
  auto seed_fit = FitPrimitive(type, seed.points, seed.normals);
  if (!seed_fit.ok()) return seed_fit.status().WithContext("the seed");
  result.seed_fit = *seed_fit;
  result.fit = result.seed_fit;
  result.vertices = seed.vertices;
  result.distance_tolerance =
      options.distance_tolerance.value_or(std::max(0.003, 3 * result.seed_fit.scale));
  if (!options.grow) {
    if (options.snap && type == PrimitiveType::kCylinder) {
      ASBUILT_ASSIGN_OR_RETURN(result.snapped,
                               FitSnappedCylinder(seed.points, seed.normals, *options.snap));
    }
    return result;
  }
  const double cos_angle = std::cos(options.angle_tolerance_degrees * std::numbers::pi / 180);
  std::unordered_set<std::uint64_t> in_region, rejected;
  for (const VertexHandle& v : seed.vertices)
    in_region.insert(v.Key());
  std::vector<Vec3> points = seed.points, normals = seed.normals;
  // The frontier keeps each vertex's ring from its sample, so it is not asked for twice.
  std::deque<std::pair<VertexHandle, std::vector<VertexHandle>>> frontier;
  for (std::size_t i = 0; i < seed.vertices.size(); ++i)
    frontier.emplace_back(seed.vertices[i], seed.rings[i]);
  in_region.reserve(4 * seed.vertices.size());
  Primitive surface = result.seed_fit.primitive;
  std::size_t last_fit_size = points.size();
  const double drift_scale = 1.5 * std::max(result.seed_fit.scale, 0.0005);
  // The scale of the last good fit: range noise grows with the region's range (σ = a + b·r), so
  // drift is a jump between consecutive refits, not a slow rise from the seed's scale.
  double last_scale = result.seed_fit.scale;
  while (!frontier.empty() && result.vertices.size() < options.max_vertices) {
    const std::vector<VertexHandle> ring = std::move(frontier.front().second);
    frontier.pop_front();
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
      frontier.emplace_back(n, s.ring);
    }
    if (points.size() >= last_fit_size + last_fit_size / 2) {
      auto fit = FitPrimitive(type, points, normals);
      // A surface the region has outgrown: the residual scale jumps (a pipe running into its
      // elbow, a plane into a gently curved neighbour, both tangent at the seam). The region
      // falls back to what it was at the last good fit, and growth stops there.
      if (fit.ok() && fit->scale > drift_scale && fit->scale > 1.5 * last_scale) {
        result.vertices.resize(result.vertices.size() - (points.size() - last_fit_size));
        points.resize(last_fit_size);
        normals.resize(last_fit_size);
        result.drifted = true;
        break;
      }
      if (fit.ok()) {
        surface = fit->primitive;
        last_scale = fit->scale;
        ++result.refits;
      }
      last_fit_size = points.size();
    }
  }
  auto fit = FitPrimitive(type, points, normals);
  if (!fit.ok()) return fit.status().WithContext("the grown region");
  result.fit = *fit;
  if (options.snap && type == PrimitiveType::kCylinder) {
    ASBUILT_ASSIGN_OR_RETURN(result.snapped, FitSnappedCylinder(points, normals, *options.snap));
  }
  return result;
}

}  // namespace

Result<GrowResult> GrowRegion(MeshView& view, std::span<const CellCoord> seed_cells,
                              const GrowOptions& options) {
  RegionSampler sampler(view);
  SeedSet seed;
  std::unordered_set<std::uint64_t> seen;
  for (const CellCoord& cell : seed_cells) {
    ASBUILT_ASSIGN_OR_RETURN(const auto v, view.VertexAt(cell));
    if (!v || !seen.insert(v->Key()).second) continue;
    ASBUILT_ASSIGN_OR_RETURN(const Sample s, sampler.At(*v));
    seed.vertices.push_back(*v);
    seed.points.push_back(s.position);
    seed.normals.push_back(s.has_normal ? s.normal : Vec3{0, 0, 0});
    seed.rings.push_back(s.ring);
  }
  std::optional<GrowResult> best;
  if (options.type) {
    ASBUILT_ASSIGN_OR_RETURN(best, GrowTyped(sampler, seed, *options.type, options));
  } else {
    // auto: every type that fits most of the seed is grown; the largest region wins (the
    // simpler type on a tie). Without growth, the simplest type within 20 % of the best RMS.
    const PrimitiveType order[] = {PrimitiveType::kPlane, PrimitiveType::kCylinder,
                                   PrimitiveType::kSphere, PrimitiveType::kCone};
    // Candidates grow to a trial size only; the winner is then grown in full.
    GrowOptions trial = options;
    trial.max_vertices = std::min<std::uint64_t>(options.max_vertices, kAutoTrialVertices);
    // A curved type whose radius dwarfs the seed is a plane in disguise (a huge-radius cylinder
    // or cone bends a little to take in more noise): it is not a candidate.
    double seed_extent = 0;  // the farthest seed point from the first: within 2× the diameter
    const Vec3& first = seed.points.front();
    for (const Vec3& p : seed.points)
      seed_extent =
          std::max(seed_extent, std::hypot(p[0] - first[0], p[1] - first[1], p[2] - first[2]));
    std::vector<GrowResult> candidates;
    for (PrimitiveType type : order) {
      auto grown = GrowTyped(sampler, seed, type, trial);
      if (!grown.ok() || grown->seed_fit.inliers < seed.points.size() / 2) continue;
      const Primitive& p = grown->seed_fit.primitive;
      const double radius = std::max(p.radius, p.major_radius);
      if (type != PrimitiveType::kPlane && radius > 20 * std::max(seed_extent, 1e-3)) continue;
      candidates.push_back(std::move(grown).value());
    }
    if (candidates.empty()) return Status::InvalidArgument("no surface type fits the seed");
    double best_rms = INFINITY;
    for (const GrowResult& c : candidates)
      best_rms = std::min(best_rms, c.seed_fit.rms);
    for (GrowResult& c : candidates) {
      // Sizes count up to the trial cap: every type that reaches it ties (growth may overshoot
      // the cap by a ring).
      auto size = [&](const GrowResult& g) {
        return std::min<std::uint64_t>(g.vertices.size(), trial.max_vertices);
      };
      // A more complex type must grow a tenth more to win over a simpler one.
      const bool better = options.grow ? (!best || size(c) > size(*best) + size(*best) / 10)
                                       : (!best && c.seed_fit.rms <= 1.2 * best_rms);
      if (better) best = std::move(c);
    }
    if (options.grow && best->vertices.size() >= trial.max_vertices &&
        trial.max_vertices < options.max_vertices) {
      ASBUILT_ASSIGN_OR_RETURN(best, GrowTyped(sampler, seed, best->fit.primitive.type, options));
    }
  }
  best->tiles = view.TouchedTiles();
  return std::move(*best);
}

}  // namespace asbuilt
