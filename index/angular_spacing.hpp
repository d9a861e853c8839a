// SpacingSample and MeasureSpacing: the angular step of the scanner that took a point set,
// measured from the directions of the points, so that the binning grid (angular_grid.hpp
// FitAngularGrid) can follow the scanner's own lattice.
//
// Owns: a bounded, order-independent sample of directions in thin strips, and the measurement.
// A terrestrial scanner samples azimuth and zenith at fixed steps Δθ, Δφ (seed 000 §3.1), so seen
// from the scanner the azimuths of the points in a thin zenith band take one value per column
// (clusters a quantisation jitter wide) and the zenith angles in a thin azimuth band one value
// per row. Range noise, mixed pixels and occlusion edges move points along their beams, never
// across them, so they do not disturb the clusters; no-return cells only leave clusters out.
//   Sample: every point of the strips chosen by a hash of the strip (0.2° × 1.6° pieces of
//   AngularExtent's zenith-bin rows for the azimuth, 1.6° × 0.2° pieces of its azimuth-bin
//   columns for the zenith), halving the chosen strips whenever a thread's sample passes kCap
//   entries. The chosen strips are those
//   whose hash has at least `level` trailing zeros, so every part of a point set ends at the
//   same sample whatever the order, the threads and the merges.
//   Measure, per axis: the entries of each strip sorted by angle are cut into clusters where
//   neighbours lie more than a quarter of the rough step apart (entries whose quantisation
//   jitter exceeds 1/16 of it — points next to the poles, where the azimuth is ill-conditioned —
//   are left out); the gaps between successive cluster centres are multiples of the step. The
//   step is the median gap refined to Σ gaps / Σ round(gap / median) over the gaps within 0.2 of
//   a multiple (at most 8), and the lattice is accepted when at least 80 % of the gaps are such
//   multiples and there are at least 64. The phase (where the samples lie modulo the step) is the
//   circular mean of the cluster centres (Mardia & Jupp, Directional Statistics, 2000, §2.2.1),
//   with its mean resultant length R as the confidence.
// A cloud with no such lattice (a merged multi-station cloud, or one binned around a point that
// is no scanner) gives no measurement; FitAngularGrid then falls back to the density rule.
// Thread-safety: a SpacingSample is filled by one thread; MeasureSpacing is pure.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace asbuilt {

class SpacingSample {
 public:
  static constexpr std::size_t kCap = std::size_t{1} << 16;  // entries per axis and part (1 MiB)

  // Whether a point of AngularExtent bin `bin` is sampled for the azimuth (its row strip) or
  // the zenith (its column strip): cheap, for the caller to compute the angles only then.
  bool WantsRow(std::uint32_t bin) const { return StripLevel(RowStrip(bin)) >= rows_.level; }
  bool WantsColumn(std::uint32_t bin) const {
    return StripLevel(ColumnStrip(bin)) >= columns_.level;
  }
  // A point's azimuth (resp. zenith), with a bound on its error from quantisation (radians).
  // REQUIRES: WantsRow(bin) (resp. WantsColumn(bin)).
  void AddToRow(std::uint32_t bin, double azimuth, double jitter) {
    rows_.Add({azimuth, static_cast<float>(jitter), RowStrip(bin)});
  }
  void AddToColumn(std::uint32_t bin, double zenith, double jitter) {
    columns_.Add({zenith, static_cast<float>(jitter), ColumnStrip(bin)});
  }
  void Merge(const SpacingSample& other);
  // The share of the sampled points that repeat another sampled point exactly (same strip, angle
  // and jitter — the jitter follows from the range, so a repeat is the same point written twice,
  // as some exporters do): the smaller of the two axes' shares; 0 below 5 % (chance
  // coincidences) or with under 256 entries on either. Order-independent like the sample itself.
  double RepeatedShare() const;

  struct Entry {
    double angle = 0;
    float jitter = 0;
    std::uint32_t strip = 0;
  };
  const std::vector<Entry>& row_entries() const { return rows_.entries; }
  const std::vector<Entry>& column_entries() const { return columns_.entries; }

 private:
  // Strips: a row strip is one 0.2° zenith bin by kPiece azimuth bins (1.6°), a column strip
  // one 0.2° azimuth bin by kPiece zenith bins, so the sample spreads over many places.
  static constexpr std::uint32_t kPiece = 8;
  static constexpr std::uint32_t kAzimuthBins = 1800, kZenithBins = 900;  // AngularExtent's
  static constexpr std::uint32_t kRowPieces = (kAzimuthBins + kPiece - 1) / kPiece;
  static constexpr std::uint32_t kColumnPieces = (kZenithBins + kPiece - 1) / kPiece;
  static constexpr std::uint32_t kStrips = kZenithBins * kRowPieces + kAzimuthBins * kColumnPieces;
  static std::uint32_t RowStrip(std::uint32_t bin) {
    return bin / kAzimuthBins * kRowPieces + bin % kAzimuthBins / kPiece;
  }
  static std::uint32_t ColumnStrip(std::uint32_t bin) {
    return kZenithBins * kRowPieces + bin % kAzimuthBins * kColumnPieces +
           bin / kAzimuthBins / kPiece;
  }
  // Trailing zeros of the strip's hash: the strip is sampled while its level reaches the part's.
  static int StripLevel(std::uint32_t strip);
  struct Strips {
    std::vector<Entry> entries;
    int level = 0;
    void Add(const Entry& entry);
    void Raise(int to);  // drops the strips below level `to`
    void Merge(const Strips& other);
  };
  Strips rows_, columns_;
};

struct AxisSpacing {
  double step = 0;       // radians
  double phase = 0;      // the samples lie at phase + k·step (k integer), phase in [0, step)
  double coherence = 0;  // mean resultant length of the samples' phases at `step`, 0..1
  std::size_t gaps = 0;  // gaps the step was measured from
};

struct MeasuredSpacing {
  AxisSpacing azimuth, zenith;
  std::vector<double> azimuth_centres;  // the azimuth clusters' centres, for PhaseAt
};

// Each axis measured on its own: a scanner that sweeps a profile (a 2D line scanner turned about
// its axis, as on mobile and indoor rigs) has rows at a fixed zenith step while its sweeps stand
// at uneven azimuths, so one axis may show a lattice while the other does not.
struct AxisMeasurements {
  std::optional<AxisSpacing> azimuth, zenith;
  std::vector<double> azimuth_centres;  // filled when the azimuth is measured
};
// `rough_step` (radians, > 0) is the density's estimate (about one cell per point) that sets
// the cluster and jitter thresholds.
AxisMeasurements MeasureEachAxis(const SpacingSample& sample, double rough_step);

// Both steps, or none when either axis shows no lattice (MeasureEachAxis, both present).
std::optional<MeasuredSpacing> MeasureSpacing(const SpacingSample& sample, double rough_step);

// The circular mean phase of `angles` at `step` and its coherence; `gaps` left 0 (FitAngularGrid
// recomputes the azimuth phase at the step a full turn is snapped to).
AxisSpacing PhaseAt(const std::vector<double>& angles, double step);

}  // namespace asbuilt
