// What the scanner reports for one beam, given the geometric truth along it and around it.
//
// Owns: the measurement model — no-return rule, range noise σ(r) = a + b·r, intensity
// (albedo × cos(incidence) × range fall-off + noise), depth-edge detection and mixed pixels
// (seed 000 §1, §4.1: "a laser beam is reflected from multiple surfaces"), random outliers — and
// the per-cell label encoding written to the labels file.
// Thread-safety: BeamModel is immutable; Measure() is const and draws only from the CounterRng
// passed in, so concurrent calls with distinct generators are safe.
#pragma once

#include <cstdint>
#include <vector>

#include "tools/simulator/counter_rng.hpp"
#include "tools/simulator/scene.hpp"

namespace asbuilt::sim {

// Label of a cell: the object id (index in the scene's objects) of the surface the beam centre
// hit, with flag bits; kLabelNoReturn for a cell without a return.
inline constexpr std::int32_t kLabelNoReturn = -1;
inline constexpr std::int32_t kLabelOutlierBit = std::int32_t{1} << 30;
inline constexpr std::int32_t kLabelMixedBit = std::int32_t{1} << 29;
inline constexpr std::int32_t kLabelObjectMask = kLabelMixedBit - 1;

// The true geometry along one beam: the nearest surface within the scanner's range limits.
struct GeoSample {
  double range = 0;          // m; meaningful only when object >= 0
  float cos_incidence = 0;   // |cos| of the angle between the beam and the surface normal
  std::int32_t object = -1;  // -1: no surface within [min_range, max_range]
};

struct Measurement {
  double range = 0;      // reported range along the beam; 0 for no return
  double intensity = 0;  // 0..1
  std::int32_t label = kLabelNoReturn;
};

struct BeamCounters {
  std::uint64_t returns = 0;
  std::uint64_t no_returns = 0;
  std::uint64_t edge_cells = 0;    // returned cells at a depth edge
  std::uint64_t mixed_pixels = 0;  // edge cells whose return was mixed
  std::uint64_t outliers = 0;

  void Add(const BeamCounters& other);
};

class BeamModel {
 public:
  BeamModel(const ScannerSettings& settings, const std::vector<SceneObject>& objects);

  double RangeSigma(double range) const {
    return settings_.range_noise_a_m + settings_.range_noise_b * range;
  }
  // Noise-free intensity of a surface of `albedo` seen at `cos_incidence` from `range`.
  double BaseIntensity(double albedo, double cos_incidence, double range) const;

  // True when a neighbour sample `n`, `step` radians away, lies across a depth edge from `self`.
  bool IsDepthEdge(const GeoSample& self, const GeoSample& n, double step) const;

  // The measurement of one cell. `neighbours[k]` (nullptr where the grid has none) are the cells
  // left/right/above/below, `steps[k]` their angular distance in radians.
  Measurement Measure(const GeoSample& self, const GeoSample* const neighbours[4],
                      const double steps[4], CounterRng& rng, BeamCounters& counters) const;

  const ScannerSettings& settings() const { return settings_; }

 private:
  ScannerSettings settings_;
  std::vector<double> albedo_;  // per object
  double tan_cap_;              // tan of the 85° incidence cap
};

}  // namespace asbuilt::sim
