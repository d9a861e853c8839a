#include "algorithms/registration/point_kdtree.hpp"

#include <nanoflann.hpp>

namespace asbuilt {

// nanoflann's dataset adaptor over the caller's points.
struct Cloud {
  std::span<const Vec3f> points;
  std::size_t kdtree_get_point_count() const { return points.size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return points[i][dim]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;  // let nanoflann compute it
  }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Cloud>, Cloud,
                                                 3, std::uint32_t>;

struct PointKdTree::Index {
  explicit Index(std::span<const Vec3f> points)
      : cloud{points}, tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {
    if (!points.empty()) tree.buildIndex();
  }
  Cloud cloud;
  Tree tree;
};

PointKdTree::PointKdTree(std::span<const Vec3f> points) : index_(std::make_unique<Index>(points)) {}
PointKdTree::~PointKdTree() = default;

std::size_t PointKdTree::size() const {
  return index_->cloud.points.size();
}

bool PointKdTree::Nearest(const Vec3f& query, float max_distance, std::uint32_t& index,
                          float& distance2) const {
  if (index_->cloud.points.empty()) return false;
  std::uint32_t found = 0;
  float d2 = 0;
  nanoflann::KNNResultSet<float, std::uint32_t> result(1);
  result.init(&found, &d2);
  index_->tree.findNeighbors(result, query.data(), nanoflann::SearchParams());
  if (result.size() == 0 || d2 > max_distance * max_distance) return false;
  index = found;
  distance2 = d2;
  return true;
}

void PointKdTree::KNearest(const Vec3f& query, std::size_t k, std::vector<std::uint32_t>& indices,
                           std::vector<float>& distance2) const {
  k = std::min(k, index_->cloud.points.size());
  indices.resize(k);
  distance2.resize(k);
  if (k == 0) return;
  const std::size_t found =
      index_->tree.knnSearch(query.data(), k, indices.data(), distance2.data());
  indices.resize(found);
  distance2.resize(found);
}

}  // namespace asbuilt
