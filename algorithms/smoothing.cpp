#include "algorithms/smoothing.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "engine/visit/tile_context.hpp"

namespace asbuilt {
namespace {

template <typename Ldlt>
bool WellPosed(const Ldlt& ldlt) {
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return false;
  const auto d = ldlt.vectorD();
  const double largest = d.maxCoeff();
  return largest > 0 && d.minCoeff() >= 1e-9 * largest;
}

// Weighted least squares of w over the basis (1, u, v, u², uv, v²), dropping to the plane
// (1, u, v) and then the weighted mean when the window cannot carry the quadratic (too few
// points with weight, or points on a line). Returns false when no weight is left at all.
bool SolveHeightField(const SurfaceFitScratch& s, std::size_t n, double a[6], int max_params) {
  std::fill(a, a + 6, 0.0);
  std::size_t weighted = 0;
  for (std::size_t i = 0; i < n; ++i)
    weighted += s.work[i] > 0 ? 1 : 0;
  if (weighted == 0) return false;
  for (const int params : {6, 3}) {
    if (params > max_params) continue;
    if (weighted < static_cast<std::size_t>(params) + (params == 6 ? 3 : 1)) continue;
    // The normal equations' upper triangle: the basis products are moments of (u, v) up to
    // degree 4, so 15 weighted sums give all 21 entries.
    double m[15] = {};  // 1 u v uu uv vv uuu uuv uvv vvv uuuu uuuv uuvv uvvv vvvv
    double r[6] = {};   // w·(1 u v uu uv vv)
    for (std::size_t i = 0; i < n; ++i) {
      const double weight = s.work[i];  // a zero weight adds exact zeros: no branch needed
      const double u = s.u[i], v = s.v[i], uu = u * u, uv = u * v, vv = v * v;
      const double wu = weight * u, wv = weight * v, wuu = weight * uu, wuv = weight * uv,
                   wvv = weight * vv;
      m[0] += weight, m[1] += wu, m[2] += wv, m[3] += wuu, m[4] += wuv, m[5] += wvv;
      m[6] += wuu * u, m[7] += wuu * v, m[8] += wvv * u, m[9] += wvv * v;
      m[10] += wuu * uu, m[11] += wuu * uv, m[12] += wuu * vv, m[13] += wuv * vv, m[14] += wvv * vv;
      const double ww = weight * s.w[i];
      r[0] += ww, r[1] += ww * u, r[2] += ww * v, r[3] += ww * uu, r[4] += ww * uv, r[5] += ww * vv;
    }
    Eigen::Matrix<double, 6, 6> normal;
    normal << m[0], m[1], m[2], m[3], m[4], m[5],  //
        m[1], m[3], m[4], m[6], m[7], m[8],        //
        m[2], m[4], m[5], m[7], m[8], m[9],        //
        m[3], m[6], m[7], m[10], m[11], m[12],     //
        m[4], m[7], m[8], m[11], m[12], m[13],     //
        m[5], m[8], m[9], m[12], m[13], m[14];
    const Eigen::Matrix<double, 6, 1> rhs(r);
    // Normalised (u, v) keep a well-posed window near a pivot ratio of 1e-2; below 1e-9 the
    // points are (nearly) on a line or a conic and the lower-order surface is the honest
    // answer. The ratio of the smallest to the largest pivot of the (pivoting) LDLT bounds the
    // reciprocal condition number from above and costs nothing, where Eigen's rcond() estimate
    // costs more than the factorisation.
    if (params == 6) {
      const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(normal);
      if (!WellPosed(ldlt)) continue;
      const Eigen::Matrix<double, 6, 1> solution = ldlt.solve(rhs);
      for (int k = 0; k < 6; ++k)
        a[k] = solution[k];
    } else {
      const Eigen::Matrix3d plane = normal.topLeftCorner<3, 3>();
      const Eigen::LDLT<Eigen::Matrix3d> ldlt(plane);
      if (!WellPosed(ldlt)) continue;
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

// How many of the n points lie strictly closer than `record` to the plane w = c0 + c1·u + c2·v
// (written for the vectoriser: no stores, restrict pointers, and a sum of 1.0s, exact below
// 2^53, because SSE2 has no 64-bit integer compare to turn a double comparison into a count).
std::size_t CountBelow(const double* __restrict u, const double* __restrict v,
                       const double* __restrict w, std::size_t n, const double c[3],
                       double record) {
  const double c0 = c[0], c1 = c[1], c2 = c[2];
  double below = 0;
  for (std::size_t t = 0; t < n; ++t)
    below += std::abs(w[t] - (c0 + c1 * u[t] + c2 * v[t])) < record ? 1.0 : 0.0;
  return static_cast<std::size_t>(below);
}

// The start of the redescending estimators: the plane w = c0 + c1·u + c2·v, in q's beam frame,
// of least 30 %-quantile absolute residual (least quantile of squares, Rousseeuw & Leroy) among
// planes through fixed pseudo-random triples of the window (deterministic, so a window gives
// the same start whatever the tiling). It follows a surface that holds 30 % of the window or
// more even where the rest lies on another surface: at a crease, or at a silhouette whose mixed
// pixels leave no surface a majority, where the least median and least squares start between
// the two and a scale taken from there would keep the compromise. Fills s.residual and a[0..2];
// returns the scale: the quantile over its Gaussian value Φ⁻¹(0.65) = 0.385 σ, with the
// small-sample factor 1 + 5/(n − 3).
double RobustStartPlane(SurfaceFitScratch& s, std::size_t n, std::size_t self, double a[6]) {
  constexpr double kQuantile = 0.3, kGaussianQuantile = 0.3853;
  const std::size_t h =
      std::min(n - 1, static_cast<std::size_t>(kQuantile * static_cast<double>(n)));
  // The triples depend on n alone: drawn once per window size and kept in the scratch.
  if (s.triples_for != n) {
    const int candidates = n > 3 ? 24 : 1;
    std::uint64_t state = 0x9e3779b97f4a7c15ull;
    auto next = [&] {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      return static_cast<std::uint32_t>((state >> 33) % n);
    };
    s.triples.clear();
    for (int k = 0; k < candidates; ++k) {
      const std::uint32_t i = k == 0 ? 0 : next(),
                          j = k == 0 ? static_cast<std::uint32_t>(n / 2) : next(),
                          l = k == 0 ? static_cast<std::uint32_t>(n - 1) : next();
      if (i != j && j != l && i != l) s.triples.push_back({i, j, l});
    }
    s.triples_for = n;
  }
  double best = INFINITY, plane[3] = {0, 0, 0};
  double best_own = INFINITY, own[3] = {0, 0, 0};
  for (const auto& [i, j, l] : s.triples) {
    // The plane through the three points, by Cramer's rule on the differences from point i.
    const double du1 = s.u[j] - s.u[i], dv1 = s.v[j] - s.v[i], dw1 = s.w[j] - s.w[i];
    const double du2 = s.u[l] - s.u[i], dv2 = s.v[l] - s.v[i], dw2 = s.w[l] - s.w[i];
    const double determinant = du1 * dv2 - du2 * dv1;
    if (std::abs(determinant) < 1e-6) continue;  // (u, v) normalised: ~1 is typical
    double c[3];
    c[1] = (dw1 * dv2 - dw2 * dv1) / determinant;
    c[2] = (du1 * dw2 - du2 * dw1) / determinant;
    c[0] = s.w[i] - c[1] * s.u[i] - c[2] * s.v[i];
    // The candidate can only win when its h-th smallest residual is below both records, that
    // is when more than h residuals are: counting is a fraction of the selection's cost, and
    // after the first candidates most are rejected by it (the choice is exactly the same).
    // The own record is in reach only when q's residual passes its test at a quantile below
    // that record.
    const double r_self =
        self < n ? std::abs(s.w[self] - (c[0] + c[1] * s.u[self] + c[2] * s.v[self])) : INFINITY;
    const bool own_possible = r_self < 2.5 * best_own / kGaussianQuantile;
    const double record = own_possible ? std::max(best, best_own) : best;
    // A counting pass (vectorised) rejects most candidates; for the others the residuals below
    // the record are gathered: when more than h are, the h-th smallest of all is the h-th
    // smallest of those, a shorter selection.
    std::size_t below = CountBelow(s.u.data(), s.v.data(), s.w.data(), n, c, record);
    if (below <= h) continue;
    below = 0;
    for (std::size_t t = 0; t < n; ++t) {
      const double r = std::abs(s.w[t] - (c[0] + c[1] * s.u[t] + c[2] * s.v[t]));
      if (r < record) s.select[below++] = r;
    }
    const auto at = s.select.begin() + static_cast<std::ptrdiff_t>(h);
    std::nth_element(s.select.begin(), at, s.select.begin() + static_cast<std::ptrdiff_t>(below));
    if (*at < best) {
      best = *at;
      plane[0] = c[0];
      plane[1] = c[1];
      plane[2] = c[2];
    }
    if (self < n && r_self <= 2.5 * *at / kGaussianQuantile && *at < best_own) {
      best_own = *at;
      own[0] = c[0];
      own[1] = c[1];
      own[2] = c[2];
    }
  }
  // A surface through q that is nearly as well supported wins: q on the minority side of a
  // silhouette (a pipe before a wall) keeps its own surface instead of being flagged.
  if (std::isfinite(best_own) && best_own <= 4 * best) {
    best = best_own;
    std::copy(own, own + 3, plane);
  }
  const bool no_plane = !std::isfinite(best);
  if (no_plane) {  // (nearly) collinear window: start from the median height
    std::copy(s.w.begin(), s.w.begin() + static_cast<std::ptrdiff_t>(n), s.work.begin());
    plane[0] = Median(s.work, n);
  }
  for (std::size_t t = 0; t < n; ++t)
    s.residual[t] = s.w[t] - (plane[0] + plane[1] * s.u[t] + plane[2] * s.v[t]);
  a[0] = plane[0];
  a[1] = plane[1];
  a[2] = plane[2];
  if (no_plane) {
    std::copy(s.residual.begin(), s.residual.begin() + static_cast<std::ptrdiff_t>(n),
              s.work.begin());
    return MadScale(std::span(s.work.data(), n));
  }
  const double dof = n > 3 ? static_cast<double>(n - 3) : 1.0;
  return (1 + 5 / dof) * best / kGaussianQuantile;
}

}  // namespace

namespace {

// weight[i] = chi[i] · w(residual[i]) for the estimator at `scale` (robust_weights.hpp's
// functions, with the cut-off's reciprocal hoisted out of the loop).
void RobustWeights(RobustEstimator estimator, double scale, const double* residual,
                   const double* chi, double* weight, std::size_t n) {
  switch (estimator) {
    case RobustEstimator::kTukey: {
      const double c = kTukeyEfficiencyConstant * scale, inverse = 1.0 / (c * c);
      for (std::size_t i = 0; i < n; ++i) {
        const double u = 1.0 - residual[i] * residual[i] * inverse;
        weight[i] = u > 0 ? chi[i] * u * u : 0.0;
      }
      return;
    }
    case RobustEstimator::kLorentzian: {
      const double inverse = 1.0 / (2.0 * scale * scale);
      for (std::size_t i = 0; i < n; ++i)
        weight[i] = chi[i] / (1.0 + residual[i] * residual[i] * inverse);
      return;
    }
    case RobustEstimator::kLeastSquares:
      std::copy(chi, chi + n, weight);
      return;
  }
}

// (u, v, w) of the neighbours in the frame (e1, e2, axis) at q, (u, v) divided by `footprint`.
void ToFrame(std::span<const std::array<double, 3>> neighbours, const std::array<double, 3>& q,
             const Eigen::Vector3d& e1, const Eigen::Vector3d& e2, const Eigen::Vector3d& axis,
             double footprint, SurfaceFitScratch& s) {
  for (std::size_t i = 0; i < neighbours.size(); ++i) {
    const Eigen::Vector3d d(neighbours[i][0] - q[0], neighbours[i][1] - q[1],
                            neighbours[i][2] - q[2]);
    s.u[i] = d.dot(e1) / footprint;
    s.v[i] = d.dot(e2) / footprint;
    s.w[i] = d.dot(axis);
  }
}

void Across(const Eigen::Vector3d& axis, Eigen::Vector3d& e1, Eigen::Vector3d& e2) {
  Eigen::Index smallest = 0;
  axis.cwiseAbs().minCoeff(&smallest);
  e1 = axis.cross(Eigen::Vector3d::Unit(smallest)).normalized();
  e2 = axis.cross(e1);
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
  for (auto* column : {&s.u, &s.v, &s.w, &s.chi, &s.residual, &s.work, &s.select})
    column->resize(n);
  // Stage 1, in the beam frame at q (b along the beam, e1 and e2 across it): the window's
  // footprint, χ, and a start plane.
  const Eigen::Vector3d b = Eigen::Vector3d(q[0], q[1], q[2]) / range;
  Eigen::Vector3d e1, e2;
  Across(b, e1, e2);
  ToFrame(neighbours, q, e1, e2, b, 1.0, s);
  std::size_t others = 0, self = n;
  for (std::size_t i = 0; i < n && self == n; ++i)
    if (s.u[i] == 0 && s.v[i] == 0 && s.w[i] == 0) self = i;
  for (std::size_t i = 0; i < n; ++i) {
    const double across = std::sqrt(s.u[i] * s.u[i] + s.v[i] * s.v[i]);
    if (across > 0) s.work[others++] = across;
  }
  double footprint = options.sigma_spatial;
  if (!(footprint > 0)) footprint = others > 0 ? Median(s.work, others) : 0.0;
  if (!(footprint > 0)) footprint = 1.0;
  for (std::size_t i = 0; i < n; ++i) {
    s.u[i] /= footprint;  // (u, v) normalised by S for conditioning
    s.v[i] /= footprint;
  }
  const bool least_squares = options.estimator == RobustEstimator::kLeastSquares;
  double a[6] = {0, 0, 0, 0, 0, 0};
  double scale = min_scale;
  if (least_squares) {
    // The MLS reference plane: least squares weighted by the Gaussian across the beam.
    for (std::size_t i = 0; i < n; ++i)
      s.work[i] = std::exp(-0.5 * (s.u[i] * s.u[i] + s.v[i] * s.v[i]));
    if (!SolveHeightField(s, n, a, 3)) return fit;
  } else {
    scale = RobustStartPlane(s, n, self, a);
  }
  // Stage 2, in the frame of the start plane's normal: the quadratic is a height field over the
  // surface's own tangent plane, so it holds up to grazing incidence (a pipe near its
  // silhouette), where a height field along the beam turns vertical.
  Eigen::Vector3d normal = b - (a[1] / footprint) * e1 - (a[2] / footprint) * e2;
  normal.normalize();
  const double cosine = normal.dot(b);  // > 0: the plane is a graph over (e1, e2)
  const double offset = a[0] * cosine;  // the start plane is w' = offset in the new frame
  Across(normal, e1, e2);
  ToFrame(neighbours, q, e1, e2, normal, footprint, s);
  for (std::size_t i = 0; i < n; ++i) {
    s.residual[i] = s.w[i] - offset;
    // χ(|p − r|) of eq. (4.1), a Gaussian of width S about the reference point r = q projected
    // onto the start plane (Levin's MLS): about q itself an outlier q would only see itself.
    const double d2 =
        (s.u[i] * s.u[i] + s.v[i] * s.v[i]) * footprint * footprint + s.residual[i] * s.residual[i];
    s.chi[i] = std::exp(-d2 / (2 * footprint * footprint));
  }
  scale = std::max(scale * cosine, min_scale);
  std::fill(a, a + 6, 0.0);
  a[0] = offset;
  const int iterations = least_squares ? 1 : std::max(1, options.max_iterations);
  for (int it = 0; it < iterations; ++it) {
    if (it > 0) {
      // The scale may only shrink: re-estimating it from a compromise fit could otherwise keep a
      // wrong surface self-consistent; it shrinks as the quadratic explains curvature.
      // It shrinks only when more than half the residuals lie inside the current scale's
      // median (|r| < scale / 1.4826): counting that first skips the selection when it would
      // not change the scale (the result is the same).
      // The median is then the (n/2)-th smallest of those residuals.
      const double median_bound = scale / 1.4826;
      std::size_t inside = 0;
      for (std::size_t i = 0; i < n; ++i)
        inside += std::abs(s.residual[i]) < median_bound ? 1 : 0;
      if (inside > n / 2) {
        inside = 0;
        for (std::size_t i = 0; i < n; ++i)
          if (std::abs(s.residual[i]) < median_bound) s.select[inside++] = std::abs(s.residual[i]);
        const auto middle = s.select.begin() + static_cast<std::ptrdiff_t>(n / 2);
        std::nth_element(s.select.begin(), middle,
                         s.select.begin() + static_cast<std::ptrdiff_t>(inside));
        scale = std::clamp(1.4826 * *middle, min_scale, scale);
      }
    }
    RobustWeights(options.estimator, scale, s.residual.data(), s.chi.data(), s.work.data(), n);
    const double previous = a[0];
    if (!SolveHeightField(s, n, a, 6)) break;
    fit.fitted = true;
    fit.iterations = it + 1;
    for (std::size_t i = 0; i < n; ++i) {
      const double u = s.u[i], v = s.v[i];
      s.residual[i] =
          s.w[i] - (a[0] + a[1] * u + a[2] * v + a[3] * u * u + a[4] * u * v + a[5] * v * v);
    }
    // Converged when q's height moves by less than 1 % of the noise scale.
    if (it > 0 && std::abs(a[0] - previous) <= 1e-2 * scale) break;
  }
  if (!fit.fitted) return fit;
  if (least_squares) {
    // Least squares has no scale of its own: the flagging rule below starts from its
    // residuals' (robust) scale, not from the quantum floor, which would flag most points.
    std::copy(s.residual.begin(), s.residual.end(), s.work.begin());
    scale = std::max(ResidualScale(std::span(s.work.data(), n)), min_scale);
  }
  // The flagging scale: the MAD of the residuals inside the last iteration's cut-off. A MAD of
  // all residuals would, where the window spans two surfaces, measure the gap between them and
  // excuse q from either; the last iteration's scale alone is the smallest of several noisy
  // estimates and would flag too often.
  std::size_t inliers = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (std::abs(s.residual[i]) < kTukeyEfficiencyConstant * scale)
      s.work[inliers++] = s.residual[i];
  fit.scale =
      std::max(inliers >= 6 ? ResidualScale(std::span(s.work.data(), inliers)) : scale, min_scale);
  fit.height = a[0];
  fit.direction = {normal.x(), normal.y(), normal.z()};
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
    for (int k = 0; k < 3; ++k)
      displacement[3 * i + k] = static_cast<float>(fit.height * fit.direction[k]);
  }
  LayerTile& out = context.output();
  out.channels.push_back({"displacement", 3, std::move(displacement)});
  out.channels.push_back({"flags", 1, std::move(flags)});
  return Status::Ok();
}

namespace {

constexpr ParameterSpec kSmoothParameters[] = {
    {.name = "estimator",
     .type = ParameterType::kChoice,
     .default_text = "tukey",
     .help = "tukey (bi-weight, eq. 4.2), lorentz, or ls (least squares, the MLS baseline)",
     .choices = "tukey|lorentz|ls"},
    {.name = "window",
     .type = ParameterType::kInteger,
     .default_text = "7",
     .help = "Window of K x K grid cells (odd)",
     .min = 3,
     .max = 65},
    {.name = "sigma_spatial",
     .type = ParameterType::kNumber,
     .default_text = "0",
     .help = "Width S of the Gaussian spatial weight in metres (0: the window's footprint)",
     .min = 0,
     .max = 1000},
    {.name = "iterations",
     .type = ParameterType::kInteger,
     .default_text = "12",
     .help = "Most IRLS iterations per point (eq. 4.1 reweighted until it settles)",
     .min = 1,
     .max = 100},
};

Result<std::unique_ptr<Visitor>> MakeSmoothVisitor(const ParameterValues& values) {
  SmoothingOptions options;
  ASBUILT_ASSIGN_OR_RETURN(options.estimator, ParseRobustEstimator(values.Choice("estimator")));
  const long window = values.Integer("window");
  if (window % 2 == 0)
    return Status::InvalidArgument("parameter window: " + std::to_string(window) + " must be odd");
  options.window = static_cast<int>(window);
  options.sigma_spatial = values.Number("sigma_spatial");
  options.max_iterations = static_cast<int>(values.Integer("iterations"));
  return std::unique_ptr<Visitor>(std::make_unique<SmoothVisitor>(options));
}

constexpr VisitorEntry kSmoothEntry{
    "smooth",
    "moving robust estimate (seed 000 eq. 4.1): quadratic surface by IRLS with Tukey's "
    "bi-weight (eq. 4.2), the Lorentzian or least squares; writes layer `smoothed` (outliers "
    "flagged)",
    kSmoothParameters, MakeSmoothVisitor};

}  // namespace

const VisitorEntry& SmoothVisitorEntry() {
  return kSmoothEntry;
}

}  // namespace asbuilt
