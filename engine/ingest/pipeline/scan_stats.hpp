// Running scan statistics while ingesting: bounding boxes and their merging.
//
// Owns: growing a box by a point and merging the statistics of a run of points into a scan's
// (order-independent: counts, minima and maxima), shared by the lattice and the binned paths.
// Thread-safety: pure functions.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "storage/archive_meta.hpp"

namespace asbuilt {

// Grows `box` (xmin ymin zmin xmax ymax zmax) by a point; `has` false starts it at the point.
void ExtendBox(std::array<double, 6>& box, bool has, double x, double y, double z);

// Counts a stored point (absolute quanta `q`, 16-bit intensity) into `stats`: boxes in the
// scanner frame and, through `pose` (row-major world ← scanner), the world; intensity range. From
// the stored values, so the statistics agree with what export returns.
void AddStoredPoint(ScanStats& stats, const std::int64_t q[3], std::uint16_t intensity,
                    double quantum, const std::array<double, 16>& pose);

// Counts `count` records not stored for `reason` (merged with the same reason's count).
void AddInvalid(ScanStats& stats, std::string_view reason, std::uint64_t count);
// The records not stored, all reasons together.
std::uint64_t InvalidTotal(const ScanStats& stats);

// Adds the statistics of a run to the running ones.
void MergeStats(ScanStats& into, const ScanStats& run);

}  // namespace asbuilt
