// What of a model a scanner sees, for registering a scan to a model (pair_register.hpp
// RegisterScanToModel). A model is the whole solid; a scan sees the faces turned to its station,
// up to the first surface along each ray, and much besides (the ground, the surroundings, damage).
// Against all of the solid, ICP's share of the scan's samples with a correspondence (icp.hpp's
// overlap) says how much of the scan is model, not whether the model is fitted: a monument station
// is 95 % ground. The rays say that: of the scan's samples in the directions where the station
// sees the model, the share that lie on the model's first surface.
//
// Owns: the agreement of a scan with the model along the scanner's rays — the model's samples
// binned by direction about the scanner (the nearest range of each bin, its 3 × 3 neighbourhood,
// as candidate_check.hpp bins a scan; orientation free, so it holds for meshes of any winding:
// the first surface along a ray hides the solid's far side), the scan's samples tested against
// them (density free: a sparse far field counts as a dense near one).
// Thread-safety: pure functions.
#pragma once

#include <cstddef>

#include "algorithms/registration/scan_cloud.hpp"
#include "storage/rigid_transform.hpp"

namespace asbuilt {

struct ModelViewOptions {
  double bin_degrees = 0.5;       // direction bins about the eye
  double depth_tolerance = 0.05;  // metres behind a bin's nearest range still seen
  double depth_fraction = 0.005;  // ... or this share of the range, whichever is larger
  double max_range = 0;           // beyond it nothing is seen (0: no limit)
};

// What a scan saw where the model lies, under model ← scan `pose` (the scanner at its
// translation): the scan's samples in direction bins the model's samples occupy, split by their
// range against the model's nearest range there. Samples in bins without model (sky, ground,
// surroundings) are not counted: the share says how well the model is fitted where it is seen,
// whatever else the scan holds. Samples behind the model (the scanner saw through it) are
// conflicts: a wrong pose, or a part of the model that is not built (damage removed).
struct ModelAgreement {
  std::size_t in_view = 0;   // scan samples where the model lies
  std::size_t agree = 0;     // of them, on the model's first surface (within the tolerance)
  std::size_t in_front = 0;  // in front of it: something the model lacks (clutter, added damage)
  std::size_t behind = 0;    // behind it: the scanner saw through the model
  double AgreeShare() const { return in_view ? double(agree) / double(in_view) : 0.0; }
  double BehindShare() const { return in_view ? double(behind) / double(in_view) : 0.0; }
};
ModelAgreement AgreementOf(const ScanCloud& model, const ScanCloud& scan,
                           const RigidTransform& pose, const ModelViewOptions& options = {});

}  // namespace asbuilt
