#include "tools/simulator/bvh.hpp"

#include <algorithm>
#include <array>
#include <numeric>

#include "tools/simulator/csg.hpp"

namespace asbuilt::sim {
namespace {

constexpr int kBins = 16;
constexpr std::uint32_t kMaxLeafItems = 2;
// Past this depth the build splits at the median so that the depth stays logarithmic; with at
// most 2^32 items the tree is never deeper than kMaxDepth + 32 (the traversal stack is sized so).
constexpr int kMaxDepth = 48;

// Bounds are computed in floating point; growing them a hair keeps the culling conservative.
Aabb Conservative(const Aabb& box) {
  const double scale = std::max(box.min.cwiseAbs().maxCoeff(), box.max.cwiseAbs().maxCoeff());
  return box.Padded(1e-9 * (1.0 + scale));
}

}  // namespace

void Bvh::Build(const std::vector<Aabb>& boxes) {
  nodes_.clear();
  items_.resize(boxes.size());
  std::iota(items_.begin(), items_.end(), 0u);
  depth_ = 0;
  if (boxes.empty()) return;
  std::vector<Vec3> centroids(boxes.size());
  for (std::size_t i = 0; i < boxes.size(); ++i)
    centroids[i] = boxes[i].Center();
  // A binary tree with non-empty leaves has at most 2n - 1 nodes: no reallocation while building.
  nodes_.reserve(2 * boxes.size());
  nodes_.emplace_back();
  BuildNode(boxes, centroids, 0, 0, static_cast<std::uint32_t>(boxes.size()), 0);
}

// Fills node `index` (already allocated) for items_[begin, end) and builds its subtree.
void Bvh::BuildNode(const std::vector<Aabb>& boxes, const std::vector<Vec3>& centroids,
                    std::uint32_t index, std::uint32_t begin, std::uint32_t end, int level) {
  depth_ = std::max(depth_, level + 1);
  Aabb bounds, centroid_bounds;
  for (std::uint32_t k = begin; k < end; ++k) {
    bounds.Extend(boxes[items_[k]]);
    centroid_bounds.Extend(centroids[items_[k]]);
  }
  const Aabb padded = Conservative(bounds);
  for (int a = 0; a < 3; ++a) {
    nodes_[index].min[a] = padded.min[a];
    nodes_[index].max[a] = padded.max[a];
  }
  const std::uint32_t count = end - begin;
  if (count <= kMaxLeafItems) {
    nodes_[index].first = begin;
    nodes_[index].count = count;
    return;
  }

  // Binned SAH over the widest centroid axis.
  const Vec3 extent = centroid_bounds.max - centroid_bounds.min;
  int axis = 0;
  if (extent[1] > extent[axis]) axis = 1;
  if (extent[2] > extent[axis]) axis = 2;
  std::uint32_t mid = begin;
  bool keep_leaf = false;
  if (extent[axis] > 0 && level < kMaxDepth) {
    std::array<Aabb, kBins> bin_box;
    std::array<std::uint32_t, kBins> bin_count{};
    const double scale = kBins / extent[axis];
    auto bin_of = [&](std::uint32_t item) {
      const int b = static_cast<int>((centroids[item][axis] - centroid_bounds.min[axis]) * scale);
      return std::clamp(b, 0, kBins - 1);
    };
    for (std::uint32_t k = begin; k < end; ++k) {
      const int b = bin_of(items_[k]);
      bin_box[b].Extend(boxes[items_[k]]);
      ++bin_count[b];
    }
    // Sweep from the right to know the cost of every right part, then from the left.
    std::array<double, kBins> right_cost{};
    Aabb right_box;
    std::uint32_t right_n = 0;
    for (int b = kBins - 1; b > 0; --b) {
      right_box.Extend(bin_box[b]);
      right_n += bin_count[b];
      right_cost[b] = right_n > 0 ? right_box.SurfaceArea() * right_n : 0.0;
    }
    Aabb left_box;
    std::uint32_t left_n = 0;
    // Splitting costs one more box test; a small leaf is kept when no split beats testing all.
    double best_cost = bounds.SurfaceArea() * (count + 0.5);
    int best_split = -1;
    for (int b = 1; b < kBins; ++b) {
      left_box.Extend(bin_box[b - 1]);
      left_n += bin_count[b - 1];
      if (left_n == 0 || left_n == count) continue;
      const double cost = left_box.SurfaceArea() * left_n + right_cost[b];
      if (cost < best_cost) {
        best_cost = cost;
        best_split = b;
      }
    }
    if (best_split > 0) {
      auto* split = std::partition(items_.data() + begin, items_.data() + end,
                                   [&](std::uint32_t item) { return bin_of(item) < best_split; });
      mid = static_cast<std::uint32_t>(split - items_.data());
    } else {
      keep_leaf = count <= 4;
    }
  }
  if (keep_leaf) {
    nodes_[index].first = begin;
    nodes_[index].count = count;
    return;
  }
  if (mid == begin || mid == end) {
    // Coincident centroids, no useful SAH split or too deep: split at the median.
    mid = begin + count / 2;
    std::nth_element(
        items_.begin() + begin, items_.begin() + mid, items_.begin() + end,
        [&](std::uint32_t a, std::uint32_t b) { return centroids[a][axis] < centroids[b][axis]; });
  }
  const auto left = static_cast<std::uint32_t>(nodes_.size());
  nodes_.emplace_back();
  nodes_.emplace_back();
  nodes_[index].first = left;
  nodes_[index].count = 0;
  BuildNode(boxes, centroids, left, begin, mid, level + 1);
  BuildNode(boxes, centroids, left + 1, mid, end, level + 1);
}

RayCaster::RayCaster(const std::vector<SceneObject>& objects)
    : objects_(&objects), cutters_of_(objects.size()) {
  std::vector<Aabb> boxes;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (!objects[i].subtract_from.empty()) {
      for (std::uint32_t target : objects[i].subtract_from)
        cutters_of_[target].push_back(static_cast<std::uint32_t>(i));
      any_cutter_ = true;
      continue;
    }
    if (auto box = ShapeBounds(objects[i].shape)) {
      boxes.push_back(*box);
      bounded_.push_back(static_cast<std::uint32_t>(i));
    } else {
      unbounded_.push_back(static_cast<std::uint32_t>(i));
    }
  }
  bvh_.Build(boxes);
}

