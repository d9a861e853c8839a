// The site pipeline: pairs chosen by overlapping world boxes, a pair function passed in (here
// the truth plus noise, or one that fails), the pose graph, and the result as one pose version —
// over synthetic stations (with poses or none), and end to end over simulated 8-station halls,
// pipe racks and monuments in an archive whose poses were perturbed through the pose history
// (restored to < 0.02°, < 2 mm; undo gives the perturbed poses back exactly).
#include "algorithms/registration/site_registration.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "algorithms/registration/site_report.hpp"
#include "storage/archive_meta.hpp"
#include "storage/pose_history.hpp"
#include "tests/algorithms/registration/ring_site.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::NoisyLink;
using testing::Perturbed;
using testing::RunCommand;
using testing::TempDir;

// Pairs registered from the truth: the link truth_t⁻¹ ∘ truth_s with noise of (σ°, σ m).
PairRegistrar TruthRegistrar(const std::map<std::uint32_t, RigidTransform>& truth, double sigma_deg,
                             double sigma_m, std::uint64_t seed) {
  auto rng = std::make_shared<std::mt19937_64>(seed);
  return [truth, sigma_deg, sigma_m, rng](const SiteScan& target, const SiteScan& source,
                                          const RigidTransform&) -> Result<PairRegistration> {
    return NoisyLink(truth.at(target.scan), truth.at(source.scan), sigma_deg, sigma_m, *rng);
  };
}

std::vector<SiteScan> RingScans(const std::vector<RigidTransform>& truth, double half_size) {
  std::mt19937_64 rng(5);
  std::vector<SiteScan> scans;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    SiteScan s;
    s.scan = static_cast<std::uint32_t>(10 + i);
    s.world_from_scan = i == 0 ? truth[i] : Perturbed(truth[i], 3, 0.3, rng);
    s.has_box = true;
    s.bbox_scanner = {-half_size, -half_size, -2, half_size, half_size, 2};
    scans.push_back(s);
  }
  scans[0].fixed = true;
  return scans;
}

TEST(SiteRegistration, RegistersOverlappingPairsAndReportsTheOnesThatFail) {
  const auto truth = testing::RingPoses(8, 10);
  const auto scans = RingScans(truth, 7);
  std::map<std::uint32_t, RigidTransform> by_id;
  for (std::size_t i = 0; i < truth.size(); ++i)
    by_id[scans[i].scan] = truth[i];
  const PairRegistrar good = TruthRegistrar(by_id, 0.005, 0.001, 3);
  // 12 ← 13 fails outright, 14 ← 15 does not converge.
  const PairRegistrar some_fail = [&](const SiteScan& t, const SiteScan& s,
                                      const RigidTransform& initial) -> Result<PairRegistration> {
    if (t.scan == 12 && s.scan == 13) return Status::InvalidArgument("too few planes");
    auto r = good(t, s, initial);
    if (r.ok() && t.scan == 14 && s.scan == 15) r->converged = false;
    return r;
  };
  const auto result = RegisterSite(scans, some_fail);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  // Neighbours overlap, opposite stations (20 m apart) do not.
  EXPECT_LT(result->pairs.size(), 28u);
  bool opposite_tried = false;
  for (const auto& p : result->pairs)
    opposite_tried = opposite_tried || (p.target == 10 && p.source == 14);
  EXPECT_FALSE(opposite_tried);
  int failed = 0;
  for (const auto& p : result->pairs) {
    if (p.linked) continue;
    ++failed;
    EXPECT_EQ(p.reason, p.target == 12 ? "too few planes" : "did not converge");
  }
  EXPECT_EQ(failed, 2);
  EXPECT_EQ(result->link_pairs.size(), result->pairs.size() - 2);
  EXPECT_TRUE(result->graph.disconnected.empty());
  // The edit moves every scan but the fixed one, onto the truth.
  ASSERT_EQ(result->edit.poses.size(), 7u);
  for (const auto& [scan, pose] : result->edit.poses) {
    const auto rigid = FromPose(pose);
    ASSERT_TRUE(rigid.ok());
    EXPECT_LT(RotationErrorDegrees(*rigid, by_id.at(scan)), 0.02) << scan;
    EXPECT_LT(TranslationError(*rigid, by_id.at(scan)), 0.002) << scan;
  }
  EXPECT_NE(result->edit.description.find("register site: 8 scans"), std::string::npos);

  // The JSON report says the same.
  const nlohmann::json report = SiteReportJson(*result);
  EXPECT_EQ(report["pairs"].size(), result->pairs.size());
  EXPECT_EQ(report["links"].size(), result->link_pairs.size());
  EXPECT_EQ(report["cycles"].size(), result->graph.cycles.size());
  EXPECT_EQ(report["poses"].size(), 7u);
  EXPECT_TRUE(report["solver"]["converged"].get<bool>());
  int unlinked = 0;
  for (const auto& p : report["pairs"])
    unlinked += p["linked"].get<bool>() ? 0 : 1;
  EXPECT_EQ(unlinked, 2);
  for (const auto& l : report["links"])
    EXPECT_LT(l["after"]["translation_mm"].get<double>(),
              l["before"]["translation_mm"].get<double>() + 1e-9);
}

