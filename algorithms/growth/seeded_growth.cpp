#include "algorithms/growth/seeded_growth.hpp"

#include <algorithm>
#include <cmath>

namespace asbuilt {
namespace {

// `auto` compares the types on regions of at most this many points.
constexpr std::uint64_t kAutoTrialPoints = 20000;
// The one region of a seeded growth.
constexpr std::uint32_t kRegionLabel = 1;

struct Candidate {
  PrimitiveType type = PrimitiveType::kPlane;
  SeededGrowth growth;
  FitSample sample;  // for the snap
};

// Fits `type` to the seed and grows it up to `limit` points (0: the final fit only). A trial
// (`undo`) leaves its points free for the next type.
Result<Candidate> GrowTyped(SurfaceGrower& grower, const GrowthSeed& seed, PrimitiveType type,
                            std::uint64_t limit, bool undo) {
  auto seed_fit = FitPrimitive(type, seed.points, seed.normals);
  if (!seed_fit.ok()) return seed_fit.status().WithContext("the seed");
  GrowingRegion r =
      grower.Start(type, kRegionLabel, seed.members, seed.points, seed.normals, *seed_fit);
  ASBUILT_RETURN_IF_ERROR(grower.Grow(r, limit));
  Candidate c;
  c.type = type;
  c.growth.seed_fit = *seed_fit;
  c.growth.fit = r.fit;
  c.growth.refits = r.refits;
  c.growth.drifted = r.drifted;
  c.growth.distance_tolerance = r.tolerance;
  c.sample = std::move(r.sample);
  if (undo) {
    c.growth.points = r.members;
    grower.Undo(r);
  } else {
    c.growth.points = std::move(r.members);
  }
  return c;
}

// The farthest seed point from the first: the seed's size, within twice its diameter.
double SeedExtent(const GrowthSeed& seed) {
  double extent = 0;
  const Vec3& first = seed.points.front();
  for (const Vec3& p : seed.points)
    extent = std::max(extent, std::hypot(p[0] - first[0], p[1] - first[1], p[2] - first[2]));
  return extent;
}

// `auto`: every type that fits most of the seed grows to the trial size; the largest region wins
// (see the header).
Result<Candidate> GrowAuto(SurfaceGrower& grower, const GrowthSeed& seed,
                           const SeededGrowthOptions& options) {
  const PrimitiveType order[] = {PrimitiveType::kPlane, PrimitiveType::kCylinder,
                                 PrimitiveType::kSphere, PrimitiveType::kCone};
  const std::uint64_t trial =
      options.grow ? std::min<std::uint64_t>(options.max_points, kAutoTrialPoints) : 0;
  const double extent = SeedExtent(seed);
  std::vector<Candidate> candidates;
  for (PrimitiveType type : order) {
    auto grown = GrowTyped(grower, seed, type, trial, true);
    if (!grown.ok() || grown->growth.seed_fit.inliers < seed.points.size() / 2) continue;
    const Primitive& p = grown->growth.seed_fit.primitive;
    const double radius = std::max(p.radius, p.major_radius);
    if (type != PrimitiveType::kPlane && radius > 20 * std::max(extent, 1e-3)) continue;
    candidates.push_back(std::move(grown).value());
  }
  if (candidates.empty()) return Status::InvalidArgument("no surface type fits the seed");
  double best_rms = INFINITY;
  for (const Candidate& c : candidates)
    best_rms = std::min(best_rms, c.growth.seed_fit.rms);
  // Sizes count up to the trial cap: every type that reaches it ties (growth may overshoot the
  // cap by a ring).
  auto size = [&](const Candidate& c) {
    return std::min<std::uint64_t>(c.growth.points.size(), trial);
  };
  std::optional<Candidate> best;
  for (Candidate& c : candidates) {
    const bool better = options.grow ? (!best || TrialBeats(size(c), c.growth.fit.scale,
                                                            size(*best), best->growth.fit.scale))
                                     : (!best && c.growth.seed_fit.rms <= 1.2 * best_rms);
    if (better) best = std::move(c);
  }
  if (options.grow && best->growth.points.size() >= trial && trial < options.max_points)
    return GrowTyped(grower, seed, best->type, options.max_points, false);
  return std::move(*best);
}

// Where the sampled points end along the axis of `surface` (cylinders and cones only). The sample
// takes every stride-th member in growth order, so its ends lie within a stride of the region's.
std::optional<std::array<double, 2>> AxialExtent(const Primitive& surface,
                                                 const std::vector<Vec3>& points) {
  if (surface.type != PrimitiveType::kCylinder && surface.type != PrimitiveType::kCone)
    return std::nullopt;
  if (points.empty()) return std::nullopt;
  std::array<double, 2> extent{INFINITY, -INFINITY};
  for (const Vec3& p : points) {
    double h = 0;
    for (int k = 0; k < 3; ++k)
      h += (p[k] - surface.axis_point[k]) * surface.axis_dir[k];
    extent[0] = std::min(extent[0], h);
    extent[1] = std::max(extent[1], h);
  }
  return extent;
}

}  // namespace

Result<SeededGrowth> GrowFromSeed(GrowthNeighbourhood& neighbourhood,
                                  std::span<const CellCoord> seed_cells,
                                  const SeededGrowthOptions& options) {
  GrowthSeed seed;
  ASBUILT_RETURN_IF_ERROR(neighbourhood.SeedPoints(seed_cells, seed));
  if (seed.members.empty())
    return Status::InvalidArgument("the seed holds no usable point (no returns, or no normals)");
  SurfaceGrower grower(neighbourhood, options.rules);
  grower.Observe(options.observer);
  Candidate grown;
  if (options.type) {
    ASBUILT_ASSIGN_OR_RETURN(grown, GrowTyped(grower, seed, *options.type,
                                              options.grow ? options.max_points : 0, false));
  } else {
    ASBUILT_ASSIGN_OR_RETURN(grown, GrowAuto(grower, seed, options));
  }
  if (options.snap && grown.type == PrimitiveType::kCylinder) {
    ASBUILT_ASSIGN_OR_RETURN(
        grown.growth.snapped,
        FitSnappedCylinder(grown.sample.points, grown.sample.normals, *options.snap));
  }
  const SeededGrowth& g = grown.growth;
  const FitResult& final_fit = g.snapped && g.snapped->snapped ? *g.snapped->snapped : g.fit;
  grown.growth.axial_extent = AxialExtent(final_fit.primitive, grown.sample.points);
  // `auto`'s winner may be a trial undone since: the region returned is told whole.
  ASBUILT_RETURN_IF_ERROR(
      grower.Tell(final_fit.primitive.type, grown.growth.points, 0, true, true));
  return std::move(grown.growth);
}

}  // namespace asbuilt
