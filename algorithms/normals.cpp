#include "algorithms/normals.hpp"

#include <Eigen/Dense>
#include <vector>

#include "engine/tile_context.hpp"

namespace asbuilt {

NormalEstimate EstimateNormal(std::span<const std::array<double, 3>> points,
                              const std::array<double, 3>& at,
                              const std::array<double, 3>& viewpoint) {
  NormalEstimate estimate;
  if (points.size() < 3) return estimate;
  // Centred about the first point before averaging, so far-away scans keep their precision.
  const Eigen::Vector3d origin(points[0][0], points[0][1], points[0][2]);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points)
    mean += Eigen::Vector3d(p[0], p[1], p[2]) - origin;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d d = Eigen::Vector3d(p[0], p[1], p[2]) - origin - mean;
    covariance.noalias() += d * d.transpose();
  }
  covariance /= static_cast<double>(points.size());  // eq. (4.1)
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  if (solver.info() != Eigen::Success) return estimate;
  const Eigen::Vector3d lambda = solver.eigenvalues().cwiseMax(0.0);  // ascending
  const double sum = lambda.sum();
  if (!(sum > 0)) return estimate;
  Eigen::Vector3d normal = solver.eigenvectors().col(0).normalized();
  const Eigen::Vector3d to_viewpoint(viewpoint[0] - at[0], viewpoint[1] - at[1],
                                     viewpoint[2] - at[2]);
  if (normal.dot(to_viewpoint) < 0) normal = -normal;
  estimate.normal = {normal.x(), normal.y(), normal.z()};
  estimate.confidence = 1.0 - 3.0 * lambda[0] / sum;  // eq. (4.2)
  estimate.estimated = true;
  return estimate;
}

Status NormalsVisitor::CheckScan(const ScanInfo& scan) const {
  if (static_cast<std::uint32_t>(window_ / 2) > scan.tile_size)
    return Status::InvalidArgument("window " + std::to_string(window_) +
                                   " needs more than the one-tile halo of tile size " +
                                   std::to_string(scan.tile_size));
  return Status::Ok();
}

Status NormalsVisitor::Visit(TileContext& context) const {
  const PointTile& points = context.points();
  const std::size_t n = points.size();
  std::vector<float> normals(3 * n, 0.0f), confidence(n, 0.0f);
  std::vector<std::array<double, 3>> window;
  const int h = window_ / 2;
  for (std::uint32_t i = 0; i < n; ++i) {
    const CellCoord cell = context.Cell(i);
    window.clear();
    for (int dr = -h; dr <= h; ++dr)
      for (int dc = -h; dc <= h; ++dc) {
        const auto p = context.At(std::int64_t{cell.column} + dc, std::int64_t{cell.row} + dr);
        if (p && !(p->tile->flags[p->index] & kFlagOutlier)) window.push_back(p->Position());
      }
    const NormalEstimate estimate = EstimateNormal(window, points.Position(i), {0, 0, 0});
    if (!estimate.estimated) continue;
    for (int k = 0; k < 3; ++k)
      normals[3 * i + k] = static_cast<float>(estimate.normal[k]);
    confidence[i] = static_cast<float>(estimate.confidence);
  }
  LayerTile& out = context.output();
  out.channels.push_back({"normal", 3, std::move(normals)});
  out.channels.push_back({"confidence", 1, std::move(confidence)});
  return Status::Ok();
}

Result<std::unique_ptr<Visitor>> MakeNormalsVisitor(const VisitorParameters& parameters) {
  ASBUILT_RETURN_IF_ERROR(parameters.OnlyKeys({"window"}));
  ASBUILT_ASSIGN_OR_RETURN(const long window, parameters.Integer("window", 5, 3, 65));
  if (window % 2 == 0)
    return Status::InvalidArgument("window " + std::to_string(window) + " must be odd");
  return std::unique_ptr<Visitor>(std::make_unique<NormalsVisitor>(static_cast<int>(window)));
}

}  // namespace asbuilt