// Seed 001's refinement after the coarse step: a link 5 cm and 0.3° off (an ICP local minimum
// from its pairwise start) is rejected by the first solve; registered again from the adjusted
// poses — here a registrar that, like ICP, reaches the truth only from within 5 mm of it — it
// agrees and is linked; one that comes back as wrong is rejected again.
TEST(SiteRegistration, ARejectedLinkRegisteredAgainFromTheAdjustedPosesIsRelinked) {
  const auto truth = testing::RingPoses(8, 10);
  const auto scans = RingScans(truth, 7);
  std::map<std::uint32_t, RigidTransform> by_id;
  for (std::size_t i = 0; i < truth.size(); ++i)
    by_id[scans[i].scan] = truth[i];
  const PairRegistrar good = TruthRegistrar(by_id, 0.005, 0.001, 3);
  const RigidTransform off = FromAxisAngle({0.2, 1, 0.3}, 0.3, {0.05, 0, 0}).value();
  const PairRegistrar one_wrong = [&](const SiteScan& t, const SiteScan& s,
                                      const RigidTransform& initial) -> Result<PairRegistration> {
    auto r = good(t, s, initial);
    if (r.ok() && t.scan == 11 && s.scan == 12)
      r->target_from_source = Compose(off, r->target_from_source);
    return r;
  };
  int asked = 0;
  const PairRegistrar like_icp = [&](const SiteScan& t, const SiteScan& s,
                                     const RigidTransform& adjusted) -> Result<PairRegistration> {
    ++asked;
    const RigidTransform relative = Compose(Inverse(by_id.at(t.scan)), by_id.at(s.scan));
    auto r = good(t, s, adjusted);
    if (TranslationError(adjusted, relative) > 0.005) r->target_from_source = adjusted;
    return r;
  };
  const auto link_of = [](const SiteResult& r, std::uint32_t t, std::uint32_t s) {
    for (const PoseGraphLinkReport& l : r.graph.links)
      if (l.target == t && l.source == s) return l;
    ADD_FAILURE() << "no link " << t << " <- " << s;
    return PoseGraphLinkReport{};
  };
  const auto once = RegisterSite(scans, one_wrong);
  ASSERT_TRUE(once.ok()) << once.status().ToString();
  EXPECT_TRUE(link_of(*once, 11, 12).rejected);

  const auto twice = RegisterSite(scans, one_wrong, {}, like_icp);
  ASSERT_TRUE(twice.ok()) << twice.status().ToString();
  EXPECT_EQ(asked, 1);  // the one rejected link; the others are neither rejected nor free
  EXPECT_FALSE(link_of(*twice, 11, 12).rejected) << link_of(*twice, 11, 12).note;
  const auto pair = std::find_if(twice->pairs.begin(), twice->pairs.end(),
                                 [](const auto& p) { return p.target == 11 && p.source == 12; });
  ASSERT_NE(pair, twice->pairs.end());
  EXPECT_TRUE(pair->reregistered);
  for (const auto& [scan, pose] : twice->edit.poses) {
    EXPECT_LT(RotationErrorDegrees(FromPose(pose).value(), by_id.at(scan)), 0.02) << scan;
    EXPECT_LT(TranslationError(FromPose(pose).value(), by_id.at(scan)), 0.002) << scan;
  }

  // Registered again as wrong as before: the graph rejects it again.
  const auto still = RegisterSite(scans, one_wrong, {}, one_wrong);
  ASSERT_TRUE(still.ok()) << still.status().ToString();
  EXPECT_TRUE(link_of(*still, 11, 12).rejected);
}

