#include "algorithms/registration/model_planes.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <iterator>
#include <numeric>
#include <span>
#include <utility>
#include <vector>

#include "algorithms/model/solids/model_export.hpp"
#include "algorithms/model/solids/planar_faces.hpp"
#include "storage/vec3.hpp"

namespace asbuilt {
namespace {

using vec3::Cross;
using vec3::Dot;
using vec3::Norm;
using vec3::Sub;

// Points on the triangle on a barycentric grid no coarser than `step`.
void SampleTriangle(const Vec3& a, const Vec3& b, const Vec3& c, double step, const Vec3& normal,
                    PlaneAccumulator& cluster) {
  const double longest = std::max({Norm(Sub(a, b)), Norm(Sub(b, c)), Norm(Sub(c, a))});
  const int n = std::max(1, static_cast<int>(std::ceil(longest / step)));
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j) {
      const double u = static_cast<double>(i) / n, v = static_cast<double>(j) / n;
      const double w = 1 - u - v;
      cluster.Add({w * a[0] + u * b[0] + v * c[0], w * a[1] + u * b[1] + v * c[1],
                   w * a[2] + u * b[2] + v * c[2]},
                  normal, 1.0);
    }
}

GaussMapPlanes PlanesOf(std::vector<PlaneAccumulator>& clusters, const GaussMapOptions& options,
                        GaussMapPlanes result);

// The planes of `solids` (their frame), outward normals.
Result<GaussMapPlanes> FindModelPlanes(std::span<const Solid> solids,
                                       const GaussMapOptions& options) {
  ASBUILT_RETURN_IF_ERROR(CheckGaussMapOptions(options));
  GaussMapPlanes result;
  std::vector<PlaneAccumulator> clusters;
  for (const Solid& solid : solids) {
    ASBUILT_ASSIGN_OR_RETURN(const auto faces, PlanarFaces(solid, options.support_cell / 4));
    for (const PlanarFace& face : faces) {
      PlaneAccumulator cluster(options.support_cell);
      for (const auto& t : face.mesh.triangles)
        SampleTriangle(face.mesh.vertices[t[0]], face.mesh.vertices[t[1]], face.mesh.vertices[t[2]],
                       options.support_cell / 2, face.normal, cluster);
      if (cluster.size() == 0) continue;
      result.points += cluster.size();
      ++result.clusters;
      clusters.push_back(std::move(cluster));
    }
  }
  return PlanesOf(clusters, options, std::move(result));
}

// The clusters as planes, coplanar ones merged first.
GaussMapPlanes PlanesOf(std::vector<PlaneAccumulator>& clusters, const GaussMapOptions& options,
                        GaussMapPlanes result) {
  result.merged = MergeCoplanar(clusters, options.p_t_degrees, options.merge_distance);
  for (const PlaneAccumulator& c : clusters) {
    SupportedPlane plane = c.Plane();
    plane.mean_confidence = 1;
    result.planes.push_back(plane);
    result.supports.push_back(c.Support());
  }
  return result;
}

// A triangle's unit normal (from its winding) and area; area 0 for a degenerate one.
struct Facet {
  Vec3 normal{0, 0, 0};
  double area = 0;
};

std::vector<Facet> FacetsOf(std::span<const Vec3> vertices,
                            std::span<const std::array<std::uint32_t, 3>> triangles) {
  std::vector<Facet> facets(triangles.size());
  for (std::size_t k = 0; k < triangles.size(); ++k) {
    const Vec3 &a = vertices[triangles[k][0]], &b = vertices[triangles[k][1]],
               &c = vertices[triangles[k][2]];
    const Vec3 n = Cross(Sub(b, a), Sub(c, a));
    const double norm = Norm(n);
    if (!(norm > 1e-12)) continue;  // degenerate: no plane
    facets[k] = {{n[0] / norm, n[1] / norm, n[2] / norm}, norm / 2};
  }
  return facets;
}

// Triangles of one flat face, with the area moments that tell a face from a strip of facets.
struct FlatPatch {
  std::vector<std::uint32_t> triangles;
  Vec3 reference{0, 0, 0};  // moments are taken about it, so large coordinates keep precision
  double area = 0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();   // Σ A g
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // Σ A (C + g gᵀ), C the triangle's own

