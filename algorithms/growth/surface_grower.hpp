// SurfaceGrower: the one region-growing algorithm of base surfaces (seed 000 §4.3, Fig. 9: fit a
// surface to the seed's points, then take in the adjacent points that lie on it), over any
// GrowthNeighbourhood (neighbourhood.hpp) — the scan lattice with stored normals for automatic
// detection (algorithms/detect.hpp) and seeded fits, the grid mesh with one-ring normals where a
// scan has no normals.
//
// Owns: a region (GrowingRegion: members in growth order, its uniform fit sample, its surface)
// and the rules of its growth:
//   - Acceptance: a neighbour joins when it lies within the distance tolerance of the current
//     surface (at least `distance_tolerance`, 3 × the seed fit's robust scale when larger) and
//     its normal within the angle tolerance of the surface normal at it (either sign). A fixture,
//     a flange or an occluding object breaks one or the other, so the region stops there; pieces
//     behind it stay separate regions of the same surface (the paper's Fig. 9). Seed points off
//     the seed's surface stay out (outliers inside the seed).
//   - Growth is breadth-first: the member list is the queue, so a region grows evenly round its
//     seed and a roll-back to an earlier size is a truncation.
//   - Refits whenever the region has grown by half since the last one, warm-started from the
//     current surface (algorithms/primitive_fit.hpp FitOptions::start), on an even subset of
//     4000 points of the region's uniform sample (FitSample, at most fit_sample points): growth
//     only tracks the surface, and cold fits on every point took half of mesh growth's time
//     (the bench pipe's 828 k vertices: 8.4–10.1 s before, 4.7–4.9 s after, same run).
//   - Drift, the one rule: a refit whose robust scale exceeds 1.5 × the last good fit's (and 1.5
//     × max(the seed's, 0.5 mm)) means the region has run onto a tangent-continuous neighbour (a
//     pipe into its elbow, a plane into a gently curved wall): it rolls back to its size at the
//     last good fit and stops (`drifted`). A jump between refits rather than a rise above the
//     seed's scale, because range noise grows with range (σ = a + b·r) as a region reaches
//     farther.
//   - A final fit on the whole sample, warm-started from the last surface.
//   - Observed (growth_observer.hpp) when an observer is set: the seed's region, every
//     `every` members added, a roll-back, the region after its final fit; the observer may stop
//     the growth (kCancelled). Nothing of the growth depends on it.
//   - Type selection by trial growth (TrialBeats): where several surface types are grown from
//     one seed to a trial size, a more complex type wins by a tenth more points, or, on as many
//     points, by a clearly lower residual scale (under 0.8 ×): a small object grown whole by
//     both, or a large one where both reached the trial size — a plane strip runs along a pipe as
//     far as the cylinder does, but a few millimetres of sagitta inflate its scale.
// Memory: 8 bytes per member plus the sample (56 bytes per sampled point).
// Thread-safety: one thread per grower (and per neighbourhood).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "algorithms/growth/fit_sample.hpp"
#include "algorithms/growth/growth_observer.hpp"
#include "algorithms/growth/neighbourhood.hpp"
#include "algorithms/primitive_fit.hpp"

namespace asbuilt {

// Whether a trial region of `size` points and final robust scale `scale`, of a more complex type,
// beats the best so far (see the header).
inline bool TrialBeats(std::uint64_t size, double scale, std::uint64_t best_size,
                       double best_scale) {
  return size > best_size + best_size / 10 ||
         (size * 10 >= best_size * 9 && scale < 0.8 * best_scale);
}

struct GrowthRules {
  double distance_tolerance = 0.004;  // metres, at least; 3 × the seed's robust scale when larger
  double angle_tolerance_degrees = 15;
  std::size_t fit_sample = 20'000;
};

struct GrowingRegion {
  PrimitiveType type = PrimitiveType::kPlane;
  std::uint32_t label = 0;
  FitResult fit;  // the current surface: the seed's, then the last refit's
  double tolerance = 0, seed_scale = 0;
  std::vector<SurfacePoint> members;  // in the order grown
  FitSample sample;
  int refits = 0;
  bool drifted = false;
  std::uint64_t shown = 0;  // members told to the observer
};

class SurfaceGrower {
 public:
  // REQUIRES: `neighbourhood` outlives the grower.
  SurfaceGrower(GrowthNeighbourhood& neighbourhood, const GrowthRules& rules);

  // A region of `type` labelled `label` from the seed points within the tolerance of `seed_fit`.
  // REQUIRES: members, points and normals of equal length, the members unlabelled, label > 0.
  GrowingRegion Start(PrimitiveType type, std::uint32_t label,
                      std::span<const SurfacePoint> members, std::span<const Vec3> points,
                      std::span<const Vec3> normals, const FitResult& seed_fit);
  // Grows `r` breadth-first until no neighbour joins, it drifts, or it holds `limit` points
  // (checked once per member expanded), then fits it on its whole sample. Errors of the
  // neighbourhood.
  Status Grow(GrowingRegion& r, std::uint64_t limit);
  // Unlabels the region's points and empties it.
  void Undo(GrowingRegion& r);
  // Tells `observer` (nullptr: nobody; outlives the grower) of the regions grown from here on.
  void Observe(const GrowthObserver* observer) { observer_ = observer; }
  // Tells the observer the cells of `members` from `from` (all with `restart`) as a step of a
  // region of `type`. kCancelled when it says stop; errors of the neighbourhood.
  Status Tell(PrimitiveType type, std::span<const SurfacePoint> members, std::size_t from,
              bool restart, bool final);

 private:
  bool OnSurface(const Primitive& surface, double tolerance, const GrowthPoint& q) const;
  // Refits from the region's surface: `final` on the whole sample, else on at most
  // kTrackingSample points of it.
  Result<FitResult> Refit(const GrowingRegion& r, bool final) const;
  // Back to the first `size` members (the last good fit's), unlabelling the rest.
  void RollBack(GrowingRegion& r, std::uint64_t size);
  static constexpr std::size_t kTrackingSample = 4000;

  GrowthNeighbourhood& neighbourhood_;
  GrowthRules rules_;
  double cos_angle_ = 1;
  std::vector<GrowthPoint> candidates_;
  const GrowthObserver* observer_ = nullptr;
  std::vector<CellCoord> told_;  // the cells of the last step
};

}  // namespace asbuilt
