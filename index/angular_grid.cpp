#include "index/angular_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

namespace asbuilt {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTurn = 2 * std::numbers::pi;
// Directions within this fraction of a step outside the grid's edges are rounding, not outside.
constexpr double kEdgeSlack = 1e-6;

double WrapPositive(double angle) {
  double a = std::fmod(angle, kTurn);
  if (a < 0) a += kTurn;
  return a >= kTurn ? 0.0 : a;
}

// A phase below this mean resultant length is no phase (the samples do not repeat at the step).
constexpr double kCoherentPhase = 0.5;
// A measured lattice may have at most this many cells per point of the density rule's.
constexpr double kMaxCellsPerDensityCell = 4;
// The density rule's grid may have at most this many cells per point in its whole box.
constexpr double kMaxCellsPerPoint = 4;

// The density rule's step δ = sqrt(A / N) (see FitAngularGrid in the header).
double DensityStep(const std::vector<std::uint32_t>& counts, double points) {
  using E = AngularExtent;
  const double bin = kTurn / E::kAzimuthBins;  // 0.2°, the same in zenith
  std::uint32_t width = E::kAzimuthBins, height = E::kZenithBins;
  std::vector<std::uint8_t> level(counts.size());
  std::vector<std::uint32_t> block_w(width, 1), block_h(height, 1);  // in level-0 bins
  for (std::size_t i = 0; i < level.size(); ++i)
    level[i] = counts[i] > 0;
  for (int k = 0;; ++k) {
    double occupied_bins = 0, area_bins = 0;
    for (std::uint32_t zb = 0; zb < height; ++zb)
      for (std::uint32_t ab = 0; ab < width; ++ab)
        if (level[std::size_t{zb} * width + ab]) {
          occupied_bins += 1;
          area_bins += static_cast<double>(block_w[ab]) * block_h[zb];
        }
    if (points >= 4 * occupied_bins || k == 6) return std::sqrt(area_bins * bin * bin / points);
    // Next level: blocks of 2 × 2.
    const std::uint32_t w2 = (width + 1) / 2, h2 = (height + 1) / 2;
    std::vector<std::uint8_t> next(std::size_t{w2} * h2, 0);
    for (std::uint32_t zb = 0; zb < height; ++zb)
      for (std::uint32_t ab = 0; ab < width; ++ab)
        if (level[std::size_t{zb} * width + ab]) next[std::size_t{zb / 2} * w2 + ab / 2] = 1;
    std::vector<std::uint32_t> w_next(w2, 0), h_next(h2, 0);
    for (std::uint32_t ab = 0; ab < width; ++ab)
      w_next[ab / 2] += block_w[ab];
    for (std::uint32_t zb = 0; zb < height; ++zb)
      h_next[zb / 2] += block_h[zb];
    level = std::move(next);
    block_w = std::move(w_next);
    block_h = std::move(h_next);
    width = w2;
    height = h2;
  }
}

// The first cell edge at or below `low` when cells of `step` are centred on anchor + k·step
// (no anchor: the edge is `low` itself).
double FirstEdge(double low, double step, std::optional<double> anchor) {
  if (!anchor) return low;
  const double base = *anchor - step / 2;
  return base + step * std::floor((low - base) / step);
}

// The largest circular run of empty azimuth bins: its length and the bin just after it.
struct EmptyRun {
  std::uint32_t length = 0, end = 0;
};

EmptyRun LargestEmptyRun(const std::vector<double>& azimuth_min,
                         const std::vector<double>& azimuth_max) {
  const auto bins = static_cast<std::uint32_t>(azimuth_min.size());
  EmptyRun best;
  std::uint32_t run = 0;
  for (std::uint32_t i = 0; i < 2 * bins; ++i) {  // twice round: runs may wrap
    const std::uint32_t ab = i % bins;
    if (!(azimuth_min[ab] <= azimuth_max[ab])) {
      run = std::min(run + 1, bins);
    } else {
      if (run > best.length) best = {run, ab};
      run = 0;
    }
  }
  return best;
}

// The steps: given, the scanner's measured lattice (both axes or one), or the density rule.
struct Resolution {
  double azimuth = 0, zenith = 0;
  bool azimuth_measured = false, zenith_measured = false;
  MeasuredSpacing lattice;  // the measured axes' steps and phases
  bool measured() const { return azimuth_measured || zenith_measured; }
};

Resolution ChooseResolution(const std::vector<std::uint32_t>& counts, std::uint64_t points,
                            const SpacingSample& sample, double step) {
  Resolution out;
  out.azimuth = out.zenith = step;
  if (step > 0) return out;
  // Points written twice are one sample of the surface: the density counts them once.
  const double distinct = static_cast<double>(points) * (1.0 - sample.RepeatedShare());
  const double density = DensityStep(counts, std::max(1.0, distinct));
  out.azimuth = out.zenith = density;
  AxisMeasurements axes = MeasureEachAxis(sample, density);
  if (axes.azimuth && axes.zenith) {
    // Too fine for the points: not the lattice of this cloud.
    if (axes.azimuth->step * axes.zenith->step * kMaxCellsPerDensityCell >= density * density) {
      out.azimuth = axes.azimuth->step;
      out.zenith = axes.zenith->step;
      out.azimuth_measured = out.zenith_measured = true;
    }
  } else if (axes.azimuth || axes.zenith) {
    // One axis on the scanner's lattice, the other from the density: cells of the same area as
    // the density rule's square ones, so the occupied part still holds about one point per cell
    // while the measured axis keeps one row (or column) per scan line; square cells would leave
    // whole columns empty wherever the sweeps stand farther apart than the density's side.
    const double measured = axes.azimuth ? axes.azimuth->step : axes.zenith->step;
    if (measured * kMaxCellsPerDensityCell >= density &&
        measured <= kMaxCellsPerDensityCell * density) {
      const double other = density * density / measured;
      out.azimuth = axes.azimuth ? measured : other;
      out.zenith = axes.zenith ? measured : other;
      out.azimuth_measured = axes.azimuth.has_value();
      out.zenith_measured = axes.zenith.has_value();
    }
  }
  if (out.azimuth_measured) {
    out.lattice.azimuth = *axes.azimuth;
    out.lattice.azimuth_centres = std::move(axes.azimuth_centres);
  }
  if (out.zenith_measured) out.lattice.zenith = *axes.zenith;
  return out;
}

// Cells of `delta` from `start` that hold [low, low + span] (from low itself: exactly as the grid
// was always cut).
double CellsFrom(double start, double low, double span, double delta) {
  return std::floor((start == low ? span : low + span - start) / delta) + 1;
}

// One axis of the grid: its first edge, step and cells.
struct Axis {
  double start = 0, step = 0, cells = 0;
};

// The azimuth axis over [low, low + span] (a full turn: from -π, cells closing the turn), its
// cell edges half a step off the lattice's phase when `lattice` is given.
Axis AzimuthAxis(bool full_turn, double low, double span, double delta,
                 const MeasuredSpacing* lattice) {
  Axis axis{low, delta, 0};
  if (full_turn) {
    axis.cells = std::max(1.0, std::round(kTurn / delta));
    axis.step = kTurn / axis.cells;
    if (lattice) {
      const AxisSpacing phase = PhaseAt(lattice->azimuth_centres, axis.step);
      if (phase.coherence >= kCoherentPhase) axis.start = FirstEdge(-kPi, axis.step, phase.phase);
    }
    return axis;
  }
  std::optional<double> anchor;
  if (lattice) anchor = lattice->azimuth.coherence >= kCoherentPhase ? lattice->azimuth.phase : low;
  axis.start = FirstEdge(low, delta, anchor);
  axis.cells = CellsFrom(axis.start, low, span, delta);
  if (axis.cells * delta > kTurn + delta) {  // the half cell would pass a turn
    axis.start = low;
    axis.cells = std::floor(span / delta) + 1;
  }
  return axis;
}

Axis ZenithAxis(double low, double span, double delta, const MeasuredSpacing* lattice) {
  std::optional<double> anchor;
  if (lattice) anchor = lattice->zenith.coherence >= kCoherentPhase ? lattice->zenith.phase : low;
  Axis axis{FirstEdge(low, delta, anchor), delta, 0};
  axis.cells = CellsFrom(axis.start, low, span, delta);
  return axis;
}

}  // namespace

