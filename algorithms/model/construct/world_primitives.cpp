#include "algorithms/model/construct/world_primitives.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <span>
#include <string>
#include <utility>

#include "algorithms/vec3_eigen.hpp"
#include "engine/points/point_query.hpp"

namespace asbuilt {
namespace {

using model_geometry::A;
using model_geometry::E;
using model_geometry::V;

// A cylinder's or cone's axial extent kept within what its pieces' boxes span along the axis:
// the extent comes from the fit's sample and may reach past the points that were grown (a piece
// of outliers or a refit that moved the axis point), the boxes hold the points themselves.
std::pair<double, double> ExtentWithinPieces(const DetectedPrimitive& p) {
  const PrimitiveType type = p.fit.primitive.type;
  if ((type != PrimitiveType::kCylinder && type != PrimitiveType::kCone) || p.pieces.empty())
    return {p.axial_min, p.axial_max};
  const V origin = E(p.fit.primitive.axis_point), axis = E(p.fit.primitive.axis_dir).normalized();
  double lo = 1e300, hi = -1e300;
  for (const DetectedPiece& piece : p.pieces)
    for (int corner = 0; corner < 8; ++corner) {
      const V c(corner & 1 ? piece.box_max[0] : piece.box_min[0],
                corner & 2 ? piece.box_max[1] : piece.box_min[1],
                corner & 4 ? piece.box_max[2] : piece.box_min[2]);
      const double t = (c - origin).dot(axis);
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
  return {std::max(p.axial_min, lo), std::min(p.axial_max, hi)};
}

// The world box bounding a piece's scanner-frame box moved by the pose.
ModelInputPiece PieceInWorld(const DetectedPiece& piece, const std::array<double, 16>& pose) {
  V lo = V::Constant(1e300), hi = V::Constant(-1e300);
  for (int corner = 0; corner < 8; ++corner) {
    const V c(corner & 1 ? piece.box_max[0] : piece.box_min[0],
              corner & 2 ? piece.box_max[1] : piece.box_min[1],
              corner & 4 ? piece.box_max[2] : piece.box_min[2]);
    V w;
    for (int r = 0; r < 3; ++r)
      w[r] =
          pose[4 * r] * c.x() + pose[4 * r + 1] * c.y() + pose[4 * r + 2] * c.z() + pose[4 * r + 3];
    lo = lo.cwiseMin(w);
    hi = hi.cwiseMax(w);
  }
  return {A(lo), A(hi), piece.points};
}

}  // namespace

Primitive TransformPrimitive(const Primitive& surface, const std::array<double, 16>& pose) {
  Eigen::Matrix3d rotation;
  V translation;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      rotation(r, c) = pose[4 * r + c];
    translation[r] = pose[4 * r + 3];
  }
  Primitive out = surface;
  const V normal = rotation * E(surface.normal);
  out.normal = A(normal);
  out.offset = surface.offset - normal.dot(translation);  // n'·(Rp + t) + d' = n·p + d
  out.axis_point = A(rotation * E(surface.axis_point) + translation);
  out.axis_dir = A(rotation * E(surface.axis_dir));
  out.center = A(rotation * E(surface.center) + translation);
  return out;
}

std::vector<ModelInputPrimitive> WorldPrimitives(const DetectResult& detection,
                                                 std::uint32_t scan_id,
                                                 const std::array<double, 16>& pose) {
  std::vector<ModelInputPrimitive> out;
  for (const DetectedPrimitive& p : detection.primitives) {
    const auto [lo, hi] = ExtentWithinPieces(p);
    ModelInputPrimitive& world = out.emplace_back();
    world.scan_id = scan_id;
    world.label = p.id;
    world.surface = TransformPrimitive(p.fit.primitive, pose);
    world.axial_min = lo;
    world.axial_max = hi;
    world.points = p.points;
    for (const DetectedPiece& piece : p.pieces)
      world.pieces.push_back(PieceInWorld(piece, pose));
  }
  return out;
}

namespace {

// The query a box of the modelling makes.
PointQuery BoxQuery(const std::vector<std::uint32_t>& scans, const Vec3& min, const Vec3& max) {
  PointQuery query;
  query.box = {min, max};
  for (std::uint32_t id : scans)
    query.scans.push_back(std::to_string(id));
  query.limit = 4'000'000;
  return query;
}

std::vector<Vec3> Points(const Result<PointQueryResult>& result, std::uint64_t& failures) {
  std::vector<Vec3> out;
  if (!result.ok()) {
    ++failures;
    return out;
  }
  for (const ScanPointSet& scan : result->scans)
    for (std::size_t i = 0; i < scan.size(); ++i)
      out.push_back({scan.x[i], scan.y[i], scan.z[i]});
  return out;
}

}  // namespace

PointsInBox ArchivePointsInBox(const TileStore& store, std::vector<std::uint32_t> scans,
                               const std::atomic<bool>* cancel, std::uint64_t& failures) {
  return [&store, scans = std::move(scans), cancel, &failures](const Vec3& min, const Vec3& max) {
    return Points(QueryPointsInBox(store, BoxQuery(scans, min, max), cancel), failures);
  };
}

PointsInBox ArchivePointsInBox(std::vector<const TileStore*> stores,
                               std::vector<std::uint32_t> scans, const std::atomic<bool>* cancel,
                               std::uint64_t& failures) {
  return [stores = std::move(stores), scans = std::move(scans), cancel, &failures](
             const Vec3& min, const Vec3& max) {
    return Points(QueryPointsInBox(std::span<const TileStore* const>(stores),
                                   BoxQuery(scans, min, max), cancel),
                  failures);
  };
}

FlaggedPointsInBox ArchiveFlaggedPointsInBox(const TileStore& store,
                                             std::vector<std::uint32_t> scans,
                                             const std::atomic<bool>* cancel,
                                             std::uint64_t& failures) {
  return ArchiveFlaggedPointsInBox(std::vector<const TileStore*>{&store}, std::move(scans), cancel,
                                   failures);
}

FlaggedPointsInBox ArchiveFlaggedPointsInBox(std::vector<const TileStore*> stores,
                                             std::vector<std::uint32_t> scans,
                                             const std::atomic<bool>* cancel,
                                             std::uint64_t& failures) {
  return [stores = std::move(stores), scans = std::move(scans), cancel, &failures](
             const Vec3& min, const Vec3& max) {
    PointQuery query;
    query.box = {min, max};
    for (std::uint32_t id : scans)
      query.scans.push_back(std::to_string(id));
    query.limit = 4'000'000;
    query.flags = true;
    FlaggedPoints out;
    auto result = QueryPointsInBox(std::span<const TileStore* const>(stores), query, cancel);
    if (!result.ok()) {
      ++failures;
      return out;
    }
    for (const ScanPointSet& scan : result->scans)
      for (std::size_t i = 0; i < scan.size(); ++i) {
        out.points.push_back({scan.x[i], scan.y[i], scan.z[i]});
        out.flags.push_back(scan.flags[i]);
        out.scans.push_back(scan.scan);
      }
    return out;
  };
}

}  // namespace asbuilt
