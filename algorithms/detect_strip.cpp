#include "algorithms/detect_strip.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <numeric>

#include "algorithms/lattice_growth.hpp"
#include "engine/run/first_error.hpp"
#include "storage/blob_codec.hpp"
#include "storage/point_tile.hpp"
#include "storage/vec3.hpp"

namespace asbuilt {
namespace {

constexpr double kDegree = std::numbers::pi / 180;

using vec3::Cross;
using vec3::Dot;
double Distance(const Vec3& a, const Vec3& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}
Vec3 ToVec(const std::array<float, 3>& n) {
  return {n[0], n[1], n[2]};
}

// RMS residuals of a plane and of a quadratic height field over it (w = a u² + b uv + c v² +
// d u + e v + f in the points' PCA frame), both by linear least squares: a cheap test of
// curvature. The quadric's is infinite when it cannot be solved.
struct CurvatureTest {
  double plane_rms = INFINITY, quadric_rms = INFINITY;
  double width = 0;    // 4 σ of the points across their length (the middle PCA axis)
  double sagitta = 0;  // the quadric's depth across `width` at its largest principal curvature
};
CurvatureTest TestCurvature(std::span<const Vec3> points) {
  CurvatureTest test;
  const std::size_t n = points.size();
  if (n < 10) return test;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Vec3& p : points)
    mean += Eigen::Vector3d(p[0], p[1], p[2]);
  mean /= static_cast<double>(n);
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  for (const Vec3& p : points) {
    const Eigen::Vector3d d = Eigen::Vector3d(p[0], p[1], p[2]) - mean;
    c.noalias() += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(c / static_cast<double>(n));
  test.plane_rms = std::sqrt(std::max(0.0, solver.eigenvalues()[0]));
  test.width = 4 * std::sqrt(std::max(0.0, solver.eigenvalues()[1]));
  const Eigen::Vector3d w_axis = solver.eigenvectors().col(0),
                        u_axis = solver.eigenvectors().col(2),
                        v_axis = solver.eigenvectors().col(1);
  Eigen::Matrix<double, 6, 6> m = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
  std::vector<Eigen::Matrix<double, 6, 1>> rows(n);
  std::vector<double> heights(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d d = Eigen::Vector3d(points[i][0], points[i][1], points[i][2]) - mean;
    const double u = d.dot(u_axis), v = d.dot(v_axis);
    rows[i] << u * u, u * v, v * v, u, v, 1;
    heights[i] = d.dot(w_axis);
    m.noalias() += rows[i] * rows[i].transpose();
    rhs += rows[i] * heights[i];
  }
  const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(m);
  if (ldlt.info() != Eigen::Success) return test;
  const Eigen::Matrix<double, 6, 1> coefficients = ldlt.solve(rhs);
  double sum2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double e = heights[i] - rows[i].dot(coefficients);
    sum2 += e * e;
  }
  test.quadric_rms = std::sqrt(sum2 / static_cast<double>(n));
  // The height field's Hessian [[2a, b], [b, 2c]]: its largest |eigenvalue| is the curvature.
  const double a = coefficients[0], b = coefficients[1], cc = coefficients[2];
  const double curvature = std::abs(a + cc) + std::sqrt((a - cc) * (a - cc) + b * b);
  test.sagitta = curvature * test.width * test.width / 8;
  return test;
}

// How far the points' normals turn across a region (radians over its width, 4 σ of the middle
// PCA axis): the slope of each normal's component along that axis against the point's position
// on it, by least squares, times the width; and the share of the normals' spread it explains
// (r²). A flat face's normals do not turn; a strip along a pipe's axis turns by its width over
// the radius whatever the range noise, which the residuals of its points hide.
struct NormalTurn {
  double turn = 0, r2 = 0;
};
NormalTurn TurnAcross(std::span<const Vec3> points, std::span<const Vec3> normals) {
  NormalTurn out;
  const std::size_t n = std::min(points.size(), normals.size());
  if (n < 10) return out;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i)
    mean += Eigen::Vector3d(points[i][0], points[i][1], points[i][2]);
  mean /= static_cast<double>(n);
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d d = Eigen::Vector3d(points[i][0], points[i][1], points[i][2]) - mean;
    c.noalias() += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(c / static_cast<double>(n));
  const Eigen::Vector3d across = solver.eigenvectors().col(1);
  const double width = 4 * std::sqrt(std::max(0.0, solver.eigenvalues()[1]));
  double sv = 0, st = 0, svv = 0, stt = 0, svt = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double v = (Eigen::Vector3d(points[i][0], points[i][1], points[i][2]) - mean).dot(across);
    const double t = Eigen::Vector3d(normals[i][0], normals[i][1], normals[i][2]).dot(across);
    sv += v;
    st += t;
    svv += v * v;
    stt += t * t;
    svt += v * t;
  }
  const double m = static_cast<double>(n);
  const double cvv = svv / m - (sv / m) * (sv / m), ctt = stt / m - (st / m) * (st / m),
               cvt = svt / m - (sv / m) * (st / m);
  if (!(cvv > 0) || !(ctt > 0)) return out;
  out.turn = std::abs(cvt / cvv) * width;
  out.r2 = cvt * cvt / (cvv * ctt);
  return out;
}

