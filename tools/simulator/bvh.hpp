// Bounding-volume hierarchy over axis-aligned boxes, and the scene ray caster built on it.
//
// Owns: Bvh (binned-SAH build over item boxes, nearest-first traversal) and RayCaster (the
// nearest hit of a ray with the scene's objects: bounded shapes through the BVH, unbounded ones
// — infinite planes — tested directly; subtracting objects, csg.hpp, applied to their targets).
// Thread-safety: both are immutable after construction; Traverse()/Cast() are const and may run
// on any number of threads at once. The RayCaster keeps a reference to the objects it was built
// on: they must outlive it and must not change.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "tools/simulator/scene.hpp"

namespace asbuilt::sim {

struct BvhNode {
  double min[3];
  double max[3];
  std::uint32_t first;  // interior: index of the left child (the right one follows); leaf: items
  std::uint32_t count;  // 0 for an interior node
};

class Bvh {
 public:
  // Builds over boxes[i] for item i (no box may be empty).
  void Build(const std::vector<Aabb>& boxes);

  // Calls visit(item, tmax) for the items whose box the ray meets before tmax, nearest boxes
  // first; visit returns true and lowers tmax when it found a nearer hit.
  template <typename Visit>
  void Traverse(const Ray& ray, double tmin, double& tmax, Visit&& visit) const;

  std::size_t node_count() const { return nodes_.size(); }
  int depth() const { return depth_; }

 private:
  void BuildNode(const std::vector<Aabb>& boxes, const std::vector<Vec3>& centroids,
                 std::uint32_t index, std::uint32_t begin, std::uint32_t end, int level);

  std::vector<BvhNode> nodes_;
  std::vector<std::uint32_t> items_;
  int depth_ = 0;
};

struct CastResult {
  double t = kInfinity;
  Vec3 normal = Vec3::UnitZ();
  std::int32_t object = -1;  // index into the scene's objects, -1 = nothing hit
};

class RayCaster {
 public:
  // `objects` must have been prepared (PrepareShape) and must outlive the caster.
  explicit RayCaster(const std::vector<SceneObject>& objects);

  // Nearest hit in (tmin, tmax); false (out.object = -1) when none. A hit on the far side of a
  // cutter (material removed from a solid) reports the cutter's object.
  bool Cast(const Ray& ray, double tmin, double tmax, CastResult& out) const;

  const Bvh& bvh() const { return bvh_; }
  const std::vector<SceneObject>& objects() const { return *objects_; }

 private:
  // The nearest surface of any object but the cutters, ignoring subtraction.
  bool CastSurfaces(const Ray& ray, double tmin, double tmax, CastResult& out) const;

  const std::vector<SceneObject>* objects_;
  std::vector<std::vector<std::uint32_t>> cutters_of_;  // per object, the cutters removing from it
  bool any_cutter_ = false;
  Bvh bvh_;
  std::vector<std::uint32_t> bounded_;    // BVH item → object index
  std::vector<std::uint32_t> unbounded_;  // object indices tested on every ray
};

// ---- implementation of the traversal template -------------------------------------------------

namespace bvh_detail {

// Slab test; `inv` holds 1/direction with zero components replaced by ±1e300 so that no 0·∞
// NaN can appear.
inline bool RayMeetsBox(const BvhNode& node, const double o[3], const double inv[3], double tmin,
                        double tmax, double& entry) {
  double lo = tmin, hi = tmax;
  for (int k = 0; k < 3; ++k) {
    double t0 = (node.min[k] - o[k]) * inv[k];
    double t1 = (node.max[k] - o[k]) * inv[k];
    if (t0 > t1) {
      const double swap = t0;
      t0 = t1;
      t1 = swap;
    }
    lo = t0 > lo ? t0 : lo;
    hi = t1 < hi ? t1 : hi;
  }
  entry = lo;
  return lo <= hi;
}

}  // namespace bvh_detail

template <typename Visit>
void Bvh::Traverse(const Ray& ray, double tmin, double& tmax, Visit&& visit) const {
  if (nodes_.empty()) return;
  const double o[3] = {ray.origin.x(), ray.origin.y(), ray.origin.z()};
  double inv[3];
  for (int k = 0; k < 3; ++k) {
    const double d = ray.direction[k];
    inv[k] = d != 0 ? 1.0 / d : (std::signbit(d) ? -1e300 : 1e300);
  }
  double entry;
  if (!bvh_detail::RayMeetsBox(nodes_[0], o, inv, tmin, tmax, entry)) return;
  struct Pending {
    std::uint32_t node;
    double entry;
  };
  Pending stack[128];  // ≥ 2 × the depth bound the build guarantees (kMaxDepth + 32)
  int top = 0;
  stack[top++] = {0, entry};
  while (top > 0) {
    const Pending pending = stack[--top];
    if (pending.entry > tmax) continue;  // a nearer hit was found after it was pushed
    const BvhNode& node = nodes_[pending.node];
    if (node.count > 0) {
      for (std::uint32_t k = 0; k < node.count; ++k)
        visit(items_[node.first + k], tmax);
      continue;
    }
    double entry_left, entry_right;
    const bool left = bvh_detail::RayMeetsBox(nodes_[node.first], o, inv, tmin, tmax, entry_left);
    const bool right =
        bvh_detail::RayMeetsBox(nodes_[node.first + 1], o, inv, tmin, tmax, entry_right);
    // Push the farther child first so that the nearer one is visited first.
    if (left && right) {
      if (entry_left <= entry_right) {
        stack[top++] = {node.first + 1, entry_right};
        stack[top++] = {node.first, entry_left};
      } else {
        stack[top++] = {node.first, entry_left};
        stack[top++] = {node.first + 1, entry_right};
      }
    } else if (left) {
      stack[top++] = {node.first, entry_left};
    } else if (right) {
      stack[top++] = {node.first + 1, entry_right};
    }
  }
}

}  // namespace asbuilt::sim
