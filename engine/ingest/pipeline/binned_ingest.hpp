// BinnedIngest: an unstructured cloud into an angular grid around its origin, in bounded memory
// for any input size, in three steps:
//   1. MeasureExtent: a pass over the file fills an AngularExtent (6.5 MB of direction counts;
//      one part per thread, merged exactly) and the float intensity's maximum;
//   2. FitGrid: the grid (index/angular_grid.hpp FitAngularGrid: --resolution, else the
//      scanner's own steps and phase measured from the pass's sample of directions,
//      index/angular_spacing.hpp, else about one cell per point) and the float-intensity scale:
//      kept as they are when all lie in 0..1, otherwise divided by 255 or 65535, whichever is the
//      smallest that bounds the largest value;
//   3. Bin: a second pass puts each point in its cell through the BinnedSink (the whole grid in
//      memory, or spill groups), which then emits the grid group by group.
// The stored scanner-frame coordinates are the input seen from the origin (--origin, else the
// reader's viewpoint, else 0,0,0 — or, when the points lie far from 0,0,0 (farther than four times
// their bounding box's diagonal: world coordinates, not a scan seen from its scanner), the
// centre of their bounding box, which costs the first pass again; pose = the origin's transform),
// quantised; the cells come from
// the quantised coordinates, so a stored point lies in the cell its own direction names. Points at
// the origin itself have no direction and are dropped (counted). Re-reading the input costs a
// second parse, but keeps the common case (the grid fits) free of temporary files.
// Thread-safety: one call at a time per archive.
#pragma once

#include "engine/ingest/pipeline/cloud_frame.hpp"
#include "engine/ingest/pipeline/scan_ingest.hpp"
#include "engine/ingest/pipeline/scan_writer.hpp"
#include "index/angular_grid.hpp"

namespace asbuilt {

class BinnedIngest {
 public:
  explicit BinnedIngest(ScanJob job);

  Result<ScanIngestResult> Run();

 private:
  // `box` (xmin ymin zmin xmax ymax zmax, scanner frame, metres) when non-null.
  Status MeasureExtent(AngularExtent& extent, float& intensity_max, std::array<double, 6>* box);
  // The centre of `box` when the origin is free to choose and the points lie far from it.
  std::optional<std::array<double, 3>> FarCloudCentre(const std::array<double, 6>& box) const;
  Result<AngularGrid> FitGrid(const AngularExtent& extent, float intensity_max);
  Status Bin(const AngularGrid& grid);

  ScanJob job_;
  float scale_ = 1.0f;
  ScanIngestResult result_;
};

}  // namespace asbuilt
