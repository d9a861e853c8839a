// The automatic modelling's input: detected primitives in the world frame (with their pieces'
// boxes), and the scan points in a world box as the searches of the points ask for them.
// Thread-safety: value types; a PointsInBox is called from one thread at a time.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "algorithms/primitive.hpp"

namespace asbuilt {

// One grown region of a detected primitive: its box in the world frame (bounding the scanner
// frame's box moved by the pose) and its points.
struct ModelInputPiece {
  Vec3 box_min{}, box_max{};
  std::uint64_t points = 0;
};

// A detected primitive in the world frame.
struct ModelInputPrimitive {
  std::uint32_t scan_id = 0, label = 0;  // the scan and the primitive's id in its labels layer
  Primitive surface;
  double axial_min = 0, axial_max = 0;  // cylinders and cones: extent of the points on the axis
  std::uint64_t points = 0;
  std::vector<ModelInputPiece> pieces;  // the steel search's strips come from planes' pieces
};

// The scan points (world frame, every scan's) inside a world-frame box: what the flange search
// (flange_search.hpp) tests each run's catalogue flange against. Empty: no search.
using PointsInBox = std::function<std::vector<Vec3>(const Vec3& min, const Vec3& max)>;

// The same points with their flags (storage/point_tile.hpp PointFlag: kFlagMixedPixel where
// `asbuilt mixed` flagged a point) and scans, for the searches that leave flagged points out (the
// steel search: a mixed pixel behind a member's edge lies inside its section) and name the scans
// a feature was placed by (its sources). `flags` and `scans` are parallel to `points`, or empty:
// none flagged, scans unknown.
struct FlaggedPoints {
  std::vector<Vec3> points;
  std::vector<std::uint8_t> flags;
  std::vector<std::uint32_t> scans;
};
using FlaggedPointsInBox = std::function<FlaggedPoints(const Vec3& min, const Vec3& max)>;

}  // namespace asbuilt
