// Running scan statistics while ingesting: bounding boxes and their merging.
//
// Owns: growing a box by a point and merging the statistics of a run of points into a scan's
// (order-independent: counts, minima and maxima), shared by the lattice and the binned paths.
// Thread-safety: pure functions.
#pragma once

#include <array>

#include "storage/archive_meta.hpp"

namespace asbuilt {

// Grows `box` (xmin ymin zmin xmax ymax zmax) by a point; `has` false starts it at the point.
void ExtendBox(std::array<double, 6>& box, bool has, double x, double y, double z);

// Adds the statistics of a run to the running ones.
void MergeStats(ScanStats& into, const ScanStats& run);

}  // namespace asbuilt