  void Add(std::uint32_t t, const std::array<Vec3, 3>& v, double a) {
    triangles.push_back(t);
    Eigen::Vector3d p[3];
    for (int i = 0; i < 3; ++i)
      p[i] = {v[i][0] - reference[0], v[i][1] - reference[1], v[i][2] - reference[2]};
    const Eigen::Vector3d g = (p[0] + p[1] + p[2]) / 3;
    // A uniform triangle's covariance about its centroid: (1/12) Σ (v_i − g)(v_i − g)ᵀ.
    Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
    for (const auto& q : p)
      c += (q - g) * (q - g).transpose();
    area += a;
    first += a * g;
    second += a * (c / 12 + g * g.transpose());
  }
  // The width across the face: √(12 λ₂) of its area's covariance (a w × l rectangle: w, l ≥ w).
  double Width() const {
    if (!(area > 0)) return 0;
    const Eigen::Vector3d mean = first / area;
    const Eigen::Matrix3d cov = second / area - mean * mean.transpose();
    const Eigen::Vector3d values =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvalues();
    return std::sqrt(12 * std::max(0.0, values[1]));
  }
};

// For each triangle, the triangles sharing one of its edges (compressed rows).
struct EdgeNeighbours {
  std::vector<std::uint32_t> start, neighbours;
};

EdgeNeighbours EdgeNeighboursOf(std::span<const std::array<std::uint32_t, 3>> triangles) {
  std::vector<std::pair<std::uint64_t, std::uint32_t>> edges;
  edges.reserve(3 * triangles.size());
  for (std::size_t k = 0; k < triangles.size(); ++k)
    for (int e = 0; e < 3; ++e) {
      const std::uint64_t a = triangles[k][e], b = triangles[k][(e + 1) % 3];
      edges.push_back({std::min(a, b) << 32 | std::max(a, b), static_cast<std::uint32_t>(k)});
    }
  std::sort(edges.begin(), edges.end());
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j].first == edges[i].first)
      ++j;
    for (std::size_t x = i; x < j; ++x)
      for (std::size_t y = i; y < j; ++y)
        if (edges[x].second != edges[y].second) pairs.push_back({edges[x].second, edges[y].second});
    i = j;
  }
  std::sort(pairs.begin(), pairs.end());
  EdgeNeighbours out;
  out.start.assign(triangles.size() + 1, 0);
  for (const auto& [from, to] : pairs)
    ++out.start[from + 1];
  for (std::size_t k = 0; k < triangles.size(); ++k)
    out.start[k + 1] += out.start[k];
  out.neighbours.reserve(pairs.size());
  for (const auto& [from, to] : pairs)
    out.neighbours.push_back(to);
  return out;
}

// The mesh's flat patches, largest first, each grown from its largest free triangle over shared
// edges while a triangle keeps within p_T and `merge_distance` of that seed's plane.
std::vector<FlatPatch> GrowFlatPatches(std::span<const Vec3> vertices,
                                       std::span<const std::array<std::uint32_t, 3>> triangles,
                                       const std::vector<Facet>& facets,
                                       const GaussMapOptions& options) {
  const EdgeNeighbours adjacency = EdgeNeighboursOf(triangles);
  std::vector<std::uint32_t> order;
  for (std::uint32_t k = 0; k < triangles.size(); ++k)
    if (facets[k].area > 0) order.push_back(k);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return facets[a].area > facets[b].area;
  });
  const double cos_pt = std::cos(options.p_t_degrees * M_PI / 180);
  std::vector<bool> taken(triangles.size(), false);
  std::vector<FlatPatch> patches;
  std::vector<std::uint32_t> frontier;
  const auto corners = [&](std::uint32_t t) {
    return std::array<Vec3, 3>{vertices[triangles[t][0]], vertices[triangles[t][1]],
                               vertices[triangles[t][2]]};
  };
  for (const std::uint32_t seed : order) {
    if (taken[seed]) continue;
    const Vec3 normal = facets[seed].normal, origin = vertices[triangles[seed][0]];
    FlatPatch patch;
    patch.reference = origin;
    taken[seed] = true;
    frontier.assign(1, seed);
    while (!frontier.empty()) {
      const std::uint32_t t = frontier.back();
      frontier.pop_back();
      patch.Add(t, corners(t), facets[t].area);
      for (std::uint32_t e = adjacency.start[t]; e < adjacency.start[t + 1]; ++e) {
        const std::uint32_t q = adjacency.neighbours[e];
        if (taken[q] || facets[q].area == 0 || Dot(facets[q].normal, normal) < cos_pt) continue;
        bool on_plane = true;
        for (const Vec3& v : corners(q))
          on_plane = on_plane && std::abs(Dot(normal, Sub(v, origin))) <= options.merge_distance;
        if (!on_plane) continue;
        taken[q] = true;
        frontier.push_back(q);
      }
    }
    patches.push_back(std::move(patch));
  }
  std::stable_sort(patches.begin(), patches.end(),
                   [](const FlatPatch& a, const FlatPatch& b) { return a.area > b.area; });
  return patches;
}