TEST(SiteRegistration, AScanNoPairReachesIsReportedAndKeepsItsPose) {
  const auto truth = testing::RingPoses(6, 10);
  auto scans = RingScans(truth, 7);
  scans[3].world_from_scan.translation = {500, 0, 0};  // far from every other box
  std::map<std::uint32_t, RigidTransform> by_id;
  for (std::size_t i = 0; i < truth.size(); ++i)
    by_id[scans[i].scan] = truth[i];
  const auto result = RegisterSite(scans, TruthRegistrar(by_id, 0.005, 0.001, 4));
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->graph.disconnected, std::vector<std::uint32_t>{13});
  for (const auto& [scan, pose] : result->edit.poses)
    EXPECT_NE(scan, 13u);
  // With every pair tried, it is linked again.
  SiteOptions all;
  all.pairs = SitePairs::kAll;
  const auto everything = RegisterSite(scans, TruthRegistrar(by_id, 0.005, 0.001, 4), all);
  ASSERT_TRUE(everything.ok());
  EXPECT_EQ(everything->pairs.size(), 15u);
  EXPECT_TRUE(everything->graph.disconnected.empty());
}

TEST(SiteRegistration, WhenEveryPairFailsEveryFreeScanIsDisconnectedAndNothingIsEdited) {
  const auto scans = RingScans(testing::RingPoses(4, 10), 7);
  const PairRegistrar failing = [](const SiteScan&, const SiteScan&,
                                   const RigidTransform&) -> Result<PairRegistration> {
    return Status::InvalidArgument("no overlap found");
  };
  const auto result = RegisterSite(scans, failing);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_FALSE(result->pairs.empty());
  for (const auto& p : result->pairs) {
    EXPECT_FALSE(p.linked);
    EXPECT_EQ(p.reason, "no overlap found");
  }
  EXPECT_EQ(result->graph.disconnected, (std::vector<std::uint32_t>{11, 12, 13}));
  EXPECT_EQ(result->graph.solves, 0);
  EXPECT_TRUE(result->edit.poses.empty());
}

TEST(SiteRegistration, APairsRegistrationIsOnePoseEditOfTheSource) {
  const auto truth = testing::RingPoses(2, 5);
  std::mt19937_64 rng(1);
  PairRegistration r = NoisyLink(truth[0], truth[1], 0, 0, rng, false);
  r.method = "icp";
  r.residual_rms = 0.0012;
  const PoseEdit edit = PairPoseEdit(1, truth[0], 3, r);
  EXPECT_EQ(edit.description, "register scan 3 to scan 1 (icp, rms 1.2 mm)");
  ASSERT_EQ(edit.poses.size(), 1u);
  EXPECT_EQ(edit.poses[0].first, 3u);
  const auto pose = FromPose(edit.poses[0].second);
  ASSERT_TRUE(pose.ok());
  EXPECT_LT(TranslationError(*pose, truth[1]), 1e-9);
  EXPECT_LT(RotationErrorDegrees(*pose, truth[1]), 1e-6);
}