Direction DirectionOf(double x, double y, double z) {
  const double r = std::sqrt(x * x + y * y + z * z);
  if (!(r > 0)) return {};
  return {std::atan2(y, x), std::acos(std::clamp(z / r, -1.0, 1.0)), r};
}

Result<AngularGrid> AngularGrid::Create(double azimuth_start, double azimuth_step,
                                        std::uint32_t columns, double zenith_start,
                                        double zenith_step, std::uint32_t rows, bool wraps) {
  if (!(azimuth_step > 0) || !(zenith_step > 0) || !std::isfinite(azimuth_step) ||
      !std::isfinite(zenith_step) || !std::isfinite(azimuth_start) || !std::isfinite(zenith_start))
    return Status::InvalidArgument("angular grid steps must be positive and finite");
  if (columns == 0 || rows == 0)
    return Status::InvalidArgument("angular grid of " + std::to_string(columns) + " x " +
                                   std::to_string(rows) + " cells is empty");
  if (zenith_start < -zenith_step ||
      zenith_start + static_cast<double>(rows) * zenith_step > kPi + 2 * zenith_step)
    return Status::InvalidArgument("angular grid zenith band leaves [0, pi]");
  if (wraps && std::abs(static_cast<double>(columns) * azimuth_step - kTurn) > 1e-9 * kTurn)
    return Status::InvalidArgument("a wrapping angular grid must close the full turn");
  if (!wraps && static_cast<double>(columns) * azimuth_step > kTurn + azimuth_step)
    return Status::InvalidArgument("angular grid spans more than a turn without wrapping");
  AngularGrid grid;
  grid.azimuth_start_ = azimuth_start;
  grid.azimuth_step_ = azimuth_step;
  grid.zenith_start_ = zenith_start;
  grid.zenith_step_ = zenith_step;
  grid.columns_ = columns;
  grid.rows_ = rows;
  grid.wraps_ = wraps;
  return grid;
}

