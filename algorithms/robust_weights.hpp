// Robust weight functions for the moving robust estimate of seed 000 §4.1.
//
// Owns: the influence functions ψ(r) of eq. (4.1)/(4.2) and the IRLS weights ψ(r)/r they imply,
// for Tukey's bi-weight (eq. 4.2), the Lorentzian (the authors' earlier estimator) and plain least
// squares (the MLS baseline), plus the robust residual scale that sets the cut-off c.
// Thread-safety: pure functions.
#pragma once

#include <span>
#include <string_view>

#include "storage/status.hpp"

namespace asbuilt {

enum class RobustEstimator { kTukey, kLorentzian, kLeastSquares };

// "tukey" | "lorentz" | "ls".
Result<RobustEstimator> ParseRobustEstimator(std::string_view name);

// Tukey's bi-weight, seed 000 eq. (4.2): ψ(r) = r (1 − r²/c²)² for |r| < c, else 0.
double TukeyPsi(double r, double c);
// IRLS weight ψ(r)/r = (1 − r²/c²)² for |r| < c, else 0. REQUIRES: c > 0.
double TukeyWeight(double r, double c);

// Lorentzian: ρ(r) = log(1 + r²/(2σ²)), ψ(r) = 2r / (2σ² + r²), weight = 1 / (1 + r²/(2σ²))
// (normalised so the weight at r = 0 is 1). REQUIRES: sigma > 0.
double LorentzianWeight(double r, double sigma);

// The IRLS weight of `estimator` for residual r at robust scale `scale`. Tukey's cut-off is
// c = 4.685·scale (95 % efficiency under Gaussian noise); the Lorentzian uses σ = scale; least
// squares weighs every residual 1.
double RobustWeight(RobustEstimator estimator, double r, double scale);

// 1.4826 × median(|r_i − median(r)|): a consistent estimate of σ under Gaussian noise that
// ignores up to half the residuals being outliers. Reorders `residuals`. Empty input gives 0.
double MadScale(std::span<double> residuals);

// 1.4826 × median(|r_i|): the same estimate for the residuals of a fit, which the fit itself
// centres (their median is ~0), at the cost of one selection instead of MadScale's two.
// Reorders and overwrites `residuals` (with |r_i|). Empty input gives 0.
double ResidualScale(std::span<double> residuals);

inline constexpr double kTukeyEfficiencyConstant = 4.685;

}  // namespace asbuilt