bool RayCaster::Cast(const Ray& ray, double tmin, double tmax, CastResult& out) const {
  if (!any_cutter_) return CastSurfaces(ray, tmin, tmax, out);
  // Walk the surfaces in order. A hit on a solid inside one of its cutters is removed material:
  // skip it. The hollow there runs on to where the ray leaves the union of the solid's cutters
  // (overlapping cutters chain); that exit is a candidate surface if it lies inside the solid
  // (csg.hpp). The first surface not removed, or an earlier candidate, is the answer.
  const std::vector<SceneObject>& objects = *objects_;
  CastResult cut;
  cut.t = tmax;
  double from = tmin;
  CastResult hit;
  std::vector<RayInterval> spans;
  while (CastSurfaces(ray, from, cut.t, hit)) {
    const std::vector<std::uint32_t>& cutters = cutters_of_[static_cast<std::size_t>(hit.object)];
    spans.assign(cutters.size(), RayInterval{kInfinity, -kInfinity});
    for (std::size_t k = 0; k < cutters.size(); ++k) {
      if (!CutterInterval(objects[cutters[k]].shape, ray, spans[k]))
        spans[k] = RayInterval{kInfinity, -kInfinity};
    }
    double end = hit.t;
    std::int32_t by = -1;
    Vec3 normal = Vec3::UnitZ();
    for (bool grew = true; grew;) {
      grew = false;
      for (std::size_t k = 0; k < cutters.size(); ++k) {
        if (!(spans[k].t0 < end && end < spans[k].t1)) continue;
        end = spans[k].t1;
        normal = spans[k].normal1;
        by = static_cast<std::int32_t>(cutters[k]);
        grew = true;
      }
    }
    if (by < 0) {
      out = hit;
      return true;
    }
    if (end < cut.t && SolidContains(objects[static_cast<std::size_t>(hit.object)].shape,
                                     ray.origin + end * ray.direction)) {
      cut.t = end;
      cut.normal = normal;
      cut.object = by;
    }
    // Past the removed surface; the relative step keeps it from being found again by rounding.
    from = hit.t + 1e-12 * std::max(1.0, hit.t);
  }
  out = cut;
  return out.object >= 0;
}

bool RayCaster::CastSurfaces(const Ray& ray, double tmin, double tmax, CastResult& out) const {
  const std::vector<SceneObject>& objects = *objects_;
  out.object = -1;
  out.t = tmax;
  Hit hit;
  for (std::uint32_t index : unbounded_) {
    if (IntersectShape(objects[index].shape, ray, tmin, out.t, hit)) {
      out.t = hit.t;
      out.normal = hit.normal;
      out.object = static_cast<std::int32_t>(index);
    }
  }
  double limit = out.t;
  bvh_.Traverse(ray, tmin, limit, [&](std::uint32_t item, double& t_limit) {
    const std::uint32_t index = bounded_[item];
    if (!IntersectShape(objects[index].shape, ray, tmin, t_limit, hit)) return false;
    t_limit = hit.t;
    out.t = hit.t;
    out.normal = hit.normal;
    out.object = static_cast<std::int32_t>(index);
    return true;
  });
  return out.object >= 0;
}

}  // namespace asbuilt::sim
