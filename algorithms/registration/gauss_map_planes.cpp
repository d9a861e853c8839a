#include "algorithms/registration/gauss_map_planes.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <optional>

#include "algorithms/growth/lattice_neighbourhood.hpp"
#include "algorithms/growth/point_maps.hpp"
#include "algorithms/normals.hpp"
#include "algorithms/surface_tiles.hpp"
#include "storage/point_tile.hpp"
#include "storage/vec3.hpp"

namespace asbuilt {
namespace {

constexpr double kDegrees = M_PI / 180;
constexpr std::uint32_t kDiscarded = UINT32_MAX - 1;  // the label of a cluster under N_r

using vec3::Dot;

struct ClusterPoint {
  SurfacePoint id;
  Vec3 position{}, normal{};
  double confidence = 0;
};

// What the clustering asks of a cloud: a point's free neighbours and the labels of points.
class ClusterGraph {
 public:
  virtual ~ClusterGraph() = default;
  // From here on no point has been looked at.
  virtual void BeginAttempt() = 0;
  // Appends the neighbours of `p` that have a normal, are in no cluster and have not been looked
  // at in this attempt; each is marked looked at.
  virtual Status Neighbours(SurfacePoint p, std::vector<ClusterPoint>& out) = 0;
  virtual std::uint32_t Label(SurfacePoint p) = 0;
  virtual void SetLabel(SurfacePoint p, std::uint32_t label) = 0;
};

// One cluster grown by the two criteria of Chen & Chen (see the header).
class ClusterGrower {
 public:
  ClusterGrower(ClusterGraph& graph, const GaussMapOptions& o, GaussMapPlanes& stats)
      : graph_(graph),
        options_(o),
        stats_(stats),
        cos_p_(std::cos(o.p_t_degrees * kDegrees)),
        cos_o_(std::cos(o.o_t_degrees * kDegrees)) {}

  // The cluster grown from `seed`, or nullopt when it stays under N_r (its points discarded).
  Result<std::optional<PlaneAccumulator>> Grow(const ClusterPoint& seed, std::uint32_t label) {
    graph_.BeginAttempt();
    PlaneAccumulator cluster(options_.support_cell);
    members_.clear();
    frontier_.clear();
    Accept(seed, label, cluster);
    Vec3 normal = seed.normal;
    std::uint64_t next_refit = 2;
    while (!frontier_.empty()) {
      const auto [p, at] = frontier_.front();
      frontier_.pop_front();
      neighbours_.clear();
      ASBUILT_RETURN_IF_ERROR(graph_.Neighbours(p, neighbours_));
      for (const ClusterPoint& q : neighbours_) {
        if (q.confidence < options_.k_t) continue;
        if (Dot(normal, q.normal) < cos_p_) continue;  // criterion 1: n_p · n_q ≥ cos p_T
        const Vec3 d{q.position[0] - at[0], q.position[1] - at[1], q.position[2] - at[2]};
        const double limit = cos_o_ * std::sqrt(Dot(d, d));  // criterion 2: p − q ⟂ the normals
        if (std::abs(Dot(normal, d)) > limit || std::abs(Dot(q.normal, d)) > limit) continue;
        Accept(q, label, cluster);
        if (cluster.size() >= next_refit) {  // the cluster's normal, taken again as it grows
          bool patch = false;
          const SupportedPlane plane = cluster.Plane(&patch);
          normal = patch && cluster.size() >= 16 ? plane.normal : cluster.MeanNormal();
          next_refit = std::max(cluster.size() + 1, cluster.size() * 21 / 20);
        }
      }
    }
    if (cluster.size() >= options_.n_r) {
      ++stats_.clusters;
      return std::optional<PlaneAccumulator>(std::move(cluster));
    }
    for (const SurfacePoint m : members_)
      graph_.SetLabel(m, kDiscarded);
    ++stats_.discarded_clusters;
    stats_.discarded_points += cluster.size();
    return std::optional<PlaneAccumulator>();
  }

