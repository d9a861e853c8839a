// The pose graph: a ring of stations with noisy links and one wrong link — the adjustment
// rejects the wrong link, reduces the worst loop error below the pairwise closure and the pose
// errors below those of chaining the links; without the robust loss and the rejection the wrong
// link bends the site; disconnected scans are reported; bad input is refused.
#include "algorithms/registration/pose_graph.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "algorithms/registration/registration_information.hpp"
#include "tests/algorithms/registration/ring_site.hpp"

namespace asbuilt {
namespace {

using testing::NoisyLink;
using testing::Perturbed;
using testing::RingPoses;

constexpr int kStations = 10;
constexpr double kSigmaDeg = 0.01, kSigmaM = 0.002;

struct Ring {
  std::vector<RigidTransform> truth;
  std::vector<PoseGraphNode> nodes;
  std::vector<PoseGraphLink> links;
  std::size_t wrong = 0;  // index of the wrong link
};

// Links i ← i+1 and i ← i+2 around the ring (so every link closes a triangle); the link
// 3 ← 5 is wrong by 8° and 0.6 m, as a registration to a false match would be.
Ring MakeRing(bool with_information = true) {
  Ring ring;
  ring.truth = RingPoses(kStations, 10);
  std::mt19937_64 rng(21);
  for (int i = 0; i < kStations; ++i)
    ring.nodes.push_back(
        {static_cast<std::uint32_t>(i), Perturbed(ring.truth[i], 20, 1.5, rng), i == 0});
  ring.nodes[0].world_from_scan = ring.truth[0];
  for (int step = 1; step <= 2; ++step)
    for (int i = 0; i < kStations; ++i) {
      const int j = (i + step) % kStations;
      ring.links.push_back(
          {static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j),
           NoisyLink(ring.truth[i], ring.truth[j], kSigmaDeg, kSigmaM, rng, with_information)});
    }
  ring.wrong = kStations + 3;  // 3 ← 5
  auto& bad = ring.links[ring.wrong].registration.target_from_source;
  auto turn = FromAxisAngle({0.3, 0.2, 1}, 8, {0.6, -0.2, 0.1});
  bad = Compose(bad, *turn);
  return ring;
}

struct Errors {
  double rotation_deg = 0, translation_m = 0;
};

Errors WorstError(const std::vector<RigidTransform>& truth,
                  const std::vector<RigidTransform>& poses) {
  Errors worst;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    worst.rotation_deg = std::max(worst.rotation_deg, RotationErrorDegrees(truth[i], poses[i]));
    worst.translation_m = std::max(worst.translation_m, TranslationError(truth[i], poses[i]));
  }
  return worst;
}

std::vector<RigidTransform> Poses(const PoseGraphResult& result) {
  std::vector<RigidTransform> poses;
  for (const auto& node : result.nodes)
    poses.push_back(node.world_from_scan);
  return poses;
}

// Dead reckoning: scan 0's pose, then the links i ← i+1 composed around the ring.
std::vector<RigidTransform> Chained(const Ring& ring) {
  std::vector<RigidTransform> poses{ring.truth[0]};
  for (int i = 0; i + 1 < kStations; ++i)
    poses.push_back(Compose(poses.back(), ring.links[i].registration.target_from_source));
  return poses;
}

