// A site pair's outcome as a worker of `register --site --cluster` hands it to rank 0
// (algorithms/registration/registered_pair_codec.hpp): back bit for bit, a failure with its code.
#include "algorithms/registration/registered_pair_codec.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>

namespace asbuilt {
namespace {

bool Same(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

TEST(RegisteredPairCodec, AnOutcomeComesBackBitForBitAndAFailureWithItsCode) {
  RegisteredPair pair;
  PairOutcome& o = pair.outcome;
  o.registration.target_from_source.rotation = {0.1 + 0.2, -0.0, 1e-300, 0, 1, 0, 0, 0, 1};
  o.registration.target_from_source.translation = {1.0 / 3.0, -2.5e-17, 42};
  o.registration.method = "icp";
  o.registration.iterations = 17;
  o.registration.converged = true;
  o.registration.residual_rms = std::numeric_limits<double>::quiet_NaN();
  o.registration.correspondences = 123456789012ull;
  o.registration.residuals = {0.001, std::numeric_limits<double>::infinity()};
  o.registration.overlap = 0.19;
  o.registration.information[35] = 7e12;
  o.registration.free_directions = {{1, 0, 0, 0, 0, 0}, {0, 0, 0, 0.6, 0.8, 1.0 / 3.0}};
  o.registration.warnings = {"low overlap: 19.0 %"};
  o.method = PairMethod::kAuto;
  o.stages = {"lines: 12 matched", "icp"};
  o.source_lines = 9;
  o.target_lines = 11;
  o.matches = {{1, 2}, {3, 4}};
  o.line_candidates.push_back({o.registration.target_from_source, 5, 2, {{7, 8}}});
  o.source_spheres = 4;
  o.target_spheres = 3;
  o.target_matches = {{0, 2}};
  o.seconds = 1.25;

  const auto back = DecodeRegisteredPair(EncodeRegisteredPair(pair));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  const PairOutcome& b = back->outcome;
  EXPECT_TRUE(back->status.ok());
  for (int i = 0; i < 9; ++i)
    EXPECT_TRUE(Same(b.registration.target_from_source.rotation[i],
                     o.registration.target_from_source.rotation[i]));
  for (int i = 0; i < 3; ++i)
    EXPECT_TRUE(Same(b.registration.target_from_source.translation[i],
                     o.registration.target_from_source.translation[i]));
  EXPECT_TRUE(std::isnan(b.registration.residual_rms));
  EXPECT_EQ(b.registration.residuals.size(), 2u);
  EXPECT_TRUE(Same(b.registration.residuals[1], o.registration.residuals[1]));
  EXPECT_TRUE(Same(b.registration.information[35], 7e12));
  // The directions ICP left free: the site's pose graph links the pair along the others only.
  ASSERT_EQ(b.registration.free_directions.size(), 2u);
  for (std::size_t d = 0; d < 2; ++d)
    for (int i = 0; i < 6; ++i)
      EXPECT_TRUE(Same(b.registration.free_directions[d][i],
                       o.registration.free_directions[d][i]));
  EXPECT_EQ(b.registration.method, "icp");
  EXPECT_EQ(b.registration.iterations, 17);
  EXPECT_TRUE(b.registration.converged);
  EXPECT_EQ(b.registration.correspondences, 123456789012ull);
  EXPECT_EQ(b.registration.warnings, o.registration.warnings);
  EXPECT_EQ(b.method, PairMethod::kAuto);
  EXPECT_EQ(b.stages, o.stages);
  EXPECT_EQ(b.source_lines, 9u);
  EXPECT_EQ(b.target_lines, 11u);
  ASSERT_EQ(b.matches.size(), 2u);
  EXPECT_EQ(b.matches[1].source, 3u);
  ASSERT_EQ(b.line_candidates.size(), 1u);
  EXPECT_EQ(b.line_candidates[0].support, 5u);
  EXPECT_EQ(b.line_candidates[0].matches[0].target, 8u);
  EXPECT_EQ(b.target_spheres, 3u);
  EXPECT_EQ(b.target_matches[0].target, 2u);
  EXPECT_TRUE(Same(b.seconds, 1.25));

  const auto failed =
      DecodeRegisteredPair(EncodeRegisteredPair({Status::NotFound("scan 2 has no normals"), {}}));
  ASSERT_TRUE(failed.ok());
  EXPECT_EQ(failed->status.code(), StatusCode::kNotFound);
  EXPECT_EQ(failed->status.message(), "scan 2 has no normals");
  for (const char* bad : {"", "{}", "{\"version\": 1, \"code\": 0, \"message\": \"\"}",
                          "{\"version\": 2, \"code\": 0}"})
    EXPECT_EQ(DecodeRegisteredPair(bad).status().code(), StatusCode::kCorruption) << bad;
}

}  // namespace
}  // namespace asbuilt
