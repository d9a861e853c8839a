#include "algorithms/robust_weights.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <string>

namespace asbuilt {

Result<RobustEstimator> ParseRobustEstimator(std::string_view name) {
  if (name == "tukey") return RobustEstimator::kTukey;
  if (name == "lorentz" || name == "lorentzian") return RobustEstimator::kLorentzian;
  if (name == "ls") return RobustEstimator::kLeastSquares;
  return Status::InvalidArgument("estimator '" + std::string(name) +
                                 "' is not one of tukey, lorentz, ls");
}

double TukeyWeight(double r, double c) {
  assert(c > 0);
  if (std::abs(r) >= c) return 0.0;
  const double u = 1.0 - (r * r) / (c * c);
  return u * u;
}

double TukeyPsi(double r, double c) {
  return r * TukeyWeight(r, c);
}

double LorentzianWeight(double r, double sigma) {
  assert(sigma > 0);
  return 1.0 / (1.0 + (r * r) / (2.0 * sigma * sigma));
}

double RobustWeight(RobustEstimator estimator, double r, double scale) {
  switch (estimator) {
    case RobustEstimator::kTukey:
      return TukeyWeight(r, kTukeyEfficiencyConstant * scale);
    case RobustEstimator::kLorentzian:
      return LorentzianWeight(r, scale);
    case RobustEstimator::kLeastSquares:
      return 1.0;
  }
  return 1.0;
}

double MadScale(std::span<double> residuals) {
  if (residuals.empty()) return 0.0;
  const auto middle = residuals.begin() + static_cast<std::ptrdiff_t>(residuals.size() / 2);
  std::nth_element(residuals.begin(), middle, residuals.end());
  const double median = *middle;
  for (double& r : residuals)
    r = std::abs(r - median);
  std::nth_element(residuals.begin(), middle, residuals.end());
  return 1.4826 * *middle;
}

double ResidualScale(std::span<double> residuals) {
  if (residuals.empty()) return 0.0;
  for (double& r : residuals)
    r = std::abs(r);
  const auto middle = residuals.begin() + static_cast<std::ptrdiff_t>(residuals.size() / 2);
  std::nth_element(residuals.begin(), middle, residuals.end());
  return 1.4826 * *middle;
}

}  // namespace asbuilt
