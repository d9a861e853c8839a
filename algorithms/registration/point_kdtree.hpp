// PointKdTree: nearest-neighbour search over a fixed set of 3D points, for ICP's correspondences
// and the normals of clouds that have none (nanoflann's k-d tree, Debian libnanoflann-dev; its
// header stays inside point_kdtree.cpp).
//
// Owns: the index over a span of points the caller keeps alive (it copies nothing), built once.
// Memory: about 16 bytes per point of index besides the points.
// Thread-safety: queries are const and may run on many threads at once; building is not.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace asbuilt {

using Vec3f = std::array<float, 3>;

class PointKdTree {
 public:
  // REQUIRES: `points` outlives the tree and is not changed while it lives.
  explicit PointKdTree(std::span<const Vec3f> points);
  ~PointKdTree();
  PointKdTree(const PointKdTree&) = delete;
  PointKdTree& operator=(const PointKdTree&) = delete;

  std::size_t size() const;
  // The nearest point to `query` within `max_distance` (squared distance in `distance2`); false
  // when none lies that close or the tree is empty.
  bool Nearest(const Vec3f& query, float max_distance, std::uint32_t& index,
               float& distance2) const;
  // The k nearest points (fewer when the tree holds fewer), nearest first.
  void KNearest(const Vec3f& query, std::size_t k, std::vector<std::uint32_t>& indices,
                std::vector<float>& distance2) const;

 private:
  struct Index;
  std::unique_ptr<Index> index_;
};

}  // namespace asbuilt