constexpr std::uint32_t kPlaneTried = PointMaps::kFlagA;
constexpr std::uint32_t kCurvedTried = PointMaps::kFlagB;

using Region = GrowingRegion;

struct WindowSeed {
  std::vector<SurfacePoint> members;
  std::vector<Vec3> points, normals;
  double extent = 0;
};

LatticeGrowOptions GrowOptionsOf(const DetectOptions& d, StripRange strip) {
  LatticeGrowOptions g;
  static_cast<LatticeRules&>(g) = strip.grow;
  g.distance_tolerance = d.distance_tolerance;
  g.angle_tolerance_degrees = d.angle_tolerance_degrees;
  g.max_edge_factor = d.max_edge_factor;
  g.fit_sample = d.fit_sample;
  return g;
}

class StripDetector {
 public:
  StripDetector(SurfaceTiles& tiles, const DetectOptions& options, StripRange strip,
                std::uint64_t maps_budget, ProgressReporter* progress,
                const std::atomic<bool>* cancel)
      : tiles_(tiles),
        strip_(strip),
        o_(options),
        progress_(progress),
        cancel_(cancel),
        maps_(tiles.grid().tile_count(), maps_budget),
        maps_budget_(maps_budget),
        grow_options_(GrowOptionsOf(options, strip)),
        grower_(tiles, maps_, grow_options_) {
    const ScanInfo& scan = tiles.scan();
    spacing_ = std::max(std::abs(scan.azimuth_step), std::abs(scan.zenith_step));
  }

  Status Run(StripResult& result) {
    // The strip's own tiles (those it seeds in) in row-major order, as the whole grid's were
    // before strips.
    // Those within strip_halo columns of a border come last: a seed there sees its surface on one
    // side only (growth stops at the halo's end), and a curved surface fitted to so short a span
    // is ill-conditioned (a torus arch cut near its apex grew as pieces of wrong radii and cones);
    // grown from the strip's interior first, the surface reaches the border zone well fitted.
    std::vector<std::uint32_t> order, border;
    const TileGrid& grid = tiles_.grid();
    for (std::uint32_t t = 0; t < grid.tile_count(); ++t) {
      const std::uint32_t c = t % grid.tile_cols();
      if (c >= strip_.first_col && c < strip_.end_col)
        (NearBorder(c) ? border : order).push_back(t);
    }
    order.insert(order.end(), border.begin(), border.end());
    for (std::uint32_t t : order) {
      ASBUILT_RETURN_IF_ERROR(CheckCancel());
      ASBUILT_RETURN_IF_ERROR(PlanePass(t));
      ASBUILT_RETURN_IF_ERROR(CheckMaps());
      if (progress_) progress_->Advance(1);
    }
    if (o_.curved)
      for (std::uint32_t t : order) {
        ASBUILT_RETURN_IF_ERROR(CheckCancel());
        ASBUILT_RETURN_IF_ERROR(CurvedPass(t));
        ASBUILT_RETURN_IF_ERROR(CheckMaps());
        if (progress_) progress_->Advance(1);
      }
    stats_.regions = pieces_.size();
    stats_.maps_peak_bytes = maps_.peak_bytes();
    stats_.maps_packs = maps_.packs();
    // The labels out of the maps tile by tile, packed, the halo's too: the stamps go.
    result.labels = DetectLabels(grid.tile_count());
    std::vector<std::uint32_t> labels;
    for (std::uint32_t t = 0; t < grid.tile_count(); ++t) {
      if (!grow_options_.AllowsColumn(t % grid.tile_cols())) continue;
      maps_.TakeLabels(t, labels);
      result.labels.Set(t, labels);
    }
    result.pieces = std::move(pieces_);
    result.labels_end = next_label_;
    result.stats = stats_;
    return Status::Ok();
  }

