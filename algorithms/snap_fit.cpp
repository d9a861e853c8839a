#include "algorithms/snap_fit.hpp"

#include <cmath>

namespace asbuilt {

Result<SnappedFit> FitSnappedCylinder(std::span<const Vec3> points, std::span<const Vec3> normals,
                                      const SnapOptions& snap, const FitOptions& options) {
  SnappedFit result;
  FitOptions free_options = options;
  free_options.fixed_radius.reset();
  ASBUILT_ASSIGN_OR_RETURN(result.free,
                           FitPrimitive(PrimitiveType::kCylinder, points, normals, free_options));
  ASBUILT_ASSIGN_OR_RETURN(const StandardsCatalogue* catalogue, Standards());
  const double diameter = 2 * result.free.primitive.radius;
  const double tolerance = snap.tolerance + 6 * 2 * result.free.uncertainty.radius;
  result.allowed = tolerance;
  result.nearest = NearestPipe(catalogue->Pipes(snap.family), diameter, INFINITY);
  result.standard = NearestPipe(catalogue->Pipes(snap.family), diameter, tolerance);
  if (!result.standard) return result;
  FitOptions fixed = options;
  fixed.fixed_radius = result.standard->outer_diameter / 2;
  ASBUILT_ASSIGN_OR_RETURN(result.snapped,
                           FitPrimitive(PrimitiveType::kCylinder, points, normals, fixed));
  return result;
}

}  // namespace asbuilt
