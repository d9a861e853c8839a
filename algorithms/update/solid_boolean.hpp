// UpdateSolid: seed 001 §4.8's Boolean update of a solid model S by closed regions G_i*:
// H = S − G_i* where material was lost (the region lies inside the model, K < 0), H = S ∪ G_i*
// where it was added (outside, K > 0), several regions in one call, applied in order, with CGAL
// PMP's corefinement (corefine_and_compute_difference / union on a Surface_mesh).
//
// Owns: the checks around the Boolean — both inputs in M¹ (CheckMeshValidity: closed, oriented,
// no self-intersection; a failure names the pathology and which input), a region that does not
// touch the model (CGAL do_intersect of the surfaces or the bounded sides) or changes no volume,
// a removed region wholly inside the model (an enclosed void), CGAL's failures on near-degenerate
// input (a non-manifold result, an exception) each a clear error, or that region left out with
// its reason (skip_failed); H checked valid after (with skip_failed, the region after which it is
// not valid found and left out) — and the volume removed or added per region (vol before − vol
// after, in order, so overlapping regions count their common part once, for the first).
// Thread-safety: pure function; meshes are values.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "algorithms/model/solids/triangle_mesh.hpp"
#include "algorithms/update/mesh_validity.hpp"
#include "algorithms/update/region_side.hpp"
#include "storage/status.hpp"

namespace asbuilt {

// G_i*: a closed region mesh (closing's CloseRegion) and which side it lies.
struct UpdateRegion {
  TriangleMesh mesh;
  RegionSide side = RegionSide::kRemoved;
  std::string name;  // for messages and the report; "region N" (from 1) when empty
};

// The kernel of the corefinement. Both have exact predicates; kEpick rounds each intersection
// point to doubles as it is made (CGAL's Exact_predicates_inexact_constructions_kernel), kEpeck
// keeps exact (lazy) coordinates through every region and rounds H once at the end. kEpeck is the
// default: measured within 5 % of kEpick's time (the monument at 0.2 m, 163 k triangles, minus a
// G* of 10 k or 100 k triangles: the same volumes), and no region is cut from rounded points.
enum class BooleanKernel { kEpick, kEpeck };

struct SolidUpdateOptions {
  BooleanKernel kernel = BooleanKernel::kEpeck;
  // A region that does not touch the model, or changes no volume, is an error unless this is set
  // (a layered model: a region need not reach every layer); it is then left out and reported with
  // `touched` false.
  bool skip_untouched = false;
  // A region the Boolean fails on — CGAL's corefinement fails or throws, the region lies wholly
  // inside the model (S − G* would be an enclosed void), or H after it is not valid — is an error
  // unless this is set; it is then left out (H as before it), `touched` false and `error` its
  // reason, and the regions after it are applied (`asbuilt update-solid --skip-failed-regions`).
  bool skip_failed = false;
};

struct RegionChange {
  std::string name;
  RegionSide side = RegionSide::kRemoved;
  bool touched = true;
  double volume = 0;  // removed (vol before − vol after) or added (after − before), ≥ 0
  double region_volume = 0;  // of G* itself
  std::uint64_t triangles = 0;
  std::string error;  // why it was left out (skip_failed), else empty
};

struct SolidUpdate {
  TriangleMesh mesh;  // H
  double volume_before = 0, volume_after = 0;
  std::vector<RegionChange> regions;  // in the order given
  MeshValidityReport report;          // H's: valid
};

// H of `model` and `regions`. kBadInput naming the input ("the model" / "region 2 'breach'") and
// its pathologies when one is not in M¹, or naming the region when it does not touch the model,
// changes no volume or removes all of it; kUnsupported when CGAL fails on the input or H is not
// valid (naming its pathologies); kInvalidArgument for no regions.
Result<SolidUpdate> UpdateSolid(const TriangleMesh& model, std::span<const UpdateRegion> regions,
                                const SolidUpdateOptions& options = {});

}  // namespace asbuilt
