// Fitting a base surface (seed 000 §4.3, §5.2) to a point set: plane, cylinder, cone, sphere,
// torus.
//
// Owns: the initial estimates and the robust nonlinear least squares on geometric distances.
//   - Initialisation: plane by PCA; sphere algebraically (x² + y² + z² + Dx + Ey + Fz + G = 0);
//     cylinder axis from the normals (the eigenvector of Σ n nᵀ with the smallest eigenvalue: a
//     cylinder's normals are perpendicular to its axis) and a Kåsa circle fit in the plane across
//     it; cone from that cylinder and a line fit of radius against height; torus from that
//     cylinder's radius (the tube's) and a circle fit to the tube-centre points p − r·n.
//   - Refinement: Levenberg–Marquardt on the geometric distances (primitive.hpp) in a minimal
//     parameterisation (axes turned by two small angles in their orthogonal basis, axis points
//     moved across the axis only), analytic Jacobians, inside an IRLS loop with Tukey's bi-weight
//     (seed 000 eq. 4.2, c = 4.685 × the MAD scale of the residuals) so outliers and points of
//     neighbouring surfaces lose their weight.
//   - Uncertainty: the parameter covariance σ²(JᵀWJ)⁻¹ at the solution (σ² the weighted residual
//     variance), reported as standard deviations of position, direction, radii and angle.
// A fixed radius (snapping to a standard size, §5.2) removes that unknown from a cylinder fit.
// Worst case: O(N) memory for the residuals; each LM iteration is O(N · p²), p ≤ 7.
// Thread-safety: pure functions.
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "algorithms/primitive.hpp"
#include "storage/status.hpp"

namespace asbuilt {

struct FitOptions {
  bool robust = true;                    // Tukey IRLS; false = plain least squares
  int max_iterations = 100;              // LM iterations in all
  std::optional<double> fixed_radius;    // cylinder only: fit with this radius
  double inlier_threshold_sigmas = 2.5;  // inliers: |distance| ≤ this × the robust scale
  // Refine from this surface (of the fitted type) instead of the initial estimate: a refit of a
  // growing region, whose surface moves little, skips the initialisation's hypotheses.
  std::optional<Primitive> start;
};

// One standard deviation of each estimated quantity (zero where not estimated).
struct FitUncertainty {
  double position = 0;   // metres: plane offset, axis point across the axis, or centre
  double direction = 0;  // radians: plane normal or axis direction
  double radius = 0;     // metres: cylinder/cone/sphere radius, torus major radius
  double minor_radius = 0;
  double half_angle = 0;  // radians
};

struct FitResult {
  Primitive primitive;
  double rms = 0;    // metres, over the inliers
  double scale = 0;  // robust scale of the residuals at the solution (MAD)
  std::uint64_t inliers = 0;
  FitUncertainty uncertainty;
  int iterations = 0;
  bool converged = false;
};

// Fits `type` to `points`. `normals` (unit, one per point, any sign) are needed by cylinder, cone
// and torus initialisation and may be empty for plane and sphere, and for any type with a
// `start` of that type (which skips the initialisation). kInvalidArgument for too few
// points (fewer than 3 for a plane, 4 sphere, 5 cylinder, 6 cone, 7 torus), missing normals, a
// fixed radius on another type, or a degenerate set (all points on a line or at one place).
Result<FitResult> FitPrimitive(PrimitiveType type, std::span<const Vec3> points,
                               std::span<const Vec3> normals, const FitOptions& options = {});

}  // namespace asbuilt