 private:
  // The maps within their budget once a tile is done: the packed tiles with the resident ones
  // (trimmed to three quarters of the budget when they pass it) must fit.
  Status CheckMaps() const {
    ASBUILT_RETURN_IF_ERROR(maps_.status());
    if (maps_.packed_bytes() + maps_.resident_bytes() <= maps_budget_) return Status::Ok();
    return Status::InvalidArgument(
        "detection over scan " + std::to_string(tiles_.scan().id) + " outgrew the " +
        std::to_string(maps_budget_ >> 20) + " MiB its label maps are given: " +
        std::to_string(maps_.packed_bytes() >> 20) + " MiB packed and " +
        std::to_string(maps_.resident_bytes() >> 20) + " MiB in use: raise --memory");
  }

  // Whether own column c lies within strip_halo columns of a border with another strip (a
  // column past the strip's own that growth may enter).
  bool NearBorder(std::uint32_t c) const {
    const std::uint32_t cols = tiles_.grid().tile_cols();
    const bool wraps = grow_options_.wrap_cols != 0;
    for (std::uint32_t d = 1; d <= o_.strip_halo; ++d)
      for (const std::int64_t near : {std::int64_t{c} - d, std::int64_t{c} + d}) {
        if (!wraps && (near < 0 || near >= cols)) continue;
        const auto col = static_cast<std::uint32_t>((near + cols) % cols);
        if ((col < strip_.first_col || col >= strip_.end_col) && grow_options_.AllowsColumn(col))
          return true;
      }
    return false;
  }

  Status CheckCancel() const {
    if (!CancelRequested(cancel_)) return Status::Ok();
    return Status::Cancelled("detection cancelled");
  }

  Result<std::shared_ptr<const SurfaceTile>> Tile(std::uint32_t index) {
    return grower_.Tile(index);
  }

  // The unlabelled, usable points of the (2h+1)² window around point p of `tile`, with the
  // window's extent (the farthest point from p).
  Status Window(const SurfaceTile& tile, std::uint32_t p, int h, WindowSeed& seed) {
    seed = {};
    const Vec3 centre = tile.positions[p];
    std::shared_ptr<const SurfaceTile> other;
    for (int dr = -h; dr <= h; ++dr)
      for (int dc = -h; dc <= h; ++dc) {
        ASBUILT_ASSIGN_OR_RETURN(const auto q, tiles_.LatticeNeighbour(tile, p, dc, dr, other));
        if (!q) continue;
        if (other && !grow_options_.Allows(*other)) continue;  // past the halo
        if (other) maps_.Ensure(*other);
        const SurfaceTile& qt = other ? *other : tile;
        if (maps_.Label(*q) != 0 || (qt.flags[q->point] & kFlagOutlier)) continue;
        const Vec3 n = ToVec(qt.normals[q->point]);
        if (Dot(n, n) < 0.5) continue;
        seed.members.push_back(*q);
        seed.points.push_back(qt.positions[q->point]);
        seed.normals.push_back(n);
        seed.extent = std::max(seed.extent, Distance(qt.positions[q->point], centre));
      }
    return Status::Ok();
  }

  void MarkTried(const WindowSeed& seed, std::uint32_t bit) {
    for (const SurfacePoint& m : seed.members)
      maps_.Stamp(m) |= bit;
  }

  void Undo(Region& region) { grower_.Undo(region); }

  // A region of `type` started from the seed window's fit.
  Region Start(PrimitiveType type, const WindowSeed& seed, const FitResult& seed_fit) {
    return grower_.Start(type, next_label_++, seed.members, seed.points, seed.normals, seed_fit);
  }

  Status Grow(Region& r, std::uint64_t limit) { return grower_.Grow(r, limit); }

