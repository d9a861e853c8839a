// Synthetic scan points about a pipe line along x (y = 0, height z) for the automatic modelling's
// tests: bands of a pipe's surface or a flange's rim as a station sees them, faces across the
// axis, the point query the modelling asks, and detected cylinders along the line or between two
// points.
// Thread-safety: plain functions; PointsInBoxOf's query reads the vector it was given.
#pragma once

#include <cstdint>
#include <vector>

#include "algorithms/model/construct/model_input.hpp"
#include "storage/feature.hpp"

namespace asbuilt::testing {

constexpr double kPi = 3.141592653589793;
constexpr double kBelow0 = -2.6, kBelow1 = -0.6;  // the sector a station below sees, radians

// Points about the line at `radius`, every `step` along x over [x0, x1] and every `step` metres of
// arc over the angles [a0, a1] (radians), with a deterministic ±1 mm radial jitter.
void AddBand(std::vector<Vec3>& points, double radius, double x0, double x1, double a0, double a1,
             double step, double z);

// A flat face across the line at x, the annulus [r0, r1] over the angles [a0, a1].
void AddFace(std::vector<Vec3>& points, double x, double r0, double r1, double a0, double a1,
             double z);

// One point about the line at x, `radius` from it, `angle` round it.
Vec3 PointAbout(double x, double radius, double angle, double z);

// The archive's point query over `points` (kept by reference: it must outlive the query).
PointsInBox PointsInBoxOf(const std::vector<Vec3>& points);

// A detected cylinder of outside diameter `od` along x over [x0, x1], its axis through
// (x0, 0, z + z_offset) (an eccentric reducer's other pipe is offset).
ModelInputPrimitive AlongX(std::uint32_t label, double x0, double x1, double od, double z,
                           double z_offset = 0);

// A detected cylinder of outside diameter `od` from `a` to `b`: its axis through `a` towards `b`,
// its extent 0 … |b − a| along it.
ModelInputPrimitive CylinderBetween(std::uint32_t scan, std::uint32_t label, const Vec3& a,
                                    const Vec3& b, double od, std::uint64_t points);

}  // namespace asbuilt::testing
