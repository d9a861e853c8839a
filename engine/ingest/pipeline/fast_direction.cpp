#include "engine/ingest/pipeline/fast_direction.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

namespace asbuilt {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTurn = 2 * std::numbers::pi;
constexpr double kEps = std::numeric_limits<double>::epsilon();  // 2^-52

// Per thread: one counter shared by every ingest thread made each fallback a contended atomic
// (most points of a fine grid fall back).
thread_local std::uint64_t exact_count = 0;

// atan t ≈ t P(t²) on |t| ≤ tan(π/8): a least-squares fit on Chebyshev nodes refined towards
// equal ripple (Lawson); its largest error, sampled every 1e-7 of t, is 1.1e-7 (the test checks
// the whole approximation against DirectionOf on hundreds of thousands of points).
constexpr double kAtan[] = {0.9999976086534107, -0.3331416940442146, 0.19580974081176222,
                            -0.10779711559127107};

double AtanReduced(double t) {
  const double s = t * t;
  return (((kAtan[3] * s + kAtan[2]) * s + kAtan[1]) * s + kAtan[0]) * t;
}

// atan2(y, x) for (x, y) ≠ (0, 0), within 1.2e-7 of the true angle.
double ApproxAtan2(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const double small = std::min(ax, ay), large = std::max(ax, ay);
  // atan(s / l), and above tan(π/8) = π/4 + atan((s/l − 1)/(s/l + 1)) = π/4 + atan((s − l)/(s +
  // l)): one division either way, an argument within ±tan(π/8).
  const bool reduce = small > 0.41421356237309503 * large;
  const double t = reduce ? (small - large) / (small + large) : small / large;
  double a = (reduce ? kPi / 4 : 0.0) + AtanReduced(t);
  if (ay > ax) a = kPi / 2 - a;
  if (x < 0) a = kPi - a;
  return y < 0 ? -a : a;
}

Direction Exact(double x, double y, double z) {
  ++exact_count;
  return DirectionOf(x, y, z);
}

// floor(v) when every value within `error` of v has the same floor, else -1 (also for values
// too large to floor through an integer).
double StableFloor(double v, double error) {
  if (!(std::abs(v) < 4e15)) return -1;
  const auto floor_of = [](double w) {
    const auto t = static_cast<double>(static_cast<std::int64_t>(w));
    return t > w ? t - 1 : t;
  };
  const double low = floor_of(v - error);
  return low == floor_of(v + error) ? low : -1;
}

}  // namespace

bool ApproxDirection(double x, double y, double z, double& azimuth, double& zenith) {
  // DirectionOf's r > 0 test: coordinates here are multiples of a quantum ≥ 1e-9, whose squares
  // cannot underflow.
  if (x == 0 && y == 0) {
    if (z == 0) return false;
    azimuth = std::atan2(y, x);
    zenith = z > 0 ? 0 : kPi;
    return true;
  }
  azimuth = ApproxAtan2(y, x);
  // φ = atan2(ρ, z) equals acos(z / r); the library's acos of the rounded z / r is itself off by
  // up to 6e-8 rad next to the poles (acos is ill-conditioned there), which the bound covers.
  zenith = ApproxAtan2(std::sqrt(x * x + y * y), z);
  return true;
}

std::uint64_t FastCells::exact_fallbacks() {
  return exact_count;
}

std::optional<CellCoord> FastCells::CellOf(double x, double y, double z) const {
  double azimuth, zenith;
  if (ApproxDirection(x, y, z, azimuth, zenith)) {
    // The reference: column = floor(WrapPositive(θ − start) / Δθ), row = floor((φ − start) / Δφ).
    // Away from the seam of the wrap, both sides of θ − start are mapped alike, and the two
    // quotients differ by at most the angle error over the step plus their rounding.
    double d = azimuth - grid_.azimuth_start();
    const double seam = 8 * kEps * kTurn + kApproxDirectionError;
    if (std::abs(d) > seam && std::abs(d) < kTurn - seam) {
      if (d < 0) d += kTurn;
      // Multiplying by the inverse step differs from the reference's division by a few ulps of
      // the quotient, within the margin's relative term.
      const double a = d * inverse_azimuth_step_;
      const double column =
          StableFloor(a, (kApproxDirectionError + 16 * kEps * kTurn) / grid_.azimuth_step() +
                             8 * kEps * std::abs(a));
      const double v = (zenith - grid_.zenith_start()) * inverse_zenith_step_;
      const double row =
          StableFloor(v, (kApproxDirectionError + 16 * kEps * kPi) / grid_.zenith_step() +
                             8 * kEps * std::abs(v));
      if (column >= 0 && column < grid_.columns() && row >= 0 && row < grid_.rows())
        return CellCoord{static_cast<std::uint32_t>(column), static_cast<std::uint32_t>(row)};
    }
  }
  const Direction exact = Exact(x, y, z);
  return grid_.CellOf(exact.azimuth, exact.zenith);
}