std::optional<CellCoord> AngularGrid::CellOf(double azimuth, double zenith) const {
  if (!std::isfinite(azimuth) || !std::isfinite(zenith)) return std::nullopt;
  const double a = WrapPositive(azimuth - azimuth_start_) / azimuth_step_;
  double column = std::floor(a);
  const double columns = static_cast<double>(columns_);
  if (column >= columns) {
    if (wraps_ || a <= columns + kEdgeSlack) {
      column = columns - 1;
    } else if (a >= kTurn / azimuth_step_ - kEdgeSlack) {
      column = 0;  // just below the start, by rounding
    } else {
      return std::nullopt;
    }
  }
  const double z = (zenith - zenith_start_) / zenith_step_;
  double row = std::floor(z);
  if (row < 0) {
    if (z < -kEdgeSlack) return std::nullopt;
    row = 0;
  }
  if (row >= static_cast<double>(rows_)) {
    if (z > static_cast<double>(rows_) + kEdgeSlack) return std::nullopt;
    row = static_cast<double>(rows_) - 1;
  }
  return CellCoord{static_cast<std::uint32_t>(column), static_cast<std::uint32_t>(row)};
}

Direction AngularGrid::CentreOf(CellCoord cell) const {
  double azimuth = azimuth_start_ + (static_cast<double>(cell.column) + 0.5) * azimuth_step_;
  azimuth = WrapPositive(azimuth + kPi) - kPi;
  if (azimuth <= -kPi) azimuth += kTurn;
  return {azimuth, zenith_start_ + (static_cast<double>(cell.row) + 0.5) * zenith_step_, 1.0};
}

AngularExtent::AngularExtent()
    : counts_(std::size_t{kAzimuthBins} * kZenithBins, 0),
      azimuth_min_(kAzimuthBins, std::numeric_limits<double>::infinity()),
      azimuth_max_(kAzimuthBins, -std::numeric_limits<double>::infinity()),
      zenith_min_(std::numeric_limits<double>::infinity()),
      zenith_max_(-std::numeric_limits<double>::infinity()) {}

std::uint32_t AngularExtent::BinOf(double azimuth, double zenith) {
  const double a = (azimuth + kPi) / kTurn * kAzimuthBins;
  const double z = zenith / kPi * kZenithBins;
  const auto ab = static_cast<std::uint32_t>(std::clamp(a, 0.0, kAzimuthBins - 1.0));
  const auto zb = static_cast<std::uint32_t>(std::clamp(z, 0.0, kZenithBins - 1.0));
  return zb * kAzimuthBins + ab;
}

void AngularExtent::Add(std::uint32_t bin, double azimuth, double zenith) {
  Count(bin);
  Extend(bin % kAzimuthBins, azimuth, zenith);
  if (spacing_.WantsRow(bin)) spacing_.AddToRow(bin, azimuth, 0);
  if (spacing_.WantsColumn(bin)) spacing_.AddToColumn(bin, zenith, 0);
}

void AngularExtent::Extend(std::uint32_t azimuth_bin, double azimuth, double zenith) {
  azimuth_min_[azimuth_bin] = std::min(azimuth_min_[azimuth_bin], azimuth);
  azimuth_max_[azimuth_bin] = std::max(azimuth_max_[azimuth_bin], azimuth);
  zenith_min_ = std::min(zenith_min_, zenith);
  zenith_max_ = std::max(zenith_max_, zenith);
}