 private:
  void Accept(const ClusterPoint& q, std::uint32_t label, PlaneAccumulator& cluster) {
    graph_.SetLabel(q.id, label);
    cluster.Add(q.position, q.normal, q.confidence);
    frontier_.emplace_back(q.id, q.position);
    if (members_.size() < options_.n_r) members_.push_back(q.id);  // to discard it, if it must be
  }

  ClusterGraph& graph_;
  const GaussMapOptions& options_;
  GaussMapPlanes& stats_;
  double cos_p_, cos_o_;
  std::vector<SurfacePoint> members_;
  std::deque<std::pair<SurfacePoint, Vec3>> frontier_;
  std::vector<ClusterPoint> neighbours_;
};

// The scan lattice with the stored normals and k_p.
class LatticeGraph final : public ClusterGraph {
 public:
  LatticeGraph(SurfaceTiles& tiles, PointMaps& maps)
      : tiles_(tiles), maps_(maps), lattice_(tiles, maps, LatticeRules{}) {}

  Result<std::shared_ptr<const SurfaceTile>> Tile(std::uint32_t index) {
    return lattice_.Tile(index);
  }
  void BeginAttempt() override { lattice_.BeginAttempt(); }
  Status Neighbours(SurfacePoint p, std::vector<ClusterPoint>& out) override {
    growth_.clear();
    ASBUILT_RETURN_IF_ERROR(lattice_.Expand(p, growth_));
    for (const GrowthPoint& g : growth_) {
      if (!last_ || last_->index != g.point.tile) {
        ASBUILT_ASSIGN_OR_RETURN(last_, tiles_.Tile(g.point.tile));
      }
      out.push_back({g.point, g.position, g.normal, last_->confidence[g.point.point]});
    }
    return Status::Ok();
  }
  std::uint32_t Label(SurfacePoint p) override { return maps_.Label(p); }
  void SetLabel(SurfacePoint p, std::uint32_t label) override { maps_.Label(p) = label; }

 private:
  SurfaceTiles& tiles_;
  PointMaps& maps_;
  LatticeNeighbourhood lattice_;
  std::vector<GrowthPoint> growth_;
  std::shared_ptr<const SurfaceTile> last_;
};

// A triangle mesh's vertices along its edges, with one-ring normals.
class MeshGraph final : public ClusterGraph {
 public:
  std::vector<std::uint32_t> offsets, adjacent;  // CSR: vertex v's neighbours
  std::vector<ClusterPoint> points;
  std::vector<std::uint32_t> labels, stamps;

  void BeginAttempt() override { ++attempt_; }
  Status Neighbours(SurfacePoint p, std::vector<ClusterPoint>& out) override {
    for (std::uint32_t k = offsets[p.point]; k < offsets[p.point + 1]; ++k) {
      const std::uint32_t j = adjacent[k];
      if (labels[j] != 0 || stamps[j] == attempt_) continue;
      stamps[j] = attempt_;
      if (Dot(points[j].normal, points[j].normal) < 0.5) continue;
      out.push_back(points[j]);
    }
    return Status::Ok();
  }
  std::uint32_t Label(SurfacePoint p) override { return labels[p.point]; }
  void SetLabel(SurfacePoint p, std::uint32_t label) override { labels[p.point] = label; }