namespace {

// atan t ≈ t P(t²) on |t| ≤ tan(π/8), fitted as kAtan; largest error 3.6e-6. Bins the first
// pass's points into 0.2° bins, where a coarse angle decides almost every point.
constexpr double kCoarseAtan[] = {0.9999393703181274, -0.3303956254973365, 0.16358567286121936};
constexpr double kCoarseError = 2e-5;  // covers it, and DirectionOf's rounding at the poles

double CoarseAtan2(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const double small = std::min(ax, ay), large = std::max(ax, ay);
  const bool reduce = small > 0.41421356237309503 * large;  // as in ApproxAtan2
  const double t = reduce ? (small - large) / (small + large) : small / large;
  const double s = t * t;
  double a =
      (reduce ? kPi / 4 : 0.0) + ((kCoarseAtan[2] * s + kCoarseAtan[1]) * s + kCoarseAtan[0]) * t;
  if (ay > ax) a = kPi / 2 - a;
  if (x < 0) a = kPi - a;
  return y < 0 ? -a : a;
}

__extension__ typedef __int128 Wide;

// Sign of the turn from (ax, ay) to (bx, by), exactly: > 0 when b lies counter-clockwise of a
// (a greater azimuth, for two directions within a few degrees of each other).
int Turn(std::int64_t ax, std::int64_t ay, std::int64_t bx, std::int64_t by) {
  const Wide cross = static_cast<Wide>(ax) * by - static_cast<Wide>(ay) * bx;
  return cross > 0 ? 1 : cross < 0 ? -1 : 0;
}

// Whether (bx, by) has the smaller azimuth than (ax, ay) in one bin; equal directions are
// ordered by their coordinates, so the choice never depends on the order of the points.
bool Before(std::int64_t bx, std::int64_t by, std::int64_t ax, std::int64_t ay) {
  const int turn = Turn(ax, ay, bx, by);
  if (turn != 0) return turn < 0;
  return bx != ax ? bx < ax : by < ay;
}

}  // namespace

ExtentPart::ExtentPart()
    : extremes_(AngularExtent::kAzimuthBins),
      approx_low_(std::numeric_limits<double>::infinity()),
      approx_high_(-std::numeric_limits<double>::infinity()) {}

bool ExtentPart::Add(const std::int64_t q[3], double quantum) {
  if (q[0] == 0 && q[1] == 0 && q[2] == 0) return false;
  quantum_ = quantum;
  const double x = static_cast<double>(q[0]) * quantum, y = static_cast<double>(q[1]) * quantum,
               z = static_cast<double>(q[2]) * quantum;
  double azimuth, zenith;
  if (x == 0 && y == 0) {
    azimuth = std::atan2(y, x);
    zenith = z > 0 ? 0 : kPi;
  } else {
    azimuth = CoarseAtan2(y, x);
    zenith = CoarseAtan2(std::sqrt(x * x + y * y), z);
  }
  // The bin as AngularExtent::BinOf computes it: floor((θ + π) / 2π · 1800), floor(φ / π · 900),
  // clamped to the bins.
  using E = AngularExtent;
  // (Multiplying by the bins per radian rounds differently from BinOf's division by a few ulps,
  // which the margin's relative term covers.)
  constexpr double kAzimuthScale = E::kAzimuthBins / kTurn, kZenithScale = E::kZenithBins / kPi;
  const double a = (azimuth + kPi) * kAzimuthScale;
  const double v = zenith * kZenithScale;
  const double ab = StableFloor(
      a, (kCoarseError + 8 * kEps * kTurn) / kTurn * E::kAzimuthBins + 8 * kEps * std::abs(a));
  const double zb = StableFloor(
      v, (kCoarseError + 8 * kEps * kPi) / kPi * E::kZenithBins + 8 * kEps * std::abs(v));
  std::uint32_t bin;
  std::optional<Direction> exact;
  if (ab >= 0 && ab < E::kAzimuthBins && zb >= 0 && zb < E::kZenithBins) {
    bin = static_cast<std::uint32_t>(zb) * E::kAzimuthBins + static_cast<std::uint32_t>(ab);
  } else {
    exact = Exact(x, y, z);
    bin = E::BinOf(exact->azimuth, exact->zenith);
  }
  counts_.Count(bin);
  Sample(bin, x, y, z);
  // Azimuth extremes of the bin column, exactly.
  Extremes& e = extremes_[bin % E::kAzimuthBins];
  if (!e.set) {
    e = {q[0], q[1], q[0], q[1], z, z, true};
  } else {
    if (Before(q[0], q[1], e.low_x, e.low_y)) {
      e.low_x = q[0];
      e.low_y = q[1];
      e.low_z = z;
    }
    if (Before(e.high_x, e.high_y, q[0], q[1])) {
      e.high_x = q[0];
      e.high_y = q[1];
      e.high_z = z;
    }
  }
  // Zenith extremes: a point needs its exact angles only when its coarse zenith comes within
  // twice the error of the running coarse extremes (the true extreme's approximation is never
  // farther than that from any other point's).
  if (zenith <= approx_low_ + 2 * kCoarseError || zenith >= approx_high_ - 2 * kCoarseError) {
    if (!exact) exact = Exact(x, y, z);
    approx_low_ = std::min(approx_low_, zenith);
    approx_high_ = std::max(approx_high_, zenith);
    const ZenithPoint point{exact->zenith, exact->azimuth, bin, true};
    if (LowerZenith(point, zenith_low_)) zenith_low_ = point;
    if (HigherZenith(point, zenith_high_)) zenith_high_ = point;
  }
  return true;
}

