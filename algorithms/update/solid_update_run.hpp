// RunSolidUpdate: seed 001's update of a solid model by a laser-scanned sector, stages 1–8 in one
// call over an archive (Fig 4.1's flow): (1) the model read and checked (§3.2.2.2), (2) optionally
// re-meshed around the sector (§4.4), (3) the scans taken in the poses they hold (registered
// beforehand: `asbuilt register --to-model`, §4.3), (4) the distance field K of every mesh vertex
// written as each scan's `distance` layer (eq 4.11), (5) the sector segmented (§4.5) and the
// regions written as each scan's `regions` layer, (6) every region closed into G_i* (§4.6),
// (7) each G_i* made a B-rep solid (§4.7), (8) H = S − G_i* / S ∪ G_i* (§4.8), and the layers of a
// layered model cut alike (§5.2).
//
// Owns: the order of the stages, what passes between them, the check that the sector overlaps
// the model at all, and the per-stage seconds. Each stage is its own file's (distance_layer,
// sector_mesh, segment_request, region_closing, mesh_solid, solid_boolean, layered_update); the
// layers resume as their writers do.
// Memory: the model, the sector (sector_mesh.hpp) and the regions; the layers are written tile by
// tile within `memory_bytes`.
// Thread-safety: one call per archive at a time (the caller holds its ArchiveLock).
#pragma once

#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "algorithms/update/layered_update.hpp"
#include "algorithms/update/region_closing.hpp"
#include "algorithms/update/region_mesh.hpp"
#include "algorithms/update/sector_mesh.hpp"
#include "algorithms/update/segment_request.hpp"
#include "algorithms/update/solid_boolean.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

struct SolidUpdateRun {
  std::string model_path;                // S: .step .stp .off .obj .ply .stl, world frame
  std::vector<std::string> layer_paths;  // a layered model's layers (§5.2), or none
  double chordal = 1e-3;                 // STEP tessellation, metres
  std::vector<ScanInfo> scans;           // the sector's scans (their `mesh` layers)
  SectorMeshOptions sector;              // restrict the sector to cells or a world box
  std::optional<double> remesh_edge;     // stage 2: M^S re-meshed to this edge (0: the sector's)
  SegmentRequest segment;
  CloseParams close;
  SolidUpdateOptions boolean;
  // A region that cannot be closed, or that does not touch the model, is an error unless this is
  // set; it is then left out and reported with its reason (RegionOutcome::error).
  bool skip_failed_regions = false;
  // A run that applies no region (none segmented, closed or touching the model) is an error
  // unless this is set; then H is the model unchanged (a survey that finds no change).
  bool allow_empty = false;
  // A sector none of whose vertices lies within this of the model does not overlap it.
  double overlap_distance = 0.5;
  std::uint64_t memory_bytes = 1ull << 30;
  const std::atomic<bool>* cancel = nullptr;
  // Called as each stage starts ("distance scan 0", "segment", ...) and with its tiles.
  std::function<void(std::string_view stage)> on_stage;
  std::function<void(std::uint64_t done, std::uint64_t total)> on_tiles;
};

struct StageTime {
  std::string stage;
  double seconds = 0;      // wall
  double cpu_seconds = 0;  // the process's CPU time (all threads) over the stage
};

struct RegionOutcome {
  RegionPatch patch;              // G_i (its mesh kept for the report's counts only)
  CloseReport closing;            // G_i*
  std::uint64_t solid_faces = 0;  // the B-rep of G_i* (§4.7)
  RegionChange change;            // what the Boolean did with it
  std::string error;              // why it was left out (skip_failed_regions), else empty
};

struct SolidUpdateOutcome {
  std::vector<StageTime> stages;
  std::uint64_t sector_vertices = 0, sector_triangles = 0;
  std::uint64_t model_triangles = 0;
  // Segmentation: components under min_vertices left out, vertices two contours enclosed (given
  // to the first).
  std::uint64_t dropped_components = 0, overlapping_vertices = 0;
  std::vector<RegionOutcome> regions;
  std::vector<TriangleMesh> closed;  // G_i* of the regions applied (no error), in order
  SolidUpdate h;
  std::optional<LayeredUpdate> layered;
  std::vector<std::string> layer_names;
};

// The update. REQUIRES: `store` writable. kBadInput naming the model (or layer) when it is not a
// valid solid, the scans when the sector does not overlap the model, the region that cannot be
// closed or joined, no region applied at all (unless allow_empty), and the stages' own errors (each
// naming its stage); kCancelled when cancelled (the committed layer tiles stay: a rerun resumes
// them).
Result<SolidUpdateOutcome> RunSolidUpdate(TileStore& store, const SolidUpdateRun& run);

}  // namespace asbuilt