TEST(SiteRegistration, ScansWithNoPoseArePairedWithEveryScanAndPlacedByTheLinks) {
  const auto truth = testing::RingPoses(6, 10);
  auto scans = RingScans(truth, 7);
  std::map<std::uint32_t, RigidTransform> by_id;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    by_id[scans[i].scan] = truth[i];
    if (i > 0) {
      scans[i].has_pose = false;
      scans[i].world_from_scan = {};
    }
  }
  const auto result = RegisterSite(scans, TruthRegistrar(by_id, 0.005, 0.001, 6));
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->pairs.size(), 15u);  // nothing rules a pair out without poses
  ASSERT_EQ(result->edit.poses.size(), 5u);
  for (const auto& [scan, pose] : result->edit.poses) {
    const auto rigid = FromPose(pose);
    ASSERT_TRUE(rigid.ok());
    EXPECT_LT(RotationErrorDegrees(*rigid, by_id.at(scan)), 0.02) << scan;
    EXPECT_LT(TranslationError(*rigid, by_id.at(scan)), 0.002) << scan;
  }
}

// A scan that hangs on one link found by a search over all poses (lines), which no loop checks,
// keeps its pose: in a symmetric scene that link may be the symmetric pose (the hall's stations
// 0 and 7 without poses came back a half turn apart, unflagged). A link ICP refined from the
// given poses, or a loop through the scan, places it.
TEST(SiteRegistration, AScanHangingOnAnUncheckedLinkFoundWithoutThePosesGetsNoPose) {
  const auto truth = testing::RingPoses(4, 10);
  auto scans = RingScans(truth, 7);
  std::map<std::uint32_t, RigidTransform> by_id;
  for (std::size_t i = 0; i < truth.size(); ++i)
    by_id[scans[i].scan] = truth[i];
  const PairRegistrar good = TruthRegistrar(by_id, 0.005, 0.001, 7);
  // A chain 10 - 11 - 12 and 10 - 13: 13 hangs on its one link.
  const auto chain = [&](bool lines_to_13, bool loop_13) -> PairRegistrar {
    return [=](const SiteScan& t, const SiteScan& s,
               const RigidTransform& initial) -> Result<PairRegistration> {
      const std::set<std::uint32_t> pair{t.scan, s.scan};
      const bool kept = pair == std::set<std::uint32_t>{10, 11} ||
                        pair == std::set<std::uint32_t>{11, 12} ||
                        pair == std::set<std::uint32_t>{10, 13} ||
                        (loop_13 && pair == std::set<std::uint32_t>{12, 13});
      if (!kept) return Status::BadInput("no overlap");
      auto r = good(t, s, initial);
      if (r.ok()) r->method = pair.contains(13) && lines_to_13 ? "lines+icp" : "icp";
      return r;
    };
  };
  SiteOptions all;
  all.pairs = SitePairs::kAll;
  const auto hanging = RegisterSite(scans, chain(true, false), all);
  ASSERT_TRUE(hanging.ok()) << hanging.status().ToString();
  EXPECT_EQ(hanging->unconfirmed, std::vector<std::uint32_t>{13});
  std::set<std::uint32_t> written;
  for (const auto& [scan, pose] : hanging->edit.poses)
    written.insert(scan);
  EXPECT_EQ(written, (std::set<std::uint32_t>{11, 12}));
  // Refined by ICP from the given poses: placed.
  const auto refined = RegisterSite(scans, chain(false, false), all);
  ASSERT_TRUE(refined.ok());
  EXPECT_TRUE(refined->unconfirmed.empty());
  EXPECT_EQ(refined->edit.poses.size(), 3u);
  // Closed by a loop 10 - 11 - 12 - 13: placed.
  const auto looped = RegisterSite(scans, chain(true, true), all);
  ASSERT_TRUE(looped.ok());
  EXPECT_TRUE(looped->unconfirmed.empty());
  EXPECT_EQ(looped->edit.poses.size(), 3u);
}

