// Construction of model features from data (seed 000 §5.3.2, Fig 11): a pipe from a fitted
// cylinder, an elbow from two pipes, a tee from two pipes, a reducer from two coaxial pipes, a
// flange from a plane and three points on its rim, a prism from a plane and a traced polygon.
//
// Owns: the geometry of each construction and its checks. Sizes come from the standards
// catalogue (algorithms/standards.hpp): a pipe snaps to the nearest outside diameter of either
// family; an elbow takes the standard bend radius of its size; a tee its centre-to-end; a reducer
// its end-to-end length; a flange its outside diameter and thickness. Connected parts share their
// ports exactly (§5.3.3): the pipes an elbow, tee or reducer joins are returned trimmed to its
// ports. Inputs and outputs are in one frame (the model's: the world frame), metres.
// Errors: a construction that cannot be made is kInvalidArgument naming what is missing or wrong
// ("the axes pass 41 mm apart", "no standard pipe within 3 mm of 171.4 mm"); nothing is changed.
// Thread-safety: pure functions.
#pragma once

#include <optional>
#include <span>
#include <string>

#include "algorithms/primitive.hpp"
#include "algorithms/standards.hpp"
#include "storage/feature.hpp"

namespace asbuilt {

struct ConstructOptions {
  // A fitted diameter takes a standard size within this many metres (either family).
  double snap_tolerance = 0.003;
  // A pipe whose diameter is no standard size is an error unless this is set (then it is kept
  // with its fitted diameter and no designation).
  bool allow_nonstandard = false;
  bool short_radius = false;  // elbows: ASME B16.9 short radius (1.0 D) instead of long (1.5 D)
  // Two axes meet when they pass within max(this, a tenth of the diameter) of each other.
  double axis_tolerance = 0.01;
  std::string flange_rating;  // "" = class 150 (ASME) / 10K (JIS)
};

// The standard size nearest `outer_diameter`, or kInvalidArgument "no standard pipe within T of
// D; nearest N (OD) at Δ".
Result<PipeSize> SnapPipeDiameter(const StandardsCatalogue& catalogue, double outer_diameter,
                                  double tolerance);

// A straight pipe along `cylinder`'s axis from axial_min to axial_max (metres from its
// axis_point along axis_dir: the extent of its points). REQUIRES: cylinder.type == kCylinder.
Result<Feature> PipeFromCylinder(const Primitive& cylinder, double axial_min, double axial_max,
                                 const StandardsCatalogue& catalogue,
                                 const ConstructOptions& options);

// An elbow joining pipes `a` and `b` (Fig 11a): their axes must meet (within the tolerance) at an
// angle, both of one size; the bend radius is the standard one of the size, the bend angle the
// angle between the axes, and both pipes are cut back (or extended) to the elbow's ports.
struct ElbowJoin {
  Feature elbow;
  PipeFeature a, b;  // the inputs trimmed to the elbow's ports (their other ends unchanged)
};
Result<ElbowJoin> ElbowFromPipes(const Feature& a, const Feature& b,
                                 const StandardsCatalogue& catalogue,
                                 const ConstructOptions& options);

// A tee where `branch`'s axis meets `run`'s at a right angle (Fig 11c; within 5°), inside the
// run: the run is cut into the part before the tee and the part after it (either may be absent
// when the tee sits at the run's end), the branch is cut back to the tee's branch port.
struct TeeJoin {
  Feature tee;
  std::optional<PipeFeature> run_before, run_after;
  PipeFeature branch;
};
Result<TeeJoin> TeeFromPipes(const Feature& run, const Feature& branch,
                             const StandardsCatalogue& catalogue, const ConstructOptions& options);

// A reducer between two coaxial pipes of different sizes (Fig 11d): concentric when their axes
// coincide, eccentric when they are offset by half the difference of the diameters; centred on
// the gap between the pipes' facing ends, of the standard end-to-end length; both pipes trimmed.
struct ReducerJoin {
  Feature reducer;
  PipeFeature large, small;
};
Result<ReducerJoin> ReducerFromPipes(const Feature& a, const Feature& b,
                                     const StandardsCatalogue& catalogue,
                                     const ConstructOptions& options);

// A flange from the plane of its face and three points on its rim (Fig 11b): the rim circle gives
// the centre and the outside diameter, which snaps to the nearest catalogue flange (its size then
// gives the bore and the thickness); the flange extends away from the side the plane was seen
// from. A weld-neck needs its hub, which the catalogue does not hold: `hub_diameter` and
// `hub_length` (else kInvalidArgument saying so).
struct FlangeRequest {
  FlangeKind kind = FlangeKind::kSlipOn;
  double hub_diameter = 0, hub_length = 0;
};
Result<Feature> FlangeFromPlaneAndRim(const Primitive& plane, std::span<const Vec3> rim,
                                      const FlangeRequest& request,
                                      const StandardsCatalogue& catalogue,
                                      const ConstructOptions& options);

// A prism from a polygon traced on a plane (Fig 10): the trace is projected on the plane, edges
// within `snap_degrees` of a right angle to the first edge are made exactly so (the closing
// vertex too when both its edges snap), and the polygon is swept by `thickness` away from the
// side the plane was seen from. kInvalidArgument for fewer than 3 vertices, a self-intersecting
// or zero-area polygon, or a thickness ≤ 0.
Result<Feature> PrismFromTrace(const Primitive& plane, std::span<const Vec3> trace,
                               double thickness, double snap_degrees);

}  // namespace asbuilt
