#include "tools/simulator/beam_model.hpp"

#include <algorithm>
#include <cmath>

namespace asbuilt::sim {
namespace {

double TanFromCos(double c, double cap) {
  if (c <= 0) return cap;
  return std::min(cap, std::sqrt(std::max(0.0, 1.0 - c * c)) / c);
}

}  // namespace

void BeamCounters::Add(const BeamCounters& other) {
  returns += other.returns;
  no_returns += other.no_returns;
  edge_cells += other.edge_cells;
  mixed_pixels += other.mixed_pixels;
  outliers += other.outliers;
}

BeamModel::BeamModel(const ScannerSettings& settings, const std::vector<SceneObject>& objects)
    : settings_(settings), tan_cap_(std::tan(85.0 * kPi / 180.0)) {
  albedo_.reserve(objects.size());
  for (const SceneObject& object : objects)
    albedo_.push_back(object.albedo);
}

double BeamModel::BaseIntensity(double albedo, double cos_incidence, double range) const {
  // Lambertian return with an inverse-square-like fall-off that saturates near the scanner
  // (scanners compress the dynamic range of near returns).
  const double q = range / settings_.intensity_reference_range_m;
  return albedo * cos_incidence / (1.0 + q * q);
}

bool BeamModel::IsDepthEdge(const GeoSample& self, const GeoSample& n, double step) const {
  if (n.object < 0) return false;  // open sky behind an edge mixes with nothing
  const double gap = std::abs(n.range - self.range);
  const double slope =
      std::max(TanFromCos(self.cos_incidence, tan_cap_), TanFromCos(n.cos_incidence, tan_cap_));
  // A continuous surface changes range by about r·δ·tan(α) between neighbouring beams; twice that
  // plus the minimum gap separates a true discontinuity from a steep surface.
  const double continuous = 2.0 * 0.5 * (self.range + n.range) * step * slope;
  return gap > settings_.mixed_pixel_min_gap_m + continuous;
}

Measurement BeamModel::Measure(const GeoSample& self, const GeoSample* const neighbours[4],
                               const double steps[4], CounterRng& rng,
                               BeamCounters& counters) const {
  Measurement m;
  if (self.object < 0) {
    ++counters.no_returns;
    return m;
  }
  ++counters.returns;
  m.label = self.object;
  const double albedo = albedo_[static_cast<std::size_t>(self.object)];
  double intensity = BaseIntensity(albedo, self.cos_incidence, self.range);
  double range = self.range;

  // The neighbour across the largest depth gap, if any.
  const GeoSample* across = nullptr;
  double largest_gap = 0;
  for (int k = 0; k < 4; ++k) {
    const GeoSample* n = neighbours[k];
    if (n == nullptr || !IsDepthEdge(self, *n, steps[k])) continue;
    const double gap = std::abs(n->range - self.range);
    if (gap > largest_gap) {
      largest_gap = gap;
      across = n;
    }
  }
  // Draw order is fixed per cell whatever the branch, so one cell's outcome never shifts the
  // random numbers of the next.
  const double u_mixed = rng.Uniform();
  const double weight = rng.Uniform();
  const double u_outlier = rng.Uniform();
  const double u_outlier_range = rng.Uniform();
  const double range_noise = rng.Gaussian();
  const double intensity_noise = rng.Gaussian();

  if (across != nullptr) {
    ++counters.edge_cells;
    if (u_mixed < settings_.mixed_pixel_probability) {
      // The footprint straddles both surfaces; a phase-based scanner reports a range between
      // them, along this beam, weighted by how much of the footprint each one takes.
      ++counters.mixed_pixels;
      const double other_albedo = albedo_[static_cast<std::size_t>(across->object)];
      const double other_intensity =
          BaseIntensity(other_albedo, across->cos_incidence, across->range);
      range += weight * (across->range - self.range);
      intensity = (1 - weight) * intensity + weight * other_intensity;
      m.label |= kLabelMixedBit;
    }
  }
  if ((m.label & kLabelMixedBit) == 0 && u_outlier < settings_.outlier_probability) {
    ++counters.outliers;
    range =
        settings_.min_range_m + u_outlier_range * (settings_.max_range_m - settings_.min_range_m);
    intensity *= 0.5;  // stray returns are weak
    m.label |= kLabelOutlierBit;
  } else {
    range += RangeSigma(range) * range_noise;
  }
  m.range = std::max(range, 0.0);
  m.intensity = std::clamp(intensity + settings_.intensity_noise * intensity_noise, 0.0, 1.0);
  return m;
}

}  // namespace asbuilt::sim
