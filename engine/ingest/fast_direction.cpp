#include "engine/ingest/fast_direction.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <numbers>

namespace asbuilt {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTurn = 2 * std::numbers::pi;
constexpr double kEps = std::numeric_limits<double>::epsilon();  // 2^-52

std::atomic<std::uint64_t> exact_count{0};

// atan t ≈ t P(t²) on |t| ≤ tan(π/8): a least-squares fit on Chebyshev nodes refined towards
// equal ripple (Lawson); its largest error, sampled every 2e-7 of t, is 1.2e-10 (the test checks
// it against atan2 on millions of points).
constexpr double kAtan[] = {0.9999999962705384,   -0.33333271105656576, 0.19997023125097843,
                            -0.14224160555857748, 0.10480594768721643,  -0.05837788303648207};

double AtanReduced(double t) {
  const double s = t * t;
  double sum = kAtan[5];
  for (int k = 4; k >= 0; --k)
    sum = sum * s + kAtan[k];
  return sum * t;
}

// atan2(y, x) for (x, y) ≠ (0, 0), within 2e-10 of the true angle.
double ApproxAtan2(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const double small = std::min(ax, ay), large = std::max(ax, ay);
  double t = small / large;  // [0, 1]
  double base = 0;
  if (t > 0.41421356237309503) {  // tan(π/8): atan t = π/4 + atan((t − 1)/(t + 1))
    t = (t - 1) / (t + 1);
    base = kPi / 4;
  }
  double a = base + AtanReduced(t);
  if (ay > ax) a = kPi / 2 - a;
  if (x < 0) a = kPi - a;
  return y < 0 ? -a : a;
}

Direction Exact(double x, double y, double z) {
  exact_count.fetch_add(1, std::memory_order_relaxed);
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
  return exact_count.load();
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
      const double a = d / grid_.azimuth_step();
      const double column =
          StableFloor(a, (kApproxDirectionError + 16 * kEps * kTurn) / grid_.azimuth_step() +
                             8 * kEps * std::abs(a));
      const double v = (zenith - grid_.zenith_start()) / grid_.zenith_step();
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

ExtentPart::ExtentPart()
    : azimuth_low_(AngularExtent::kAzimuthBins, std::numeric_limits<double>::infinity()),
      azimuth_high_(AngularExtent::kAzimuthBins, -std::numeric_limits<double>::infinity()),
      zenith_low_(std::numeric_limits<double>::infinity()),
      zenith_high_(-std::numeric_limits<double>::infinity()) {}

bool ExtentPart::Add(double x, double y, double z) {
  double azimuth, zenith;
  if (!ApproxDirection(x, y, z, azimuth, zenith)) return false;
  // The bin as AngularExtent::BinOf computes it: floor((θ + π) / 2π · 1800), floor(φ / π · 900),
  // clamped to the bins.
  using E = AngularExtent;
  const double a = (azimuth + kPi) / kTurn * E::kAzimuthBins;
  const double v = zenith / kPi * E::kZenithBins;
  const double ab =
      StableFloor(a, (kApproxDirectionError + 8 * kEps * kTurn) / kTurn * E::kAzimuthBins +
                         8 * kEps * std::abs(a));
  const double zb = StableFloor(
      v, (kApproxDirectionError + 8 * kEps * kPi) / kPi * E::kZenithBins + 8 * kEps * std::abs(v));
  std::uint32_t bin;
  std::optional<Direction> exact;
  if (ab >= 0 && ab < E::kAzimuthBins && zb >= 0 && zb < E::kZenithBins) {
    bin = static_cast<std::uint32_t>(zb) * E::kAzimuthBins + static_cast<std::uint32_t>(ab);
  } else {
    exact = Exact(x, y, z);
    bin = E::BinOf(exact->azimuth, exact->zenith);
  }
  extent_.Count(bin);
  // A point is an extreme candidate when its approximate angle is within twice the error of the
  // running approximate extreme: the true extreme's approximation is never farther than that
  // from any other point's, so the exact extremes are exact.
  const std::uint32_t column = bin % E::kAzimuthBins;
  constexpr double kTwice = 2 * kApproxDirectionError;
  double& low = azimuth_low_[column];
  double& high = azimuth_high_[column];
  if (azimuth <= low + kTwice || azimuth >= high - kTwice || zenith <= zenith_low_ + kTwice ||
      zenith >= zenith_high_ - kTwice) {
    if (!exact) exact = Exact(x, y, z);
    extent_.Extend(column, exact->azimuth, exact->zenith);
    low = std::min(low, azimuth);
    high = std::max(high, azimuth);
    zenith_low_ = std::min(zenith_low_, zenith);
    zenith_high_ = std::max(zenith_high_, zenith);
  }
  return true;
}

void ExtentPart::MergeInto(AngularExtent& into) const {
  into.Merge(extent_);
}

}  // namespace asbuilt