TEST(PoseGraph, RejectsTheWrongLinkAndBeatsThePairwiseLoopAndPoseErrors) {
  const Ring ring = MakeRing();
  const auto result = AdjustPoseGraph(ring.nodes, ring.links);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_TRUE(result->converged) << result->solver_summary;
  EXPECT_TRUE(result->disconnected.empty());
  for (std::size_t l = 0; l < ring.links.size(); ++l)
    EXPECT_EQ(result->links[l].rejected, l == ring.wrong) << l << ": " << result->links[l].note;
  EXPECT_NE(result->links[ring.wrong].note.find("rejected"), std::string::npos);
  EXPECT_GT(result->links[ring.wrong].rotation_deg_after, 5);

  // 20 links, 10 nodes: 11 independent cycles.
  ASSERT_EQ(result->cycles.size(), ring.links.size() - kStations + 1);
  double pairwise_deg = 0, pairwise_mm = 0, adjusted_deg = 0, adjusted_mm = 0;
  for (const auto& c : result->cycles) {
    if (c.has_rejected_link) continue;
    pairwise_deg = std::max(pairwise_deg, c.closure_rotation_deg);
    pairwise_mm = std::max(pairwise_mm, c.closure_translation_mm);
    adjusted_deg = std::max(adjusted_deg, c.worst_rotation_deg_after);
    adjusted_mm = std::max(adjusted_mm, c.worst_translation_mm_after);
  }
  EXPECT_LT(adjusted_deg, pairwise_deg);
  EXPECT_LT(adjusted_mm, pairwise_mm);
  std::printf("worst loop error: pairwise %.4f deg %.2f mm, adjusted %.4f deg %.2f mm\n",
              pairwise_deg, pairwise_mm, adjusted_deg, adjusted_mm);

  const Errors adjusted = WorstError(ring.truth, Poses(*result));
  const Errors chained = WorstError(ring.truth, Chained(ring));
  std::printf("worst pose error: chained %.4f deg %.2f mm, adjusted %.4f deg %.2f mm\n",
              chained.rotation_deg, 1e3 * chained.translation_m, adjusted.rotation_deg,
              1e3 * adjusted.translation_m);
  EXPECT_LT(adjusted.rotation_deg, chained.rotation_deg);
  EXPECT_LT(adjusted.translation_m, chained.translation_m);
  EXPECT_LT(adjusted.rotation_deg, 0.02);
  EXPECT_LT(adjusted.translation_m, 0.005);
}

TEST(PoseGraph, WithoutTheRobustLossAndRejectionTheWrongLinkBendsTheSite) {
  const Ring ring = MakeRing();
  PoseGraphOptions plain;
  plain.loss = RobustLoss::kNone;
  plain.reject_chi2 = std::numeric_limits<double>::infinity();
  const auto result = AdjustPoseGraph(ring.nodes, ring.links, plain);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  const Errors bent = WorstError(ring.truth, Poses(*result));
  EXPECT_GT(bent.translation_m, 0.02);
  EXPECT_GT(bent.rotation_deg, 0.2);
}

TEST(PoseGraph, LinksWithoutInformationAreIdentityWeightedAndStartFromTheGivenPoses) {
  const Ring ring = MakeRing(false);
  PoseGraphOptions options;
  options.unweighted_sigma_rad = kSigmaDeg * 3.14159265 / 180;
  options.unweighted_sigma_m = kSigmaM;
  const auto result = AdjustPoseGraph(ring.nodes, ring.links, options);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_TRUE(result->links[ring.wrong].rejected);
  const Errors adjusted = WorstError(ring.truth, Poses(*result));
  EXPECT_LT(adjusted.rotation_deg, 0.02);
  EXPECT_LT(adjusted.translation_m, 0.005);
  // The perturbed poses (20°, 1.5 m) are before: every link's discrepancy there is large.
  EXPECT_GT(result->links[0].rotation_deg_before, 1);
}

TEST(PoseGraph, ReportsDisconnectedScansAndLeavesThemAsGiven) {
  Ring ring = MakeRing();
  ring.nodes.push_back({77, ring.truth[4], false});
  ring.nodes.push_back({78, ring.truth[5], false});
  PairRegistration island;
  island.converged = true;
  ring.links.push_back({77, 78, island});
  const auto result = AdjustPoseGraph(ring.nodes, ring.links);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->disconnected, (std::vector<std::uint32_t>{77, 78}));
  EXPECT_TRUE(result->converged) << result->solver_summary;
  EXPECT_FALSE(result->links.back().rejected);
  EXPECT_EQ(result->nodes[kStations].world_from_scan.translation, ring.truth[4].translation);
  EXPECT_NE(result->links.back().note.find("not connected"), std::string::npos);
}

TEST(PoseGraph, ABridgeIsFlaggedNotRejected) {
  // Two scans, one link: nothing can check it, however far it is from the given poses.
  std::vector<PoseGraphNode> nodes{{0, {}, true}, {1, {}, false}};
  PairRegistration only;
  only.converged = true;
  only.target_from_source.translation = {5, 0, 0};
  PoseGraphOptions from_given;
  from_given.start_from_given = true;
  from_given.loss = RobustLoss::kNone;
  const auto result = AdjustPoseGraph(nodes, {{0, 1, only}}, from_given);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_FALSE(result->links[0].rejected);
  EXPECT_TRUE(result->links[0].unchecked);
  EXPECT_NEAR(result->nodes[1].world_from_scan.translation[0], 5, 1e-6);
  EXPECT_GT(result->links[0].translation_mm_before, 4999);
  EXPECT_LT(result->links[0].translation_mm_after, 1e-3);
}

