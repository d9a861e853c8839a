// Cost of the robust weight functions of seed 000 §4.1 per residual: Tukey's bi-weight (eq. 4.2)
// against the Lorentzian and plain least squares, in the same run.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "algorithms/robust_weights.hpp"

namespace {

std::vector<double> Residuals() {
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> r(1 << 16);
  for (double& value : r)
    value = noise(rng);
  return r;
}

void BM_Weight(benchmark::State& state, asbuilt::RobustEstimator estimator) {
  const std::vector<double> residuals = Residuals();
  for (auto _ : state) {
    double sum = 0;
    for (double r : residuals)
      sum += asbuilt::RobustWeight(estimator, r, 1.0);
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(residuals.size()));
}

BENCHMARK_CAPTURE(BM_Weight, tukey, asbuilt::RobustEstimator::kTukey);
BENCHMARK_CAPTURE(BM_Weight, lorentzian, asbuilt::RobustEstimator::kLorentzian);
BENCHMARK_CAPTURE(BM_Weight, least_squares, asbuilt::RobustEstimator::kLeastSquares);

}  // namespace

BENCHMARK_MAIN();
