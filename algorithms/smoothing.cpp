#include "algorithms/smoothing.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "engine/tile_context.hpp"

namespace asbuilt {
namespace {

// Weighted least squares of w over the basis (1, u, v, u², uv, v²), dropping to the plane
// (1, u, v) and then the weighted mean when the window cannot carry the quadratic (too few
// points with weight, or points on a line). Returns false when no weight is left at all.
bool SolveHeightField(const SurfaceFitScratch& s, std::size_t n, double a[6]) {
  std::fill(a, a + 6, 0.0);
  std::size_t weighted = 0;
  for (std::size_t i = 0; i < n; ++i)
    weighted += s.work[i] > 0;
  if (weighted == 0) return false;
  for (const int params : {6, 3}) {
    if (weighted < static_cast<std::size_t>(params) + (params == 6 ? 3 : 1)) continue;
    Eigen::Matrix<double, 6, 6> normal = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      const double weight = s.work[i];
      if (weight <= 0) continue;
      const double u = s.u[i], v = s.v[i];
      Eigen::Matrix<double, 6, 1> phi;
      phi << 1.0, u, v, u * u, u * v, v * v;
      normal.noalias() += weight * phi * phi.transpose();
      rhs.noalias() += (weight * s.w[i]) * phi;
    }
    // Normalised (u, v) keep a well-posed window near rcond 1e-2; below 1e-9 the points are
    // (nearly) on a line or a conic and the lower-order surface is the honest answer.
    if (params == 6) {
      const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(normal);
      if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || ldlt.rcond() < 1e-9) continue;
      const Eigen::Matrix<double, 6, 1> solution = ldlt.solve(rhs);
      for (int k = 0; k < 6; ++k)
        a[k] = solution[k];
    } else {
      const Eigen::Matrix3d plane = normal.topLeftCorner<3, 3>();
      const Eigen::LDLT<Eigen::Matrix3d> ldlt(plane);
      if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || ldlt.rcond() < 1e-9) continue;
      const Eigen::Vector3d solution = ldlt.solve(rhs.head<3>());
      for (int k = 0; k < 3; ++k)
        a[k] = solution[k];
    }
    return true;
  }
  double sum = 0, total = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sum += s.work[i] * s.w[i];
    total += s.work[i];
  }
  a[0] = sum / total;
  return true;
}

double Median(std::vector<double>& values, std::size_t n) {
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(n / 2);
  std::nth_element(values.begin(), middle, values.begin() + static_cast<std::ptrdiff_t>(n));
  return *middle;
}

}  // namespace

SurfaceFit FitMovingSurface(const std::array<double, 3>& q,
                            std::span<const std::array<double, 3>> neighbours,
                            const SmoothingOptions& options, double min_scale,
                            SurfaceFitScratch& s) {
  SurfaceFit fit;
  const std::size_t n = neighbours.size();
  const double range = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
  if (n < 3 || range <= 0) return fit;
  // Frame at q: b along the beam, e1 and e2 across it.
  const Eigen::Vector3d b = Eigen::Vector3d(q[0], q[1], q[2]) / range;
  Eigen::Index smallest = 0;
  b.cwiseAbs().minCoeff(&smallest);
  const Eigen::Vector3d e1 = b.cross(Eigen::Vector3d::Unit(smallest)).normalized();
  const Eigen::Vector3d e2 = b.cross(e1);
  for (auto* column : {&s.u, &s.v, &s.w, &s.chi, &s.residual, &s.work})
    column->resize(n);
  std::size_t others = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d d(neighbours[i][0] - q[0], neighbours[i][1] - q[1],
                            neighbours[i][2] - q[2]);
    s.u[i] = d.dot(e1);
    s.v[i] = d.dot(e2);
    s.w[i] = d.dot(b);
    s.chi[i] = d.squaredNorm();  // |p − q|², turned into χ below
    const double across = std::hypot(s.u[i], s.v[i]);
    if (across > 0) s.work[others++] = across;
  }
  double footprint = options.sigma_spatial;
  if (!(footprint > 0)) footprint = others > 0 ? Median(s.work, others) : 0.0;
  if (!(footprint > 0)) footprint = 1.0;
  for (std::size_t i = 0; i < n; ++i) {
    // χ(|p − q|) of eq. (4.1), a Gaussian of width S; (u, v) normalised by S for conditioning.
    s.chi[i] = std::exp(-s.chi[i] / (2 * footprint * footprint));
    s.u[i] /= footprint;
    s.v[i] /= footprint;
  }
  // Robust start: residuals about the window's median height.
  std::copy(s.w.begin(), s.w.end(), s.work.begin());
  const double start = Median(s.work, n);
  for (std::size_t i = 0; i < n; ++i)
    s.residual[i] = s.w[i] - start;
  double a[6] = {start, 0, 0, 0, 0, 0};
  double scale = min_scale;
  const bool least_squares = options.estimator == RobustEstimator::kLeastSquares;
  const int iterations = least_squares ? 1 : std::max(1, options.max_iterations);
  for (int it = 0; it < iterations; ++it) {
    std::copy(s.residual.begin(), s.residual.end(), s.work.begin());
    scale = std::max(MadScale(std::span(s.work.data(), n)), min_scale);
    for (std::size_t i = 0; i < n; ++i)
      s.work[i] = s.chi[i] * RobustWeight(options.estimator, s.residual[i], scale);
    const double previous = a[0];
    if (!SolveHeightField(s, n, a)) break;
    fit.fitted = true;
    fit.iterations = it + 1;
    for (std::size_t i = 0; i < n; ++i) {
      const double u = s.u[i], v = s.v[i];
      s.residual[i] =
          s.w[i] - (a[0] + a[1] * u + a[2] * v + a[3] * u * u + a[4] * u * v + a[5] * v * v);
    }
    if (it > 0 && std::abs(a[0] - previous) <= 1e-3 * scale) break;
  }
  if (!fit.fitted) return fit;
  std::copy(s.residual.begin(), s.residual.end(), s.work.begin());
  fit.scale = std::max(MadScale(std::span(s.work.data(), n)), min_scale);
  fit.height = a[0];
  // q sits at u = v = w = 0, so its residual is −a0; eq. (4.2) gives it zero weight past c.
  fit.outlier = std::abs(a[0]) >= kTukeyEfficiencyConstant * fit.scale;
  return fit;
}

