// PlaneAccumulator: what a plane cluster keeps of its points while it grows (seed 001 §4.3.1),
// and the merge of clusters that lie on one plane — shared by the Gauss-map clustering of scans
// and meshes (gauss_map_planes.hpp) and the planar faces of models (model_planes.hpp).
//
// Owns: the running moments of a cluster (count, Σ(p − r), Σ(p − r)(p − r)ᵀ about its first point
// r, so large coordinates cost no precision), Σ normals, Σ k_p, the bounding box, and its support:
// the voxels of side `cell` its points fall in — the form the lines where planes meet are clipped
// with (plane_lines.hpp), a wall of 200 m² at 5 cm is 80 k voxels whatever the points. The plane is
// the PCA of the moments (eq. 4.1 over the whole cluster): normal = eigenvector of the smallest
// eigenvalue, turned to the side of Σ normals (towards the scanner for scans, outwards for
// meshes wound counter-clockwise); rms = √λ1.
// Thread-safety: value types; functions are pure.
#pragma once

#include <cstdint>
#include <span>
#include <unordered_set>
#include <vector>

#include "algorithms/registration/registration_types.hpp"

namespace asbuilt {

// The voxels holding a plane's points (side `cell`, keys as VoxelKey packs them), sorted.
struct PlaneSupport {
  double cell = 0.05;
  std::vector<std::uint64_t> voxels;
  // The key of the voxel holding `p` (21 bits a coordinate: ±2^20 cells, ±52 km at 5 cm).
  static std::uint64_t VoxelKey(const Vec3& p, double cell);
  // The centre of a voxel.
  Vec3 Centre(std::uint64_t key) const;
};

class PlaneAccumulator {
 public:
  explicit PlaneAccumulator(double cell) : cell_(cell) {}

  void Add(const Vec3& p, const Vec3& normal, double confidence);
  // Adds `other`'s points (moments, sums, box, voxels).
  void Merge(const PlaneAccumulator& other);

  std::uint64_t size() const { return n_; }
  // Σ normals, normalised (zero before any point).
  Vec3 MeanNormal() const;
  // The PCA plane of the points so far; `conditioned` receives whether the two largest
  // eigenvalues are well above the smallest (a patch, not a line of points).
  SupportedPlane Plane(bool* conditioned = nullptr) const;
  PlaneSupport Support() const;

 private:
  double cell_;
  std::uint64_t n_ = 0;
  Vec3 ref_{}, sum_{}, normal_sum_{};
  std::array<double, 6> scatter_{};  // xx xy xz yy yz zz about ref_
  double confidence_sum_ = 0;
  std::array<double, 6> bbox_{};
  std::unordered_set<std::uint64_t> voxels_;
  std::uint64_t last_voxel_ = UINT64_MAX;
};

// Merges clusters of one plane: normals within `angle_degrees` and each cluster's centroid within
// max(`distance`, 3 × the other's rms) of the other's plane (so one wall seen in pieces, split by
// an occluder or by the tile order of growth, is one plane). Clusters are merged largest first,
// each into the first larger plane it fits; returns how many were merged away.
std::uint64_t MergeCoplanar(std::vector<PlaneAccumulator>& clusters, double angle_degrees,
                            double distance);

}  // namespace asbuilt