// A site of hundreds of scans: 200 stations on a ring of 100 m, links to the next three (600),
// five of them wrong — exactly those five rejected, in well under a second. The error left is
// the links' noise carried 300 m around the ring.
TEST(PoseGraph, TwoHundredStationsWithFiveWrongLinks) {
  constexpr int kMany = 200;
  const auto truth = RingPoses(kMany, 100);
  std::mt19937_64 rng(7);
  std::vector<PoseGraphNode> nodes;
  for (int i = 0; i < kMany; ++i)
    nodes.push_back({static_cast<std::uint32_t>(i), truth[i], i == 0});
  std::vector<PoseGraphLink> links;
  for (int step = 1; step <= 3; ++step)
    for (int i = 0; i < kMany; ++i) {
      const int j = (i + step) % kMany;
      links.push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j),
                       NoisyLink(truth[i], truth[j], kSigmaDeg, kSigmaM, rng)});
    }
  const std::vector<std::size_t> wrong{7, 250, 333, 480, 555};
  for (const std::size_t l : wrong)
    links[l].registration.target_from_source = Compose(links[l].registration.target_from_source,
                                                       *FromAxisAngle({0, 0, 1}, 5, {0.4, 0, 0}));
  const auto start = std::chrono::steady_clock::now();
  const auto result = AdjustPoseGraph(nodes, links);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  for (std::size_t l = 0; l < links.size(); ++l)
    EXPECT_EQ(result->links[l].rejected, std::find(wrong.begin(), wrong.end(), l) != wrong.end())
        << l << ": " << result->links[l].note << " chi2 " << result->links[l].chi2_after;
  const Errors adjusted = WorstError(truth, Poses(*result));
  std::printf(
      "200 scans, 600 links: %.2f s, %d solves, %d iterations; worst error %.4f deg "
      "%.2f mm\n",
      seconds, result->solves, result->iterations, adjusted.rotation_deg,
      1e3 * adjusted.translation_m);
  EXPECT_LT(adjusted.rotation_deg, 0.05);
  EXPECT_LT(adjusted.translation_m, 0.05);
  EXPECT_LT(seconds, 20);
}

TEST(PoseGraph, RefusesLinksToUnknownScansAndDuplicateScans) {
  std::vector<PoseGraphNode> nodes{{0, {}, true}, {1, {}, false}};
  PairRegistration link;
  EXPECT_EQ(AdjustPoseGraph(nodes, {{0, 9, link}}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(AdjustPoseGraph(nodes, {{1, 1, link}}).status().code(), StatusCode::kInvalidArgument);
  nodes.push_back({1, {}, false});
  const auto twice = AdjustPoseGraph(nodes, {});
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.status().message().find("listed twice"), std::string::npos);
}

TEST(PoseGraph, InformationOnTheTargetSideIsCarriedOverToTheSourceSide) {
  // Z and a small correction δ_L on the target side: Z' = Exp(δ_L)·Z; the source-side correction
  // is δ_R = log(Z⁻¹·Z'). Both informations must give the same cost to first order.
  const RigidTransform z = *FromAxisAngle({0.3, -1, 0.5}, 40, {4, -7, 2});
  std::array<double, 36> target_side{};
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0, 1);
  std::array<double, 36> m;
  for (double& v : m)
    v = normal(rng);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      for (int k = 0; k < 6; ++k)
        target_side[6 * i + j] += m[6 * k + i] * m[6 * k + j];
    }
  const auto source_side = SourceSideInformation(target_side, z);
  const auto back = TargetSideInformation(source_side, z);
  for (int i = 0; i < 36; ++i)
    EXPECT_NEAR(back[i], target_side[i], 1e-9 * (1 + std::abs(target_side[i])));

  const std::array<double, 6> delta_l{2e-6, -1e-6, 3e-6, 1e-6, 4e-6, -2e-6};
  const double angle =
      std::sqrt(delta_l[0] * delta_l[0] + delta_l[1] * delta_l[1] + delta_l[2] * delta_l[2]) * 180 /
      std::numbers::pi;
  const RigidTransform correction = *FromAxisAngle({delta_l[0], delta_l[1], delta_l[2]}, angle,
                                                   {delta_l[3], delta_l[4], delta_l[5]});
  const RigidTransform relative = Compose(Inverse(z), Compose(correction, z));
  const auto q = ToQuaternion(relative);
  std::array<double, 6> delta_r{2 * q[1],
                                2 * q[2],
                                2 * q[3],
                                relative.translation[0],
                                relative.translation[1],
                                relative.translation[2]};
  auto cost = [](const std::array<double, 36>& omega, const std::array<double, 6>& d) {
    double sum = 0;
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j)
        sum += d[i] * omega[6 * i + j] * d[j];
    return sum;
  };
  const double expected = cost(target_side, delta_l);
  EXPECT_NEAR(cost(source_side, delta_r), expected, 1e-4 * expected);
}

