// The `fit` job (seed 000 §4.3, §5.2): a base surface fitted to a seed region of one scan and
// grown while the points lie on it, as `asbuilt fit` and the query API's `run fit` run it.
//
// Owns: the fit job's declared parameters and its table entry, the seed (a cell rectangle, a
// pixel and radius, or a direction and angular radius) turned into cells, the choice of where
// the region grows (`over`: the grid mesh, algorithms/region_growing.hpp, or the scan lattice
// with the `normals` layer, algorithms/lattice_growth.hpp), the standard-size snap, and the
// report. The job only reads the archive. Parameters: seed_rect, seed_pixel, radius,
// seed_direction, radius_deg, type, standard, angle, tolerance, no_grow, over (fit_job.cpp).
// Observed: with an observer's `partial`, the job tells the region as it grows (RegionTrace's
// JSON under "region", at most every 50 ms and at each restart, and the final region), and
// stops where it is cancelled. Without one it runs as before.
// FitSeed is the typed call behind the job, for callers that need the region itself (`asbuilt
// fit --save-region`).
// Thread-safety: reentrant; each call reads the store through snapshots of its own.
#pragma once

#include <cstdint>

#include "algorithms/region_growing.hpp"
#include "engine/jobs/job.hpp"

namespace asbuilt {

struct SeedFit {
  ScanInfo scan;
  std::size_t seed_cells = 0;
  GrowResult grown;
};

// Fits the seed that `values` (the fit job's declaration) name on `scan` and grows it, with a
// tile cache of half of `memory_bytes`. kInvalidArgument for a missing, doubled or out-of-grid
// seed, for `over` lattice without a type; kBadInput when the fit holds fewer than 30 inliers
// (a disc seed is doubled up to three times first) or its seed no usable point, saying why;
// kNotFound when the layer it grows over (`mesh`, `normals`) is missing.
// `observer` (nullptr: none) is told as the region grows and may stop it (kCancelled).
Result<SeedFit> FitSeed(const TileStore& store, const ScanInfo& scan, const ParameterValues& values,
                        std::uint64_t memory_bytes, const GrowthObserver* observer = nullptr);

// The job's result of `fit`: the JSON `asbuilt fit --json` prints (the final fit — snapped when
// a standard size was taken — with scan, frame, seed_cells, vertices, tiles_loaded, refits,
// distance_tolerance, seed_fit, axial_extent for cylinders and cones, and for a snap standard and
// free), and the lines `asbuilt fit`
// prints.
JobResult FitReport(const SeedFit& fit);

// The entry of the job table.
const JobEntry& FitJobEntry();

}  // namespace asbuilt