 private:
  std::uint32_t attempt_ = 0;
};

Result<MeshGraph> BuildMeshGraph(std::span<const Vec3> vertices,
                                 std::span<const std::array<std::uint32_t, 3>> triangles) {
  const std::size_t n = vertices.size();
  std::vector<std::vector<std::uint32_t>> rings(n);
  std::vector<Vec3> area(n, Vec3{0, 0, 0});
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const auto& tri = triangles[t];
    for (const std::uint32_t v : tri)
      if (v >= n)
        return Status::InvalidArgument("triangle " + std::to_string(t) + " names vertex " +
                                       std::to_string(v) + " of " + std::to_string(n));
    const Vec3 &a = vertices[tri[0]], &b = vertices[tri[1]], &c = vertices[tri[2]];
    const Vec3 u{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const Vec3 cross{u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                     u[0] * w[1] - u[1] * w[0]};
    for (int k = 0; k < 3; ++k) {
      for (int c2 = 0; c2 < 3; ++c2)
        area[tri[k]][c2] += cross[c2];
      rings[tri[k]].push_back(tri[(k + 1) % 3]);
      rings[tri[k]].push_back(tri[(k + 2) % 3]);
    }
  }
  MeshGraph graph;
  graph.offsets.assign(n + 1, 0);
  for (std::size_t v = 0; v < n; ++v) {
    auto& r = rings[v];
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
    graph.offsets[v + 1] = graph.offsets[v] + static_cast<std::uint32_t>(r.size());
  }
  graph.adjacent.reserve(graph.offsets[n]);
  for (const auto& r : rings)
    graph.adjacent.insert(graph.adjacent.end(), r.begin(), r.end());
  graph.points.resize(n);
  graph.labels.assign(n, 0);
  graph.stamps.assign(n, 0);
  std::vector<Vec3> window;
  std::vector<std::uint32_t> second;
  for (std::size_t v = 0; v < n; ++v) {
    window.assign(1, vertices[v]);
    for (const std::uint32_t j : rings[v])
      window.push_back(vertices[j]);
    if (window.size() < 9) {  // a coarse mesh: the two-ring
      second.clear();
      for (const std::uint32_t j : rings[v])
        for (const std::uint32_t k : rings[j])
          if (k != v && !std::binary_search(rings[v].begin(), rings[v].end(), k))
            second.push_back(k);
      std::sort(second.begin(), second.end());
      second.erase(std::unique(second.begin(), second.end()), second.end());
      for (const std::uint32_t k : second)
        window.push_back(vertices[k]);
    }
    const Vec3& p = vertices[v];
    const NormalEstimate e =
        EstimateNormal(window, p, {p[0] + area[v][0], p[1] + area[v][1], p[2] + area[v][2]});
    ClusterPoint& point = graph.points[v];
    point.id = {0, static_cast<std::uint32_t>(v)};
    point.position = p;
    if (e.estimated) {
      point.normal = e.normal;
      point.confidence = e.confidence;
    }
  }
  return graph;
}

void Finish(std::vector<PlaneAccumulator>& clusters, const GaussMapOptions& options,
            GaussMapPlanes& result) {
  result.merged = MergeCoplanar(clusters, options.p_t_degrees, options.merge_distance);
  for (const PlaneAccumulator& c : clusters) {
    result.planes.push_back(c.Plane());
    result.supports.push_back(c.Support());
  }
}

}  // namespace

Status CheckGaussMapOptions(const GaussMapOptions& o) {
  if (!(o.p_t_degrees > 0 && o.p_t_degrees < 90))
    return Status::InvalidArgument("p_T must lie in (0, 90) degrees");
  if (!(o.o_t_degrees > 0 && o.o_t_degrees <= 90))
    return Status::InvalidArgument("o_T must lie in (0, 90] degrees");
  if (o.n_r == 0) return Status::InvalidArgument("N_r must be at least 1");
  if (!(o.k_t >= 0 && o.k_t <= 1)) return Status::InvalidArgument("k_T must lie in [0, 1]");
  if (!(o.merge_distance >= 0))
    return Status::InvalidArgument("the merge distance must not be negative");
  if (!(o.support_cell > 0)) return Status::InvalidArgument("the support cell must be positive");
  return Status::Ok();
}

Result<GaussMapPlanes> FindScanPlanes(const TileStore& store, const ScanInfo& scan,
                                      const GaussMapOptions& options, std::uint64_t memory_bytes,
                                      ProgressReporter* progress, const std::atomic<bool>* cancel) {
  ASBUILT_RETURN_IF_ERROR(CheckGaussMapOptions(options));
  // A quarter of the budget for the tile cache, an eighth for the label maps: the rest is the
  // clusters' voxels, the decoding and the process's own (a 10 M-point scan at --memory 1G peaks
  // at about 0.45 GB resident).
  ASBUILT_ASSIGN_OR_RETURN(auto tiles, SurfaceTiles::Open(store, scan, memory_bytes / 4));
  PointMaps maps(tiles->grid().tile_count(), memory_bytes / 8);
  LatticeGraph graph(*tiles, maps);
  GaussMapPlanes result;
  ClusterGrower grower(graph, options, result);
  std::vector<PlaneAccumulator> clusters;
  std::vector<std::pair<float, std::uint32_t>> seeds;
  std::uint32_t next_label = 1;
  if (progress) progress->SetTotal(tiles->grid().tile_count());
  for (std::uint32_t index = 0; index < tiles->grid().tile_count(); ++index) {
    if (cancel && cancel->load(std::memory_order_relaxed))
      return Status::Cancelled("plane extraction cancelled");
    ASBUILT_ASSIGN_OR_RETURN(const auto tile, graph.Tile(index));
    if (!tile) {
      if (progress) progress->Advance(1);
      continue;
    }
    seeds.clear();
    for (std::uint32_t i = 0; i < tile->size(); ++i) {
      const auto& n = tile->normals[i];
      if ((tile->flags[i] & kFlagOutlier) || (n[0] == 0 && n[1] == 0 && n[2] == 0)) continue;
      ++result.points;
      if (tile->confidence[i] < options.k_t) {
        ++result.below_k_t;
        continue;
      }
      seeds.emplace_back(tile->confidence[i], i);
    }
    std::stable_sort(seeds.begin(), seeds.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    for (const auto& [confidence, i] : seeds) {
      const SurfacePoint p{index, i};
      if (graph.Label(p) != 0) continue;
      const auto& n = tile->normals[i];
      const ClusterPoint seed{p, tile->positions[i], {n[0], n[1], n[2]}, confidence};
      ASBUILT_ASSIGN_OR_RETURN(auto cluster, grower.Grow(seed, next_label++));
      if (cluster) clusters.push_back(std::move(*cluster));
      if (next_label >= kDiscarded) return Status::Unsupported("more than 4e9 clusters");
    }
    if (progress) progress->Advance(1, tile->size());
  }
  ASBUILT_RETURN_IF_ERROR(maps.status());
  result.tiles_read = tiles->tiles_decoded();
  Finish(clusters, options, result);
  return result;
}

Result<GaussMapPlanes> FindMeshPlanes(std::span<const Vec3> vertices,
                                      std::span<const std::array<std::uint32_t, 3>> triangles,
                                      const GaussMapOptions& options) {
  ASBUILT_RETURN_IF_ERROR(CheckGaussMapOptions(options));
  ASBUILT_ASSIGN_OR_RETURN(MeshGraph graph, BuildMeshGraph(vertices, triangles));
  GaussMapPlanes result;
  std::vector<std::uint32_t> order;
  for (std::uint32_t v = 0; v < graph.points.size(); ++v) {
    const ClusterPoint& p = graph.points[v];
    if (Dot(p.normal, p.normal) < 0.5) continue;
    ++result.points;
    if (p.confidence < options.k_t) {
      ++result.below_k_t;
      continue;
    }
    order.push_back(v);
  }
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return graph.points[a].confidence > graph.points[b].confidence;
  });
  ClusterGrower grower(graph, options, result);
  std::vector<PlaneAccumulator> clusters;
  std::uint32_t next_label = 1;
  for (const std::uint32_t v : order) {
    if (graph.labels[v] != 0) continue;
    ASBUILT_ASSIGN_OR_RETURN(auto cluster, grower.Grow(graph.points[v], next_label++));
    if (cluster) clusters.push_back(std::move(*cluster));
  }
  Finish(clusters, options, result);
  return result;
}

}  // namespace asbuilt