std::string SmoothVisitor::parameters() const {
  char text[160];
  std::snprintf(text, sizeof text, "estimator=%s window=%d sigma_spatial=%.9g iterations=%d",
                options_.estimator == RobustEstimator::kTukey        ? "tukey"
                : options_.estimator == RobustEstimator::kLorentzian ? "lorentz"
                                                                     : "ls",
                options_.window, options_.sigma_spatial, options_.max_iterations);
  return text;
}

Status SmoothVisitor::CheckScan(const ScanInfo& scan) const {
  // The halo supplies T cells around the tile; a wider window would see tile-size-dependent
  // neighbourhoods.
  if (static_cast<std::uint32_t>(options_.window / 2) > scan.tile_size)
    return Status::InvalidArgument("window " + std::to_string(options_.window) +
                                   " needs more than the one-tile halo of tile size " +
                                   std::to_string(scan.tile_size));
  return Status::Ok();
}

Status SmoothVisitor::Visit(TileContext& context) const {
  const PointTile& points = context.points();
  const std::size_t n = points.size();
  std::vector<float> displacement(3 * n, 0.0f);
  std::vector<std::uint8_t> flags(points.flags);
  std::vector<std::array<double, 3>> window;
  window.reserve(static_cast<std::size_t>(options_.window) * options_.window);
  SurfaceFitScratch scratch;
  const int h = options_.window / 2;
  const double min_scale = 0.5 * points.quantum;
  for (std::uint32_t i = 0; i < n; ++i) {
    const CellCoord cell = context.Cell(i);
    window.clear();
    for (int dr = -h; dr <= h; ++dr)
      for (int dc = -h; dc <= h; ++dc)
        if (const auto p = context.At(std::int64_t{cell.column} + dc, std::int64_t{cell.row} + dr))
          window.push_back(p->Position());
    const std::array<double, 3> q = points.Position(i);
    const SurfaceFit fit = FitMovingSurface(q, window, options_, min_scale, scratch);
    if (!fit.fitted) continue;
    if (fit.outlier) {
      flags[i] |= kFlagOutlier;
      continue;
    }
    const double range = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
    for (int k = 0; k < 3; ++k)
      displacement[3 * i + k] = static_cast<float>(fit.height * q[k] / range);
  }
  LayerTile& out = context.output();
  out.channels.push_back({"displacement", 3, std::move(displacement)});
  out.channels.push_back({"flags", 1, std::move(flags)});
  return Status::Ok();
}

Result<std::unique_ptr<Visitor>> MakeSmoothVisitor(const VisitorParameters& parameters) {
  ASBUILT_RETURN_IF_ERROR(
      parameters.OnlyKeys({"estimator", "window", "sigma_spatial", "iterations"}));
  SmoothingOptions options;
  ASBUILT_ASSIGN_OR_RETURN(options.estimator,
                           ParseRobustEstimator(parameters.Text("estimator", "tukey")));
  ASBUILT_ASSIGN_OR_RETURN(const long window, parameters.Integer("window", 7, 3, 65));
  if (window % 2 == 0)
    return Status::InvalidArgument("window " + std::to_string(window) + " must be odd");
  options.window = static_cast<int>(window);
  ASBUILT_ASSIGN_OR_RETURN(options.sigma_spatial,
                           parameters.Number("sigma_spatial", 0.0, 0.0, 1000.0));
  ASBUILT_ASSIGN_OR_RETURN(const long iterations, parameters.Integer("iterations", 12, 1, 100));
  options.max_iterations = static_cast<int>(iterations);
  return std::unique_ptr<Visitor>(std::make_unique<SmoothVisitor>(options));
}

}  // namespace asbuilt