  // A region that is not kept: its points are free again, and seed no more regions of this pass
  // (they would grow the same region again).
  void Reject(Region& r, std::uint32_t bit) {
    for (const SurfacePoint& m : r.members)
      maps_.Stamp(m) |= bit;
    Undo(r);
  }

  // A region that is no surface (seen edge-on): its points keep its label, which maps to no
  // primitive, so that no later seed or growth builds a surface of them (cylinders and cones
  // would fit the sheet of grazing returns), and they end up unlabelled.
  void Discard(Region& r) {
    for (const SurfacePoint& m : r.members)
      maps_.Stamp(m) |= kPlaneTried | kCurvedTried;
  }

  // The largest radius of a curved surface (a plane in disguise has a huge one).
  static double Radius(const Primitive& p) { return std::max({p.radius, p.major_radius, 0.0}); }

  Status PlanePass(std::uint32_t t) {
    ASBUILT_ASSIGN_OR_RETURN(const auto tile, Tile(t));
    if (!tile) return Status::Ok();
    std::vector<std::uint32_t> candidates;
    for (std::uint32_t i = 0; i < tile->size(); ++i) {
      const std::uint32_t cell = tile->cells[i];
      if (i > 0 && cell == tile->cells[i - 1]) continue;  // seeds on lattice points only
      if ((cell % tile->width) % o_.seed_stride || (cell / tile->width) % o_.seed_stride) continue;
      if (tile->confidence[i] < o_.min_plane_confidence) continue;
      candidates.push_back(i);
    }
    std::stable_sort(candidates.begin(), candidates.end(), [&](std::uint32_t a, std::uint32_t b) {
      return tile->confidence[a] > tile->confidence[b];
    });
    WindowSeed seed;
    for (std::uint32_t i : candidates) {
      const SurfacePoint sp{t, i};
      if (maps_.Label(sp) != 0 || (maps_.Stamp(sp) & kPlaneTried)) continue;
      // 7 × 7, else 5 × 5: a narrow face (an I-beam flange's underside seen from 10 m, four or
      // five cells wide) holds no 7 × 7 window.
      Result<FitResult> seed_fit = Status::InvalidArgument("no seed");
      for (int h : {3, 2}) {
        ASBUILT_RETURN_IF_ERROR(Window(*tile, i, h, seed));
        if (seed.members.size() < std::size_t(h == 3 ? 40 : 20)) continue;
        ++stats_.plane_seeds;
        seed_fit = FitPrimitive(PrimitiveType::kPlane, seed.points, {});
        if (seed_fit.ok() && seed_fit->scale <= o_.max_seed_scale &&
            seed_fit->inliers >= seed.members.size() * 8 / 10)
          break;
        seed_fit = Status::InvalidArgument("no seed");
      }
      if (!seed_fit.ok()) {
        MarkTried(seed, kPlaneTried);
        continue;
      }
      Region r = Start(PrimitiveType::kPlane, seed, *seed_fit);
      ASBUILT_RETURN_IF_ERROR(Grow(r, o_.max_region_points));
      MarkTried(seed, kPlaneTried);
      if (r.members.size() < o_.min_points) {
        Reject(r, kPlaneTried);
        continue;
      }
      if (o_.curved && (IsCurved(r) || IsLine(r))) {
        ++stats_.undone_planes;
        Reject(r, kPlaneTried);
        continue;
      }
      if (ThroughTheScanner(r)) {
        ++stats_.edge_on;
        Discard(r);
        continue;
      }
      if (AlongTheRays(r)) {
        // A streak, not a plane: its points may still be a thin curved surface's.
        ++stats_.edge_on;
        Reject(r, kPlaneTried);
        continue;
      }
      ASBUILT_RETURN_IF_ERROR(Keep(r));
    }
    return Status::Ok();
  }

