#include "algorithms/registration/model_planes.hpp"

#include <algorithm>
#include <cmath>
#include <span>

#include "algorithms/model/solids/model_export.hpp"
#include "algorithms/model/solids/planar_faces.hpp"

namespace asbuilt {
namespace {

double Distance(const Vec3& a, const Vec3& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

// Points on the triangle on a barycentric grid no coarser than `step`.
void SampleTriangle(const Vec3& a, const Vec3& b, const Vec3& c, double step, const Vec3& normal,
                    PlaneAccumulator& cluster) {
  const double longest = std::max({Distance(a, b), Distance(b, c), Distance(c, a)});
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

}  // namespace

Result<GaussMapPlanes> FindMeshFacePlanes(std::span<const Vec3> vertices,
                                          std::span<const std::array<std::uint32_t, 3>> triangles,
                                          const GaussMapOptions& options,
                                          std::size_t max_triangles) {
  ASBUILT_RETURN_IF_ERROR(CheckGaussMapOptions(options));
  if (triangles.size() > max_triangles)
    return Status::InvalidArgument("face planes: " + std::to_string(triangles.size()) +
                                   " triangles, more than " + std::to_string(max_triangles));
  GaussMapPlanes result;
  std::vector<PlaneAccumulator> clusters;
  for (std::size_t k = 0; k < triangles.size(); ++k) {
    for (const std::uint32_t i : triangles[k])
      if (i >= vertices.size())
        return Status::InvalidArgument("face planes: triangle " + std::to_string(k) +
                                       " names vertex " + std::to_string(i) + " of " +
                                       std::to_string(vertices.size()));
    const Vec3 &a = vertices[triangles[k][0]], &b = vertices[triangles[k][1]],
               &c = vertices[triangles[k][2]];
    const Vec3 u{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    Vec3 n{u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
    const double norm = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(norm > 1e-12)) continue;  // degenerate: no plane
    for (double& x : n)
      x /= norm;
    PlaneAccumulator cluster(options.support_cell);
    SampleTriangle(a, b, c, options.support_cell / 2, n, cluster);
    result.points += cluster.size();
    ++result.clusters;
    clusters.push_back(std::move(cluster));
  }
  return PlanesOf(clusters, options, std::move(result));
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