// `faces` with `clustered`'s planes joined: one lying on a face plane adds its points and support
// to it, the rest are appended; most points first.
GaussMapPlanes JoinPlanes(GaussMapPlanes faces, GaussMapPlanes clustered, double angle_degrees,
                          double distance) {
  const double cos_angle = std::cos(angle_degrees * M_PI / 180);
  const std::size_t face_count = faces.planes.size();
  for (std::size_t c = 0; c < clustered.planes.size(); ++c) {
    const SupportedPlane& p = clustered.planes[c];
    std::size_t on = face_count;
    for (std::size_t f = 0; f < face_count && on == face_count; ++f) {
      const SupportedPlane& q = faces.planes[f];
      if (Dot(p.normal, q.normal) >= cos_angle &&
          std::abs(Dot(q.normal, p.centroid) + q.offset) <= std::max(distance, 3 * q.rms) &&
          std::abs(Dot(p.normal, q.centroid) + p.offset) <= std::max(distance, 3 * p.rms))
        on = f;
    }
    if (on == face_count) {
      faces.planes.push_back(p);
      faces.supports.push_back(std::move(clustered.supports[c]));
      continue;
    }
    faces.planes[on].points += p.points;
    PlaneSupport& into = faces.supports[on];
    const std::vector<std::uint64_t>& more = clustered.supports[c].voxels;
    std::vector<std::uint64_t> both;
    std::set_union(into.voxels.begin(), into.voxels.end(), more.begin(), more.end(),
                   std::back_inserter(both));
    into.voxels = std::move(both);
    ++faces.merged;
  }
  std::vector<std::size_t> order(faces.planes.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return faces.planes[a].points > faces.planes[b].points;
  });
  GaussMapPlanes joined = faces;
  joined.planes.clear();
  joined.supports.clear();
  for (const std::size_t k : order) {
    joined.planes.push_back(faces.planes[k]);
    joined.supports.push_back(std::move(faces.supports[k]));
  }
  joined.points += clustered.points;
  joined.below_k_t += clustered.below_k_t;
  joined.clusters += clustered.clusters;
  joined.discarded_clusters += clustered.discarded_clusters;
  joined.discarded_points += clustered.discarded_points;
  joined.merged += clustered.merged;
  return joined;
}
}  // namespace

Result<GaussMapPlanes> FindMeshFacePlanes(std::span<const Vec3> vertices,
                                          std::span<const std::array<std::uint32_t, 3>> triangles,
                                          const GaussMapOptions& options, double min_face_width,
                                          std::size_t max_faces) {
  ASBUILT_RETURN_IF_ERROR(CheckGaussMapOptions(options));
  if (!(min_face_width >= 0))
    return Status::InvalidArgument("face planes: the smallest face width must be 0 or more");
  for (std::size_t k = 0; k < triangles.size(); ++k)
    for (const std::uint32_t i : triangles[k])
      if (i >= vertices.size())
        return Status::InvalidArgument("face planes: triangle " + std::to_string(k) +
                                       " names vertex " + std::to_string(i) + " of " +
                                       std::to_string(vertices.size()));
  const std::vector<Facet> facets = FacetsOf(vertices, triangles);
  std::vector<FlatPatch> patches = GrowFlatPatches(vertices, triangles, facets, options);
  GaussMapPlanes result;
  std::vector<FlatPatch> kept;
  for (FlatPatch& patch : patches) {
    if (patch.Width() >= min_face_width && kept.size() < max_faces) {
      kept.push_back(std::move(patch));
    } else {
      ++result.discarded_clusters;
      result.discarded_points += patch.triangles.size();
    }
  }
  std::vector<PlaneAccumulator> clusters;
  for (const FlatPatch& patch : kept) {
    PlaneAccumulator cluster(options.support_cell);
    for (const std::uint32_t t : patch.triangles)
      SampleTriangle(vertices[triangles[t][0]], vertices[triangles[t][1]],
                     vertices[triangles[t][2]], options.support_cell / 2, facets[t].normal,
                     cluster);
    result.points += cluster.size();
    ++result.clusters;
    clusters.push_back(std::move(cluster));
  }
  return PlanesOf(clusters, options, std::move(result));
}

Result<GaussMapPlanes> FindMeshModelPlanes(std::span<const Vec3> vertices,
                                           std::span<const std::array<std::uint32_t, 3>> triangles,
                                           const GaussMapOptions& options) {
  GaussMapOptions face_options = options;
  face_options.p_t_degrees = GaussMapOptions::ForModels().p_t_degrees;
  ASBUILT_ASSIGN_OR_RETURN(GaussMapPlanes faces,
                           FindMeshFacePlanes(vertices, triangles, face_options));
  ASBUILT_ASSIGN_OR_RETURN(GaussMapPlanes clustered, FindMeshPlanes(vertices, triangles, options));
  return JoinPlanes(std::move(faces), std::move(clustered),
                    std::max(options.p_t_degrees, face_options.p_t_degrees),
                    options.merge_distance);
}

Result<GaussMapPlanes> FindStepPlanes(const std::string& path, const GaussMapOptions& options) {
  ASBUILT_ASSIGN_OR_RETURN(const auto step, ReadStepSolids(path));
  std::vector<Solid> solids;
  for (const StepSolid& s : step)
    solids.push_back(s.solid);
  if (solids.empty()) return Status::BadInput("'" + path + "' holds no solid");
  return FindModelPlanes(solids, options);
}

}  // namespace asbuilt