  // A plane region that a quadratic height field fits markedly better is curved: a strip of a
  // large cylinder (a column), grown while its sagitta stayed inside the tolerance. Or one whose
  // quadric fits somewhat better and bends across its width by several times the quadric's
  // residual: a strip of a small pipe near the scanner, where range noise is as large as the
  // curvature's share of the plane's residual (the pipe rack's NPS 6 riser at 3.3 m: planes
  // of 6 mm sagitta at a ratio of 0.72, grown as two planes on its flanks and no cylinder).
  bool IsCurved(const Region& r) const {
    const std::size_t n = r.sample.points.size();
    const std::size_t step = std::max<std::size_t>(1, n / 2000);
    std::vector<Vec3> points;
    for (std::size_t i = 0; i < n; i += step)
      points.push_back(r.sample.points[i]);
    const CurvatureTest test = TestCurvature(points);
    if (test.quadric_rms < 0.7 * test.plane_rms ||
        (test.quadric_rms < 0.85 * test.plane_rms &&
         test.sagitta > kBendingResiduals * test.quadric_rms))
      return true;
    std::vector<Vec3> normals;
    for (std::size_t i = 0; i < n && i < r.sample.normals.size(); i += step)
      normals.push_back(r.sample.normals[i]);
    const NormalTurn turn = TurnAcross(points, normals);
    return turn.turn > kStripTurn && turn.r2 > 0.5;
  }

  // A plane that passes through the scanner's position is seen edge-on: every ray grazes it, so
  // its points are not a surface facing the scanner but mixed pixels and outliers strung along
  // rays, and range noise spread into a sheet. Its distance from the scanner is then a small
  // fraction of the points' ranges (incidence beyond about 89.4°), or within twice the growth's
  // distance tolerance of it. A real surface seen at grazing incidence (the underside of a beam
  // at nearly the scanner's height, far away) lies farther off and is kept.
  bool ThroughTheScanner(const Region& r) const {
    std::vector<double> ranges;
    ranges.reserve(r.sample.points.size());
    for (const Vec3& p : r.sample.points)
      ranges.push_back(std::sqrt(Dot(p, p)));
    if (ranges.empty()) return false;
    std::nth_element(ranges.begin(), ranges.begin() + ranges.size() / 2, ranges.end());
    return std::abs(r.fit.primitive.offset) <
           std::max(kEdgeOnFraction * ranges[ranges.size() / 2], 2 * r.tolerance);
  }

