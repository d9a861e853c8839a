// A solid made of stacked axis-aligned slabs (a stepped platform, a ziggurat), and its exact
// closed triangle mesh: the undamaged model M^S of a damaged scene (seed 001 §4.8) and its
// layers (§5.2: a model made of several closed layers that stack).
//
// Owns: SlabModel (slabs bottom to top, each resting on the one below and strictly inside its
// footprint; layers as ranges of slabs), its validation, volume and BuildSlabMesh — a closed,
// consistently oriented (outward, counter-clockwise) 2-manifold without T-junctions: the ring
// where slab k+1 stands on slab k shares slab k+1's bottom corners.
// Thread-safety: plain values and pure functions.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "storage/status.hpp"
#include "tools/simulator/geometry.hpp"

namespace asbuilt::sim {

struct Slab {
  Vec2 center = Vec2::Zero();  // x, y
  Vec2 size = Vec2::Ones();    // full extents along x and y
  double z0 = 0, z1 = 1;
};

struct SlabModel {
  std::vector<Slab> slabs;  // bottom to top
  // Layer k is slabs [layer_ends[k-1], layer_ends[k]) (from 0); the last end is slabs.size().
  std::vector<std::size_t> layer_ends;
};

struct ClosedMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;  // counter-clockwise seen from outside
};

// Slab k+1 must start where slab k ends (z) and lie strictly inside its footprint; layer ends
// must increase and end at the slab count.
Status ValidateSlabModel(const SlabModel& model);
// Σ size_x·size_y·(z1 − z0) over slabs [first, end).
double SlabVolume(const SlabModel& model, std::size_t first, std::size_t end);
// The closed mesh of slabs [first, end) (REQUIRES a valid model and first < end).
ClosedMesh BuildSlabMesh(const SlabModel& model, std::size_t first, std::size_t end);

}  // namespace asbuilt::sim
