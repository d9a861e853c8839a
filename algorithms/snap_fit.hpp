// Snapping a fitted cylinder to a standard pipe size (seed 000 §5.2): fit with the radius free,
// find the standard outside diameter nearest to the fitted one, and refit with the radius fixed
// to it (one unknown fewer, so a steadier axis). Both fits are reported.
// Thread-safety: pure functions.
#pragma once

#include <optional>
#include <span>

#include "algorithms/primitive_fit.hpp"
#include "algorithms/standards.hpp"

namespace asbuilt {

struct SnapOptions {
  PipeFamily family = PipeFamily::kAsme;
  // A standard size is taken when its diameter is within this much (metres) of the fitted one,
  // widened by 6 σ of the fitted diameter. Neighbouring sizes of both families differ by more
  // than 10 mm, so the default cannot pick between two.
  double tolerance = 0.003;
};

struct SnappedFit {
  FitResult free;
  std::optional<PipeSize> standard;  // none: no size near enough (the free fit stands)
  std::optional<FitResult> snapped;  // the refit with radius = standard OD / 2
  // Always: the nearest size of the family and the tolerance the fit allowed (the option widened
  // by the fit's uncertainty), so a fit that snaps nothing can say how near it came.
  std::optional<PipeSize> nearest;
  double allowed = 0;  // metres of diameter
};

// REQUIRES as FitPrimitive for a cylinder (points with normals).
Result<SnappedFit> FitSnappedCylinder(std::span<const Vec3> points, std::span<const Vec3> normals,
                                      const SnapOptions& snap, const FitOptions& options = {});

}  // namespace asbuilt