void AngularExtent::Merge(const AngularExtent& other) {
  for (std::size_t i = 0; i < counts_.size(); ++i)
    counts_[i] += other.counts_[i];
  for (std::uint32_t ab = 0; ab < kAzimuthBins; ++ab) {
    azimuth_min_[ab] = std::min(azimuth_min_[ab], other.azimuth_min_[ab]);
    azimuth_max_[ab] = std::max(azimuth_max_[ab], other.azimuth_max_[ab]);
  }
  zenith_min_ = std::min(zenith_min_, other.zenith_min_);
  zenith_max_ = std::max(zenith_max_, other.zenith_max_);
  count_ += other.count_;
  spacing_.Merge(other.spacing_);
}

Result<AngularGrid> FitAngularGrid(const AngularExtent& extent, double step,
                                   std::uint32_t tile_size) {
  using E = AngularExtent;
  if (extent.count_ == 0) return Status::InvalidArgument("no points to fit an angular grid to");
  if (tile_size == 0) return Status::InvalidArgument("tile size 0");
  const EmptyRun gap = LargestEmptyRun(extent.azimuth_min_, extent.azimuth_max_);
  const double zenith_low = extent.zenith_min_;
  const double zenith_span = std::max(extent.zenith_max_ - extent.zenith_min_, 0.0);
  Resolution delta = ChooseResolution(extent.counts_, extent.count_, extent.spacing_, step);

  // The azimuth extent: the complement of the largest empty run, or the full turn when that run
  // is at most two cells (the sampling of a full turn, not its edge).
  const double bin_width = kTurn / E::kAzimuthBins;
  const bool full_turn = static_cast<double>(gap.length) * bin_width <= 2 * delta.azimuth;
  double azimuth_low = -kPi, azimuth_span = kTurn;
  if (!full_turn) {
    const std::uint32_t first = gap.end;
    const std::uint32_t last = (first + E::kAzimuthBins - gap.length - 1) % E::kAzimuthBins;
    azimuth_low = extent.azimuth_min_[first];
    azimuth_span = extent.azimuth_max_[last] - azimuth_low;
    if (last < first || (last == first && azimuth_span < 0)) azimuth_span += kTurn;
    azimuth_span = std::max(azimuth_span, 0.0);
  }
  if (!(step > 0) && !(delta.azimuth_measured && delta.zenith_measured)) {
    // Seen from a point that is no scanner, the points crowd into part of the grid's box: at
    // most kMaxCellsPerPoint cells per point in the whole box bound its memory (an axis on the
    // lattice keeps its step; the other is raised).
    const double box = azimuth_span * std::max(zenith_span, delta.zenith);
    const double least_area = box / (kMaxCellsPerPoint * static_cast<double>(extent.count_));
    if (delta.azimuth_measured)
      delta.zenith = std::max(delta.zenith, least_area / delta.azimuth);
    else if (delta.zenith_measured)
      delta.azimuth = std::max(delta.azimuth, least_area / delta.zenith);
    else
      delta.azimuth = delta.zenith = std::max(delta.azimuth, std::sqrt(least_area));
  }
  // Dimensions, coarsened until the grid fits the tile key and the cell budget; the lattice's
  // phases hold at its own steps only.
  for (int attempt = 0; attempt < 200; ++attempt, delta.azimuth *= 1.1, delta.zenith *= 1.1) {
    const MeasuredSpacing* lattice = attempt == 0 ? &delta.lattice : nullptr;
    const Axis a = AzimuthAxis(full_turn, azimuth_low, azimuth_span, delta.azimuth,
                               delta.azimuth_measured ? lattice : nullptr);
    const Axis z = ZenithAxis(zenith_low, zenith_span, delta.zenith,
                              delta.zenith_measured ? lattice : nullptr);
    const double tile = tile_size;
    if (a.cells * z.cells > 2147483648.0 || std::ceil(a.cells / tile) > 65535 ||
        std::ceil(z.cells / tile) > 65535)
      continue;
    return AngularGrid::Create(a.start, a.step, static_cast<std::uint32_t>(a.cells), z.start,
                               z.step, static_cast<std::uint32_t>(z.cells), full_turn);
  }
  return Status::InvalidArgument("no angular resolution keeps the grid within 2^31 cells");
}

}  // namespace asbuilt
