// Robust smoothing: the moving robust estimate of seed 000 §4.1, eq. (4.1), as a visitor.
//
// Owns: the per-point fit (FitMovingSurface) and the `smooth` visitor that runs it over a scan.
// For a reference point q the neighbours are its grid window (k × k cells, the halo supplying
// the cells of neighbour tiles and across the azimuth wrap). The surface is the quadratic height
// field S(p; a) = w − (a0 + a1·u + a2·v + a3·u² + a4·u·v + a5·v²) in a frame at q whose w axis
// is the normal of a robust start plane, so S is (nearly) the distance to the surface even at
// grazing incidence, where a height field along the beam would turn vertical; q is projected
// onto its surface along that axis (q + a0·n, the MLS projection). The start plane is fitted
// in q's beam frame, where the residuals are ranges: where the scanner's noise, outliers and
// mixed pixels lie. Eq. (4.1) is solved by iteratively reweighted least squares with weights
// w(r)/r · χ(|p − q|):
//   - Tukey's bi-weight, eq. (4.2), cut-off c = 4.685·s (95 % Gaussian efficiency), or
//   - the Lorentzian (the authors' earlier estimator) with σ = s, or
//   - plain least squares (the MLS baseline: χ only, one solve),
// where s is the residual scale. The robust estimators start from the least-quantile-of-squares
// plane of the window (30 % quantile, deterministic candidate triples), with s = its scale: a
// redescending estimator must start on the surface that holds most of the window, not between
// two surfaces at a crease or a silhouette. Each iteration then takes s = MadScale
// (algorithms/robust_weights.hpp) of the current residuals, allowed to shrink but not to grow,
// floored at half the archive's coordinate quantum; least squares needs neither. χ is the Gaussian
// exp(−|p − r|²/2S²) about r, q projected onto the start plane (Levin's MLS reference point:
// about q itself an outlier q would weigh only itself), with S = --sigma-spatial or by default
// the median distance of the window's neighbours from q across the beam (the window's own
// footprint, so the weight adapts to range). q is an outlier when |a0| ≥ 4.685·s_f, s_f the MAD
// of the residuals inside the last iteration's cut-off (for Tukey a zero weight; the
// same rule flags for the Lorentzian and LS). Output layer `smoothed`: channel "displacement"
// (float32 × 3: smoothed − stored position in metres, scanner frame; 0 for outliers, which keep
// their position) and "flags" (uint8: the point's flags with kFlagOutlier set for rejected points).
// float32 displacements of the sub-centimetre size smoothing produces are exact to ~1e-9 m, far
// inside 0.1 mm. Thread-safety: the visitor is immutable; FitMovingSurface is reentrant given its
// own scratch.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "algorithms/robust_weights.hpp"
#include "engine/visit/visitor.hpp"
#include "engine/visit/visitor_registry.hpp"

namespace asbuilt {

struct SmoothingOptions {
  RobustEstimator estimator = RobustEstimator::kTukey;
  int window = 7;              // k, odd, in [3, 2·T + 1]
  double sigma_spatial = 0.0;  // metres; 0 = the window's median footprint per point
  int max_iterations = 12;
};

struct SurfaceFit {
  double height = 0;  // a0: q's signed offset to its surface along `direction`, metres
  std::array<double, 3> direction{};  // unit normal of the fitting frame (q + a0·direction)
  double scale = 0;                   // final MAD scale s
  bool outlier = false;               // |a0| ≥ 4.685·s
  bool fitted = false;                // false when the window held too few points (fewer than 3)
  int iterations = 0;
};

// Scratch buffers of FitMovingSurface, reused between points to avoid allocation.
struct SurfaceFitScratch {
  std::vector<double> u, v, w, chi, residual, work, select;
  std::vector<std::array<std::uint32_t, 3>> triples;  // the start plane's candidate triples
  std::size_t triples_for = 0;                        // the window size they were drawn for
};

// Fits the moving surface of reference point q to `neighbours` (q itself included) and returns
// q's offset to it. `min_scale` floors the residual scale (half the coordinate quantum).
SurfaceFit FitMovingSurface(const std::array<double, 3>& q,
                            std::span<const std::array<double, 3>> neighbours,
                            const SmoothingOptions& options, double min_scale,
                            SurfaceFitScratch& scratch);

class SmoothVisitor final : public Visitor {
 public:
  explicit SmoothVisitor(SmoothingOptions options) : options_(options) {}
  std::string name() const override { return "smooth"; }
  std::string parameters() const override;
  std::string output() const override { return "smoothed"; }
  int halo() const override { return 1; }
  Status CheckScan(const ScanInfo& scan) const override;
  Status Visit(TileContext& context) const override;

 private:
  SmoothingOptions options_;
};

// The registry entry of `smooth`: parameters estimator (tukey|lorentz|ls), window (odd, 3..65,
// default 7), sigma_spatial (metres, 0 = the window's footprint), iterations (1..100, default 12),
// declared in smoothing.cpp.
const VisitorEntry& SmoothVisitorEntry();

}  // namespace asbuilt