TEST(SiteRegistration, RefusesASiteOfOneScan) {
  const auto result = RegisterSite({SiteScan{}}, {});
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
}

std::vector<ScanInfo> Scans(const std::string& archive) {
  auto store = OpenArchive(archive, {.read_only = true});
  EXPECT_TRUE(store.ok()) << store.status().ToString();
  if (!store.ok()) return {};
  auto scans = ReadScans(**store);
  EXPECT_TRUE(scans.ok());
  return scans.ok() ? *scans : std::vector<ScanInfo>{};
}

// A scan whose every link leaves its x free (a row's degenerate pairs) is adjusted in the other
// directions but gets no pose: the site's edit leaves it out, the graph names it. A scan with one
// link that fixes x as well is written.
TEST(SiteRegistration, AScanNoLinkFixesAlongADirectionGetsNoPose) {
  std::vector<RigidTransform> truth;
  for (int i = 0; i < 4; ++i)
    truth.push_back(*FromAxisAngle({0, 0, 1}, 0, {3.5 * i, 0, 1.6}));
  auto scans = RingScans(truth, 20);
  std::map<std::uint32_t, RigidTransform> by_id;
  for (std::size_t i = 0; i < truth.size(); ++i)
    by_id[scans[i].scan] = truth[i];
  const PairRegistrar good = TruthRegistrar(by_id, 0.001, 0.0002, 9);
  // Links to scan 13 are free along x, 0.7 m off along it; the others fix everything.
  const PairRegistrar row = [&](const SiteScan& t, const SiteScan& s,
                                const RigidTransform& initial) -> Result<PairRegistration> {
    auto r = good(t, s, initial);
    if (r.ok() && (t.scan == 13 || s.scan == 13)) {
      r->target_from_source.translation[0] += 0.7;
      for (int k = 0; k < 6; ++k)
        r->information[6 * 3 + k] = r->information[6 * k + 3] = 0;
      r->free_directions = {{0, 0, 0, 1, 0, 0}};
    }
    return r;
  };
  const auto result = RegisterSite(scans, row);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  ASSERT_EQ(result->graph.undetermined.size(), 1u);
  EXPECT_EQ(result->graph.undetermined[0].scans, std::vector<std::uint32_t>{13});
  std::vector<std::uint32_t> written;
  for (const auto& [scan, pose] : result->edit.poses) {
    written.push_back(scan);
    const auto rigid = FromPose(pose);
    ASSERT_TRUE(rigid.ok());
    EXPECT_LT(TranslationError(*rigid, by_id.at(scan)), 0.002) << scan;
  }
  EXPECT_EQ(written, (std::vector<std::uint32_t>{11, 12}));
}

class SiteRegistrationScene : public ::testing::TestWithParam<const char*> {};