// Stations in a row along x, level, links i ← i+1 and i ← i+2 as ICP gives them where only the
// ground and faces across the row are shared: free along x (no information there, the link's x
// arbitrary — a metre off), exact in the other five directions. `full` links fix x too.
std::vector<PoseGraphLink> RowLinks(const std::vector<RigidTransform>& truth,
                                    const std::vector<std::pair<int, int>>& full,
                                    std::mt19937_64& rng) {
  std::vector<PoseGraphLink> links;
  std::uniform_real_distribution<double> metre(-1, 1);
  for (int step = 1; step <= 2; ++step)
    for (int i = 0; i + step < static_cast<int>(truth.size()); ++i) {
      PairRegistration r = NoisyLink(truth[i], truth[i + step], 0.001, 0.0002, rng, true);
      if (std::find(full.begin(), full.end(), std::make_pair(i, i + step)) == full.end()) {
        r.target_from_source.translation[0] += metre(rng);
        for (int k = 0; k < 6; ++k)
          r.information[6 * 3 + k] = r.information[6 * k + 3] = 0;
        r.free_directions = {{0, 0, 0, 1, 0, 0}};
      }
      links.push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(i + step), r});
    }
  return links;
}

TEST(PoseGraph, ARowWhoseEveryLinkIsFreeAlongItLeavesTheRowUndetermined) {
  std::vector<RigidTransform> truth;
  for (int i = 0; i < 5; ++i)
    truth.push_back(*FromAxisAngle({0, 0, 1}, 0, {3.5 * i, 0, 1.6}));
  std::mt19937_64 rng(5);
  std::vector<PoseGraphNode> nodes;
  for (int i = 0; i < 5; ++i)
    nodes.push_back({static_cast<std::uint32_t>(i),
                     i == 0 ? truth[0] : Perturbed(truth[i], 5, 1, rng), i == 0});
  const auto row = AdjustPoseGraph(nodes, RowLinks(truth, {}, rng));
  ASSERT_TRUE(row.ok()) << row.status().ToString();
  ASSERT_EQ(row->undetermined.size(), 1u);
  const PoseGraphFreeMode& mode = row->undetermined[0];
  EXPECT_EQ(mode.scans, (std::vector<std::uint32_t>{1, 2, 3, 4}));
  EXPECT_FALSE(mode.turn);
  EXPECT_GT(mode.direction[0], 0.99);
  EXPECT_EQ(mode.dimensions, 4);  // each scan free along x on its own
  // The directions the links do fix are adjusted: rotation, y and z.
  for (int i = 1; i < 5; ++i) {
    const RigidTransform& pose = row->nodes[i].world_from_scan;
    EXPECT_LT(RotationErrorDegrees(pose, truth[i]), 0.01) << i;
    EXPECT_LT(std::abs(pose.translation[1] - truth[i].translation[1]), 0.002) << i;
    EXPECT_LT(std::abs(pose.translation[2] - truth[i].translation[2]), 0.002) << i;
  }
  // Links that see what fixes x (0 ← 1 and every second neighbour) determine the row, and the
  // free links still serve for the rest.
  const auto fixed_row =
      AdjustPoseGraph(nodes, RowLinks(truth, {{0, 1}, {0, 2}, {1, 3}, {2, 4}}, rng));
  ASSERT_TRUE(fixed_row.ok()) << fixed_row.status().ToString();
  EXPECT_TRUE(fixed_row->undetermined.empty());
  for (int i = 1; i < 5; ++i)
    EXPECT_LT(TranslationError(fixed_row->nodes[i].world_from_scan, truth[i]), 0.002) << i;
  for (const PoseGraphLinkReport& l : fixed_row->links)
    EXPECT_FALSE(l.rejected) << l.target << " <- " << l.source << ": " << l.note;
}

}  // namespace
}  // namespace asbuilt
