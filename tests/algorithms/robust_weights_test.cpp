#include "algorithms/robust_weights.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace asbuilt {
namespace {

TEST(TukeyWeight, FollowsEquationFourTwo) {
  const double c = 2.0;
  EXPECT_DOUBLE_EQ(TukeyPsi(0.0, c), 0.0);
  EXPECT_DOUBLE_EQ(TukeyPsi(1.0, c), 1.0 * std::pow(1 - 0.25, 2));
  EXPECT_DOUBLE_EQ(TukeyPsi(-1.0, c), -TukeyPsi(1.0, c));
  EXPECT_DOUBLE_EQ(TukeyPsi(2.5, c), 0.0);  // beyond c the residual has no influence
  EXPECT_DOUBLE_EQ(TukeyWeight(0.0, c), 1.0);
  EXPECT_DOUBLE_EQ(TukeyWeight(2.0, c), 0.0);
}

TEST(LorentzianWeight, DecaysButNeverReachesZero) {
  EXPECT_DOUBLE_EQ(LorentzianWeight(0.0, 1.0), 1.0);
  EXPECT_NEAR(LorentzianWeight(std::sqrt(2.0), 1.0), 0.5, 1e-12);
  EXPECT_GT(LorentzianWeight(100.0, 1.0), 0.0);
}

TEST(RobustWeight, EstimatorsDifferOnOutliers) {
  EXPECT_DOUBLE_EQ(RobustWeight(RobustEstimator::kLeastSquares, 50.0, 1.0), 1.0);
  EXPECT_DOUBLE_EQ(RobustWeight(RobustEstimator::kTukey, 50.0, 1.0), 0.0);
  EXPECT_GT(RobustWeight(RobustEstimator::kTukey, 4.0, 1.0), 0.0);  // inside c = 4.685σ
  EXPECT_LT(RobustWeight(RobustEstimator::kLorentzian, 50.0, 1.0), 0.01);
}

TEST(MadScale, RecoversSigmaDespiteOutliers) {
  std::mt19937 rng(4);
  std::normal_distribution<double> noise(0.0, 0.003);
  std::vector<double> residuals;
  for (int i = 0; i < 20000; ++i)
    residuals.push_back(noise(rng));
  // 5 % gross outliers on both sides inflate the MAD by about 5 %; the plain standard deviation
  // would be ~0.2, seventy times too large.
  for (int i = 0; i < 1000; ++i)
    residuals.push_back((i % 2 ? 1.0 : -1.0) * (0.5 + i * 1e-3));
  EXPECT_NEAR(MadScale(residuals), 0.003, 0.0003);
}

// Centred residuals with 5 % outliers: the one-selection scale agrees with MadScale; residuals
// off centre by a whole σ show what it gives up (it then measures the offset too).
TEST(ResidualScale, MatchesMadScaleOnCentredResidualsDespiteOutliers) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.002);
  std::vector<double> residuals;
  for (int i = 0; i < 20000; ++i)
    residuals.push_back(noise(rng));
  for (int i = 0; i < 1000; ++i)
    residuals.push_back((i % 2 ? 1.0 : -1.0) * (0.5 + i * 1e-3));
  std::vector<double> copy = residuals;
  EXPECT_NEAR(ResidualScale(residuals), 0.002, 0.0002);
  EXPECT_NEAR(ResidualScale(residuals), MadScale(copy), 0.00005);
  std::vector<double> shifted;
  for (int i = 0; i < 20000; ++i)
    shifted.push_back(0.002 + noise(rng));
  EXPECT_GT(ResidualScale(shifted), 0.0025);
  EXPECT_EQ(ResidualScale(std::span<double>()), 0.0);
}

TEST(ParseRobustEstimator, KnowsTheThreeNames) {
  EXPECT_EQ(*ParseRobustEstimator("tukey"), RobustEstimator::kTukey);
  EXPECT_EQ(*ParseRobustEstimator("lorentz"), RobustEstimator::kLorentzian);
  EXPECT_EQ(*ParseRobustEstimator("ls"), RobustEstimator::kLeastSquares);
  EXPECT_FALSE(ParseRobustEstimator("huber").ok());
}

}  // namespace
}  // namespace asbuilt