void ExtentPart::Sample(std::uint32_t bin, double x, double y, double z) {
  SpacingSample& sample = counts_.spacing();
  const bool in_row = sample.WantsRow(bin), in_column = sample.WantsColumn(bin);
  if (!in_row && !in_column) return;
  double azimuth, zenith;
  ApproxDirection(x, y, z, azimuth, zenith);  // within 1.2e-7 rad, a function of the point
  // A quantum's error moves the azimuth by up to about q / ρ and the zenith by q / r.
  const double rho = std::sqrt(x * x + y * y), r = std::sqrt(rho * rho + z * z);
  if (in_row) sample.AddToRow(bin, azimuth, rho > 0 ? quantum_ / rho : kPi);
  if (in_column) sample.AddToColumn(bin, zenith, quantum_ / r);
}

bool ExtentPart::LowerZenith(const ZenithPoint& a, const ZenithPoint& b) {
  if (!b.set) return true;
  if (a.zenith != b.zenith) return a.zenith < b.zenith;
  return a.azimuth != b.azimuth ? a.azimuth < b.azimuth : a.bin < b.bin;
}

bool ExtentPart::HigherZenith(const ZenithPoint& a, const ZenithPoint& b) {
  if (!b.set) return true;
  if (a.zenith != b.zenith) return a.zenith > b.zenith;
  return a.azimuth != b.azimuth ? a.azimuth < b.azimuth : a.bin < b.bin;
}

void ExtentPart::Merge(const ExtentPart& other) {
  if (other.quantum_ > 0) quantum_ = other.quantum_;
  counts_.Merge(other.counts_);
  for (std::size_t ab = 0; ab < extremes_.size(); ++ab) {
    Extremes& e = extremes_[ab];
    const Extremes& o = other.extremes_[ab];
    if (!o.set) continue;
    if (!e.set) {
      e = o;
      continue;
    }
    if (Before(o.low_x, o.low_y, e.low_x, e.low_y)) {
      e.low_x = o.low_x;
      e.low_y = o.low_y;
      e.low_z = o.low_z;
    }
    if (Before(e.high_x, e.high_y, o.high_x, o.high_y)) {
      e.high_x = o.high_x;
      e.high_y = o.high_y;
      e.high_z = o.high_z;
    }
  }
  if (other.zenith_low_.set && LowerZenith(other.zenith_low_, zenith_low_))
    zenith_low_ = other.zenith_low_;
  if (other.zenith_high_.set && HigherZenith(other.zenith_high_, zenith_high_))
    zenith_high_ = other.zenith_high_;
  approx_low_ = std::min(approx_low_, other.approx_low_);
  approx_high_ = std::max(approx_high_, other.approx_high_);
}

void ExtentPart::Finish(AngularExtent& into) const {
  into.Merge(counts_);
  for (std::uint32_t ab = 0; ab < extremes_.size(); ++ab) {
    const Extremes& e = extremes_[ab];
    if (!e.set) continue;
    for (const auto& [x, y, z] :
         {std::array<double, 3>{static_cast<double>(e.low_x) * quantum_,
                                static_cast<double>(e.low_y) * quantum_, e.low_z},
          std::array<double, 3>{static_cast<double>(e.high_x) * quantum_,
                                static_cast<double>(e.high_y) * quantum_, e.high_z}}) {
      const Direction d = DirectionOf(x, y, z);
      into.Extend(ab, d.azimuth, d.zenith);
    }
  }
  for (const ZenithPoint* point : {&zenith_low_, &zenith_high_})
    if (point->set)
      into.Extend(point->bin % AngularExtent::kAzimuthBins, point->azimuth, point->zenith);
}

}  // namespace asbuilt
