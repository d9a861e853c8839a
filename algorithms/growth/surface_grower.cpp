#include "algorithms/growth/surface_grower.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "storage/vec3.hpp"

namespace asbuilt {
namespace {

using vec3::Dot;

}  // namespace

SurfaceGrower::SurfaceGrower(GrowthNeighbourhood& neighbourhood, const GrowthRules& rules)
    : neighbourhood_(neighbourhood),
      rules_(rules),
      cos_angle_(std::cos(rules.angle_tolerance_degrees * std::numbers::pi / 180)) {}

GrowingRegion SurfaceGrower::Start(PrimitiveType type, std::uint32_t label,
                                   std::span<const SurfacePoint> members,
                                   std::span<const Vec3> points, std::span<const Vec3> normals,
                                   const FitResult& seed_fit) {
  GrowingRegion r;
  r.type = type;
  r.label = label;
  r.fit = seed_fit;
  r.seed_scale = seed_fit.scale;
  r.tolerance = std::max(rules_.distance_tolerance, 3 * seed_fit.scale);
  r.sample.cap = rules_.fit_sample;
  for (std::size_t i = 0; i < members.size(); ++i) {
    // Seed points off the seed's surface stay out (outliers inside the window).
    if (std::abs(SignedDistance(seed_fit.primitive, points[i])) > r.tolerance) continue;
    neighbourhood_.SetLabel(members[i], r.label);
    r.sample.Add(r.members.size(), points[i], normals[i]);
    r.members.push_back(members[i]);
  }
  return r;
}

void SurfaceGrower::Undo(GrowingRegion& r) {
  for (const SurfacePoint& m : r.members)
    if (neighbourhood_.Label(m) == r.label) neighbourhood_.SetLabel(m, 0);
  r.members.clear();
}

bool SurfaceGrower::OnSurface(const Primitive& surface, double tolerance,
                              const GrowthPoint& q) const {
  if (std::abs(SignedDistance(surface, q.position)) > tolerance) return false;
  return std::abs(Dot(q.normal, SurfaceNormal(surface, q.position))) >= cos_angle_;
}

Result<FitResult> SurfaceGrower::Refit(const GrowingRegion& r, bool final) const {
  FitOptions options;
  options.start = r.fit.primitive;
  if (final || r.sample.points.size() <= kTrackingSample) {
    options.max_iterations = final ? 100 : 30;
    return FitPrimitive(r.type, r.sample.points, r.sample.normals, options);
  }
  // Growth only tracks the surface: an even subset of the sample does (the final fit takes all).
  options.max_iterations = 30;
  const std::size_t stride = (r.sample.points.size() + kTrackingSample - 1) / kTrackingSample;
  std::vector<Vec3> points, normals;
  points.reserve(kTrackingSample);
  normals.reserve(kTrackingSample);
  for (std::size_t i = 0; i < r.sample.points.size(); i += stride) {
    points.push_back(r.sample.points[i]);
    normals.push_back(r.sample.normals[i]);
  }
  return FitPrimitive(r.type, points, normals, options);
}

void SurfaceGrower::RollBack(GrowingRegion& r, std::uint64_t size) {
  for (std::size_t i = size; i < r.members.size(); ++i)
    if (neighbourhood_.Label(r.members[i]) == r.label) neighbourhood_.SetLabel(r.members[i], 0);
  r.members.resize(size);
  r.sample.Truncate(size);
}

Status SurfaceGrower::Tell(PrimitiveType type, std::span<const SurfacePoint> members,
                           std::size_t from, bool restart, bool final) {
  if (!observer_ || !observer_->grown) return Status::Ok();
  told_.clear();
  for (std::size_t i = restart ? 0 : from; observer_->cells && i < members.size(); ++i) {
    ASBUILT_ASSIGN_OR_RETURN(const CellCoord cell, neighbourhood_.CellOf(members[i]));
    told_.push_back(cell);
  }
  const GrowthStep step{type, told_, restart, final, members.size()};
  if (!observer_->grown(step))
    return Status::Cancelled("the fit was cancelled while its region grew");
  return Status::Ok();
}

Status SurfaceGrower::Grow(GrowingRegion& r, std::uint64_t limit) {
  Primitive surface = r.fit.primitive;
  std::uint64_t last_fit = r.members.size();
  const double drift_scale = 1.5 * std::max(r.seed_scale, 0.0005);
  const std::uint64_t every = observer_ ? std::max<std::uint64_t>(observer_->every, 1) : 0;
  const auto tell = [&](bool restart) {
    const std::uint64_t from = r.shown;
    r.shown = r.members.size();
    return Tell(r.type, r.members, from, restart, false);
  };
  if (observer_) ASBUILT_RETURN_IF_ERROR(tell(true));  // the seed's members
  neighbourhood_.BeginAttempt();
  for (std::size_t head = 0; head < r.members.size() && r.members.size() < limit; ++head) {
    candidates_.clear();
    ASBUILT_RETURN_IF_ERROR(neighbourhood_.Expand(r.members[head], candidates_));
    for (const GrowthPoint& q : candidates_) {
      if (!OnSurface(surface, r.tolerance, q)) continue;
      neighbourhood_.SetLabel(q.point, r.label);
      r.sample.Add(r.members.size(), q.position, q.normal);
      r.members.push_back(q.point);
    }
    if (observer_ && r.members.size() >= r.shown + every) ASBUILT_RETURN_IF_ERROR(tell(false));
    if (r.members.size() < last_fit + last_fit / 2) continue;
    auto fit = Refit(r, false);
    if (fit.ok() && fit->scale > drift_scale && fit->scale > 1.5 * r.fit.scale) {
      // Outgrown (a tangent-continuous neighbour): back to the last good fit, and stop.
      RollBack(r, last_fit);
      r.drifted = true;
      if (observer_) ASBUILT_RETURN_IF_ERROR(tell(true));
      break;
    }
    if (fit.ok()) {
      surface = fit->primitive;
      r.fit = *fit;
      ++r.refits;
    }
    last_fit = r.members.size();
  }
  // The final fit, on the whole sample, from the last surface.
  if (r.sample.points.size() >= 3) {
    auto fit = Refit(r, true);
    if (fit.ok()) r.fit = *fit;
  }
  if (observer_ && r.members.size() > r.shown) ASBUILT_RETURN_IF_ERROR(tell(false));
  return Status::Ok();
}

}  // namespace asbuilt