TEST_P(SiteRegistrationScene, RestoresPerturbedPosesThroughThePoseHistory) {
  TempDir dir;
  const std::string cli = ASBUILT_CLI, archive = dir.Sub("a");
  const auto simulated = RunCommand({cli, "simulate", "--scene", GetParam(), "--stations", "8",
                                     "--grid", "360x180", "-o", dir.Sub("h.ptx"), "--quiet"});
  ASSERT_EQ(simulated.exit_code, 0) << simulated.err;
  const auto ingested = RunCommand({cli, "ingest", archive, dir.Sub("h.ptx"), "--quiet"});
  ASSERT_EQ(ingested.exit_code, 0) << ingested.err;

  // The poses ingest wrote are the simulator's truth (the PTX headers).
  const std::vector<ScanInfo> ingested_scans = Scans(archive);
  ASSERT_EQ(ingested_scans.size(), 8u);
  std::map<std::uint32_t, RigidTransform> truth;
  for (const ScanInfo& s : ingested_scans)
    truth[s.id] = *FromPose(s.pose);

  // Perturb scans 1..7 by up to 30° and 2 m, as one version of the pose history.
  auto store = OpenArchive(archive, {});
  ASSERT_TRUE(store.ok());
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> fraction(0.3, 1.0);
  PoseEdit perturb{"perturb", {}};
  for (const ScanInfo& s : ingested_scans)
    if (s.id != ingested_scans[0].id)
      perturb.poses.emplace_back(
          s.id, ToPose(Perturbed(truth[s.id], 30 * fraction(rng), 2 * fraction(rng), rng)));
  ASSERT_TRUE(ApplyPoseEdit(**store, perturb).ok());
  const std::vector<ScanInfo> perturbed = Scans(archive);

  // The site pipeline over the archive's scans, scan 0 held, links from the truth.
  const auto site = SiteScansOf(perturbed, {ingested_scans[0].id});
  SiteOptions options;
  options.pairs = SitePairs::kOverlappingBoxes;
  const auto result = RegisterSite(site, TruthRegistrar(truth, 0.002, 0.0003, 9), options);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_TRUE(result->graph.disconnected.empty());
  EXPECT_FALSE(result->graph.cycles.empty());
  for (const auto& l : result->graph.links)
    EXPECT_FALSE(l.rejected) << l.target << " <- " << l.source << ": " << l.note;
  auto version = ApplyPoseEdit(**store, result->edit);
  ASSERT_TRUE(version.ok()) << version.status().ToString();
  EXPECT_EQ(version->id, 2u);
  EXPECT_EQ(version->changes.size(), 7u);

  double worst_deg = 0, worst_mm = 0;
  for (const ScanInfo& s : Scans(archive)) {
    const auto pose = FromPose(s.pose);
    ASSERT_TRUE(pose.ok());
    worst_deg = std::max(worst_deg, RotationErrorDegrees(*pose, truth[s.id]));
    worst_mm = std::max(worst_mm, 1e3 * TranslationError(*pose, truth[s.id]));
    // The world box follows the pose: it holds the moved scanner box.
    EXPECT_EQ(s.stats.bbox_world, WorldBoxOf(s.stats.bbox_scanner, s.pose));
  }
  std::printf("%s, 8 stations: %zu pairs, worst error after %.5f deg %.3f mm\n", GetParam(),
              result->pairs.size(), worst_deg, worst_mm);
  EXPECT_LT(worst_deg, 0.02);
  EXPECT_LT(worst_mm, 2);

  // Undo: the perturbed poses exactly; undo again: the poses ingest wrote, and its boxes.
  ASSERT_TRUE(UndoPoseEdit(**store).ok());
  const std::vector<ScanInfo> undone = Scans(archive);
  for (std::size_t i = 0; i < undone.size(); ++i) {
    EXPECT_EQ(undone[i].pose, perturbed[i].pose) << undone[i].id;
    EXPECT_EQ(undone[i].stats.bbox_world, perturbed[i].stats.bbox_world);
  }
  ASSERT_TRUE(UndoPoseEdit(**store).ok());
  const std::vector<ScanInfo> original = Scans(archive);
  for (std::size_t i = 0; i < original.size(); ++i) {
    EXPECT_EQ(original[i].pose, ingested_scans[i].pose);
    EXPECT_EQ(original[i].stats.bbox_world, ingested_scans[i].stats.bbox_world);
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, SiteRegistrationScene,
                         ::testing::Values("hall", "pipe-rack", "monument"),
                         [](const auto& param_info) {
                           std::string name = param_info.param;
                           name.erase(std::remove(name.begin(), name.end(), '-'), name.end());
                           return name;
                         });

}  // namespace
}  // namespace asbuilt