  // A region whose points lie along the scanner's rays is a streak of mixed pixels or of a
  // surface seen edge-on, not a surface of its own (a plane streak's points stay free for a
  // thin curved surface; a curved streak is discarded): in the image it is a thin curve (its
  // directions spread less than a cell across their main direction) while in range it is deep. A
  // surface facing the scanner covers an area of the image; a thin pipe across the view is thin
  // there but shallow in range.
  bool AlongTheRays(const Region& r) const {
    const std::size_t n = r.sample.points.size();
    if (n < 3) return false;
    Vec3 u{0, 0, 0};
    std::vector<double> ranges(n);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3& p = r.sample.points[i];
      ranges[i] = std::sqrt(Dot(p, p));
      for (int k = 0; k < 3; ++k)
        u[k] += p[k] / ranges[i];
    }
    const double norm = std::sqrt(Dot(u, u));
    if (!(norm > 0)) return false;
    for (double& c : u)
      c /= norm;
    // A basis of the tangent plane at u, and the directions' 2 × 2 covariance in it (radians).
    const Vec3 helper = std::abs(u[2]) < 0.9 ? Vec3{0, 0, 1} : Vec3{1, 0, 0};
    Vec3 e1 = Cross(helper, u);
    const double e1n = std::sqrt(Dot(e1, e1));
    for (double& c : e1)
      c /= e1n;
    const Vec3 e2 = Cross(u, e1);
    double saa = 0, sbb = 0, sab = 0, sa = 0, sb = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3& p = r.sample.points[i];
      const double a = Dot(p, e1) / ranges[i], b = Dot(p, e2) / ranges[i];
      sa += a;
      sb += b;
      saa += a * a;
      sbb += b * b;
      sab += a * b;
    }
    const double m = static_cast<double>(n);
    const double caa = saa / m - (sa / m) * (sa / m), cbb = sbb / m - (sb / m) * (sb / m),
                 cab = sab / m - (sa / m) * (sb / m);
    const double half_trace = (caa + cbb) / 2;
    const double minor =
        half_trace - std::sqrt(std::max(0.0, half_trace * half_trace - (caa * cbb - cab * cab)));
    const double minor_sigma = std::sqrt(std::max(0.0, minor));
    if (!(minor_sigma < spacing_)) return false;
    std::nth_element(ranges.begin(), ranges.begin() + n / 2, ranges.end());
    const double median = ranges[n / 2];
    const auto [lo, hi] = std::minmax_element(ranges.begin(), ranges.end());
    return *hi - *lo > kAlongRaysRatio * std::max(minor_sigma, spacing_ / 4) * median;
  }

  // A plane region no wider than three cell spacings at its range is a line of points (the
  // strip of a thin far pipe that faces the scanner, one or two cells wide): it fixes no plane.
  bool IsLine(const Region& r) const {
    const CurvatureTest test = TestCurvature(r.sample.points);
    Vec3 mean{0, 0, 0};
    for (const Vec3& p : r.sample.points)
      for (int k = 0; k < 3; ++k)
        mean[k] += p[k] / static_cast<double>(r.sample.points.size());
    return test.width < 3 * spacing_ * std::sqrt(Dot(mean, mean));
  }

  Status CurvedPass(std::uint32_t t) {
    ASBUILT_ASSIGN_OR_RETURN(const auto tile, Tile(t));
    if (!tile) return Status::Ok();
    WindowSeed seed;
    for (std::uint32_t i = 0; i < tile->size(); ++i) {
      const std::uint32_t cell = tile->cells[i];
      if (i > 0 && cell == tile->cells[i - 1]) continue;  // seeds on lattice points only
      if ((cell % tile->width) % o_.seed_stride || (cell / tile->width) % o_.seed_stride) continue;
      const SurfacePoint sp{t, i};
      if (maps_.Label(sp) != 0 || (maps_.Stamp(sp) & kCurvedTried)) continue;
      ASBUILT_RETURN_IF_ERROR(Window(*tile, i, 4, seed));
      ++stats_.curved_seeds;
      // A smooth, curvature-consistent patch: a quadratic height field fits the window (edges,
      // corners and clutter do not). A small or distant object may curve too much for a
      // quadric over 9 × 9 cells, or be narrower than the window: then the 5 × 5 window is
      // tried, and only its cells are spent (the 9 × 9 window holds the next seeds along a
      // narrow pipe, which may sit clear of its silhouettes where this one does not).
      if (seed.members.size() < 50 || TestCurvature(seed.points).quadric_rms > o_.max_seed_scale) {
        ASBUILT_RETURN_IF_ERROR(Window(*tile, i, 2, seed));
        MarkTried(seed, kCurvedTried);
        if (seed.members.size() < 20 || TestCurvature(seed.points).quadric_rms > o_.max_seed_scale)
          continue;
      } else {
        MarkTried(seed, kCurvedTried);
      }
      const PrimitiveType order[] = {PrimitiveType::kCylinder, PrimitiveType::kSphere,
                                     PrimitiveType::kCone, PrimitiveType::kTorus};
      std::optional<PrimitiveType> best;
      FitResult best_fit;
      std::uint64_t best_size = 0;
      double best_scale = INFINITY;
      for (PrimitiveType type : order) {
        auto fit = FitPrimitive(type, seed.points, seed.normals);
        if (!fit.ok() || fit->scale > o_.max_seed_scale ||
            fit->inliers < seed.members.size() * 8 / 10 ||
            Radius(fit->primitive) > 50 * std::max(seed.extent, 1e-3))
          continue;
        Region trial = Start(type, seed, *fit);
        ASBUILT_RETURN_IF_ERROR(Grow(trial, o_.trial_points));
        const std::uint64_t size = std::min<std::uint64_t>(trial.members.size(), o_.trial_points);
        const double scale = trial.fit.scale;
        Undo(trial);
        // A more complex type wins by a tenth more points, or on as many by a clearly lower
        // residual scale (algorithms/growth/surface_grower.hpp).
        if (!best || TrialBeats(size, scale, best_size, best_scale)) {
          best = type;
          best_fit = *fit;
          best_size = size;
          best_scale = scale;
        }
      }
      if (!best) continue;
      Region r = Start(*best, seed, best_fit);
      ASBUILT_RETURN_IF_ERROR(Grow(r, o_.max_region_points));
      ASBUILT_RETURN_IF_ERROR(Upgrade(seed, r));
      if (r.members.size() < o_.min_points || !IsCurvedSample(r)) {
        // Too small, or a plane in disguise (a huge-radius cylinder on a plane's leftovers).
        Reject(r, kCurvedTried);
        continue;
      }
      if (AlongTheRays(r)) {
        ++stats_.edge_on;
        Discard(r);
        continue;
      }
      SimplifyCone(r);
      ASBUILT_RETURN_IF_ERROR(Keep(r));
    }
    return Status::Ok();
  }

  // Whether a curved region is curved at all (a huge-radius cylinder grown over a plane's
  // leftovers is a plane in disguise): a radius within the region's size is; one over ten times
  // it is not; between, a quadric must fit the region better than a plane. (The quadric alone
  // fails a wall that wraps all round the scanner as much as it fails a plane.)
  bool IsCurvedSample(const Region& r) const {
    if (r.sample.points.empty()) return false;
    Vec3 lo = r.sample.points.front(), hi = lo;
    for (const Vec3& p : r.sample.points)
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], p[k]);
        hi[k] = std::max(hi[k], p[k]);
      }
    const double radius = Radius(r.fit.primitive), extent = Distance(lo, hi);
    if (radius > 10 * extent) return false;
    if (radius <= extent) return true;
    // Between: curved when a quadric fits it better than a plane.
    const std::size_t step = std::max<std::size_t>(1, r.sample.points.size() / 2000);
    std::vector<Vec3> points;
    for (std::size_t i = 0; i < r.sample.points.size(); i += step)
      points.push_back(r.sample.points[i]);
    const CurvatureTest test = TestCurvature(points);
    return test.quadric_rms < 0.85 * test.plane_rms;
  }

  // A cone whose radius changes by less than the tolerance over its length is a cylinder.
  void SimplifyCone(Region& r) const {
    if (r.type != PrimitiveType::kCone) return;
    const Primitive& cone = r.fit.primitive;
    double lo = INFINITY, hi = -INFINITY;
    for (const Vec3& p : r.sample.points) {
      const double h =
          Dot({p[0] - cone.axis_point[0], p[1] - cone.axis_point[1], p[2] - cone.axis_point[2]},
              cone.axis_dir);
      lo = std::min(lo, h);
      hi = std::max(hi, h);
    }
    if (std::tan(cone.half_angle) * (hi - lo) > r.tolerance) return;
    auto cylinder = FitPrimitive(PrimitiveType::kCylinder, r.sample.points, r.sample.normals);
    if (!cylinder.ok()) return;
    r.type = PrimitiveType::kCylinder;
    r.fit = *cylinder;
  }

  // A small seed rarely initialises a cone or a torus well, and a cylinder grows along a cone's
  // generator or a torus's tube until it drifts. So the more complex types are fitted again to the
  // grown region's sample, where they are well conditioned; one that fits markedly better is
  // grown from the seed with that surface, and replaces the region when it grows at least as
  // large.
  Status Upgrade(const WindowSeed& seed, Region& r) {
    std::vector<PrimitiveType> upgrades;
    if (r.type == PrimitiveType::kCylinder)
      upgrades = {PrimitiveType::kCone, PrimitiveType::kTorus};
    if (r.type == PrimitiveType::kSphere) upgrades = {PrimitiveType::kTorus};
    for (PrimitiveType type : upgrades) {
      if (r.sample.points.size() < 50) break;
      auto fit = FitPrimitive(type, r.sample.points, r.sample.normals);
      if (!fit.ok() || !(fit->scale < 0.7 * r.fit.scale)) continue;
      if (Radius(fit->primitive) > 50 * std::max(seed.extent, 1e-3) * 100) continue;
      const std::size_t size = r.members.size();
      const PrimitiveType type_before = r.type;
      const FitResult fit_before = r.fit;
      Undo(r);
      Region u = Start(type, seed, *fit);
      ASBUILT_RETURN_IF_ERROR(Grow(u, o_.max_region_points));
      if (u.members.size() >= size) {
        r = std::move(u);
        continue;
      }
      Undo(u);
      r = Start(type_before, seed, fit_before);
      ASBUILT_RETURN_IF_ERROR(Grow(r, o_.max_region_points));
    }
    return Status::Ok();
  }

  // Records a grown region as a piece: its box, tiles, axial extent and a sample for the merge.
  Status Keep(Region& r) {
    RegionPiece piece{r.type, r.label, r.fit, r.tolerance, {}, {}, {}, {}, {}, {}};
    piece.info.points = r.members.size();
    const Primitive& s = r.fit.primitive;
    const bool axial = s.type == PrimitiveType::kCylinder || s.type == PrimitiveType::kCone;
    double h_lo = INFINITY, h_hi = -INFINITY;
    Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
    std::shared_ptr<const SurfaceTile> tile;
    for (const SurfacePoint& m : r.members) {
      if (!tile || tile->index != m.tile) {
        ASBUILT_ASSIGN_OR_RETURN(tile, Tile(m.tile));
        if (piece.info.tiles.empty() || piece.info.tiles.back() != m.tile)
          piece.info.tiles.push_back(m.tile);
      }
      const Vec3& p = tile->positions[m.point];
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], p[k]);
        hi[k] = std::max(hi[k], p[k]);
      }
      if (axial) {
        const double h = Dot(
            {p[0] - s.axis_point[0], p[1] - s.axis_point[1], p[2] - s.axis_point[2]}, s.axis_dir);
        h_lo = std::min(h_lo, h);
        h_hi = std::max(h_hi, h);
      }
    }
    std::sort(piece.info.tiles.begin(), piece.info.tiles.end());
    piece.info.tiles.erase(std::unique(piece.info.tiles.begin(), piece.info.tiles.end()),
                           piece.info.tiles.end());
    piece.info.box_min = lo;
    piece.info.box_max = hi;
    if (axial)
      for (int k = 0; k < 3; ++k) {
        piece.axial_lo[k] = s.axis_point[k] + h_lo * s.axis_dir[k];
        piece.axial_hi[k] = s.axis_point[k] + h_hi * s.axis_dir[k];
      }
    // The merge's sample: an even share of the fit sample, bounded per piece.
    const std::size_t n = r.sample.points.size();
    const std::size_t step = (n + RegionPiece::kPieceSample - 1) / RegionPiece::kPieceSample;
    auto single = [](const Vec3& v) {
      return std::array<float, 3>{float(v[0]), float(v[1]), float(v[2])};
    };
    for (std::size_t i = 0; i < n; i += std::max<std::size_t>(1, step)) {
      piece.points.push_back(single(r.sample.points[i]));
      piece.normals.push_back(single(r.sample.normals[i]));
      for (int k = 0; k < 3; ++k)
        piece.centroid[k] += r.sample.points[i][k];
    }
    for (int k = 0; k < 3; ++k)
      piece.centroid[k] /= static_cast<double>(piece.points.size());
    stats_.points_labelled += piece.info.points;
    pieces_.push_back(std::move(piece));
    return Status::Ok();
  }

  SurfaceTiles& tiles_;
  StripRange strip_;
  const DetectOptions& o_;
  ProgressReporter* progress_;
  const std::atomic<bool>* cancel_;
  PointMaps maps_;
  std::uint64_t maps_budget_;
  LatticeGrowOptions grow_options_;
  LatticeGrower grower_;
  double spacing_ = 0;  // radians between cells
  // ThroughTheScanner: offset below this fraction of the median range (sin 0.6°).
  static constexpr double kEdgeOnFraction = 0.01;
  // AlongTheRays: depth in range above this many times the extent across the rays.
  static constexpr double kAlongRaysRatio = 10;
  // IsCurved: a sagitta of this many quadric residuals is a bend, not noise; normals turning by
  // this much across a strip (radians, 11°; a 40 mm strip of an NPS 6 pipe turns 27°).
  static constexpr double kBendingResiduals = 4;
  static constexpr double kStripTurn = 0.2;
  std::uint32_t next_label_ = 1;
  std::vector<RegionPiece> pieces_;
  DetectStats stats_;
};

}  // namespace

Result<StripResult> DetectStrip(SurfaceTiles& tiles, const DetectOptions& options, StripRange strip,
                                std::uint64_t maps_budget, ProgressReporter* progress,
                                const std::atomic<bool>* cancel) {
  StripResult result;
  StripDetector detector(tiles, options, strip, maps_budget, progress, cancel);
  ASBUILT_RETURN_IF_ERROR(detector.Run(result));
  return result;
}

}  // namespace asbuilt
