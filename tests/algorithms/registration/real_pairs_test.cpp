// The real-data pairs of issue 21 (../shared/data/real/README.md): the Stanford bunny range scans
// bun000/bun045 against the published alignment in bun.conf, and PCL's room_scan1/room_scan2.
// Each test skips when its files are absent; the registrations take 5–20 s each (Slow suite).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "algorithms/registration/global_alignment.hpp"
#include "algorithms/registration/pair_register.hpp"
#include "engine/ingest/ingest.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

const std::string kReal = std::string(ASBUILT_SHARED_DATA_DIR) + "/real/";

// The archive of `files` ingested as they are (ingest sets no pose for PLY or a PCD at the
// origin: each scan's pose stays the identity).
struct Pair {
  testing::TempDir dir;
  std::unique_ptr<TileStore> store;
  std::vector<ScanInfo> scans;
};

std::unique_ptr<Pair> IngestPair(const std::vector<std::string>& files) {
  auto pair = std::make_unique<Pair>();
  IngestOptions ingest;
  ingest.archive = pair->dir.Sub("a");
  ingest.files = files;
  ingest.progress = ProgressMode::kNone;
  const auto report = Ingest(ingest, nullptr);
  EXPECT_TRUE(report.ok()) << report.status().ToString();
  StoreOptions read;
  read.read_only = true;
  pair->store = OpenArchive(ingest.archive, read).value();
  pair->scans = ReadScans(*pair->store).value();
  return pair;
}

// bun.conf's `bmesh NAME tx ty tz qx qy qz qw`: the scan's points into the common frame,
// p' = R·p + t, the scalar last. With `conjugate` R is the rotation of q* = (qw, −qx, −qy, −qz):
// scanalyze's matrices act on row vectors, so its R is the transpose of the usual R(q) (the test
// BunnyConfIsReadAsScanalyzeWritesIt checks which reading aligns the scans).
Result<RigidTransform> ConfPose(const std::string& conf, const std::string& name,
                                bool conjugate = true) {
  std::ifstream in(conf);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string kind, file;
    double t[3], q[4];
    if (!(fields >> kind >> file) || kind != "bmesh" || file != name) continue;
    if (!(fields >> t[0] >> t[1] >> t[2] >> q[0] >> q[1] >> q[2] >> q[3]))
      return Status::BadInput(conf + ": a bmesh line for " + name + " without 7 numbers");
    const double sign = conjugate ? -1 : 1;
    return FromQuaternion({q[3], sign * q[0], sign * q[1], sign * q[2]}, {t[0], t[1], t[2]});
  }
  return Status::NotFound(conf + " has no bmesh line for " + name);
}

// The median distance from the source's samples, moved by `pose`, to the target's nearest.
double MedianGap(const ScanCloud& source, const ScanCloud& target, const RigidTransform& pose) {
  const PointKdTree tree(target.points);
  std::vector<double> gaps;
  for (const Vec3f& p : source.points) {
    const Vec3 x = Apply(pose, {p[0], p[1], p[2]});
    std::uint32_t j = 0;
    float d2 = 0;
    if (tree.Nearest({static_cast<float>(x[0]), static_cast<float>(x[1]), static_cast<float>(x[2])},
                     1e3f, j, d2))
      gaps.push_back(std::sqrt(d2));
  }
  std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
  return gaps[gaps.size() / 2];
}

const std::string kBunny = kReal + "ply-range/";

bool BunnyPresent() {
  return std::filesystem::exists(kBunny + "bun000.ply") &&
         std::filesystem::exists(kBunny + "bun045.ply") &&
         std::filesystem::exists(kBunny + "bun.conf");
}

TEST(RealPairs, BunnyConfIsReadAsScanalyzeWritesIt) {
  if (!BunnyPresent()) GTEST_SKIP() << kBunny << " (bun000.ply, bun045.ply, bun.conf) is absent";
  auto pair = IngestPair({kBunny + "bun000.ply", kBunny + "bun045.ply"});
  ASSERT_EQ(pair->scans.size(), 2u);
  CloudSampling sampling;
  sampling.voxel = 0.0005;
  const ScanCloud target = SampleScan(*pair->store, pair->scans[0], sampling).value();
  const ScanCloud source = SampleScan(*pair->store, pair->scans[1], sampling).value();
  const std::string conf = kBunny + "bun.conf";
  const double transposed = MedianGap(source, target, ConfPose(conf, "bun045.ply", true).value());
  const double usual = MedianGap(source, target, ConfPose(conf, "bun045.ply", false).value());
  EXPECT_LT(transposed, 0.0005) << "usual reading: " << usual;  // the scans' point spacing
  EXPECT_GT(usual, 0.005);
}

TEST(SlowRealPairs, BunnyRangeScansRegisterWithoutAPose) {
  if (!BunnyPresent()) GTEST_SKIP() << kBunny << " (bun000.ply, bun045.ply, bun.conf) is absent";
  const std::string& dir = kBunny;
  auto pair = IngestPair({dir + "bun000.ply", dir + "bun045.ply"});
  ASSERT_EQ(pair->scans.size(), 2u);
  for (const ScanInfo& scan : pair->scans)  // PLY has no pose: ingest leaves the identity
    EXPECT_EQ(scan.pose, (std::array<double, 16>{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}));
  const RigidTransform world_from_000 = ConfPose(dir + "bun.conf", "bun000.ply").value();
  const RigidTransform world_from_045 = ConfPose(dir + "bun.conf", "bun045.ply").value();
  const RigidTransform truth = Compose(Inverse(world_from_000), world_from_045);

  auto result = RegisterScansWithoutPose(*pair->store, pair->scans[1], pair->scans[0], {}, {});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  const double rotation = RotationErrorDegrees(result->target_from_source, truth);
  const double translation = TranslationError(result->target_from_source, truth);
  std::printf(
      "bun045 → bun000: rotation error %.3f°, translation error %.2f mm, residual RMS "
      "%.3f mm, overlap %.2f, %llu correspondences, %d iterations%s\n",
      rotation, 1e3 * translation, 1e3 * result->residual_rms, result->overlap,
      static_cast<unsigned long long>(result->correspondences), result->iterations,
      result->warnings.empty() ? "" : (", " + result->warnings[0]).c_str());
  EXPECT_EQ(result->method, "fpfh+icp");
  EXPECT_TRUE(result->converged);
  // bun.conf is itself a registration (of the whole set of scans by Stanford's own ICP).
  EXPECT_LT(rotation, 0.3);
  EXPECT_LT(translation, 0.0005);
  EXPECT_LT(result->residual_rms, 0.0005);
}

TEST(SlowRealPairs, RoomScansRegisterWithoutAPose) {
  const std::string dir = kReal + "pcd/";
  if (!std::filesystem::exists(dir + "room_scan1.pcd") ||
      !std::filesystem::exists(dir + "room_scan2.pcd"))
    GTEST_SKIP() << dir << " (room_scan1.pcd, room_scan2.pcd) is absent";
  auto pair = IngestPair({dir + "room_scan1.pcd", dir + "room_scan2.pcd"});
  ASSERT_EQ(pair->scans.size(), 2u);
  auto result = RegisterScansWithoutPose(*pair->store, pair->scans[1], pair->scans[0], {}, {});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  const RigidTransform& t = result->target_from_source;
  std::printf(
      "room_scan2 → room_scan1: residual RMS %.1f mm, overlap %.2f, %llu "
      "correspondences, %d iterations, turn %.2f°, shift (%.3f, %.3f, %.3f) m%s\n",
      1e3 * result->residual_rms, result->overlap,
      static_cast<unsigned long long>(result->correspondences), result->iterations,
      RotationErrorDegrees(t, RigidTransform{}), t.translation[0], t.translation[1],
      t.translation[2], result->warnings.empty() ? "" : (", " + result->warnings[0]).c_str());
  EXPECT_TRUE(result->converged);
  EXPECT_GT(result->overlap, 0.3);
  EXPECT_LT(result->residual_rms, 0.03);
  // The pose ICP also reaches from PCL's tutorial start (39.7° about z, 1.79/0.72 m): not
  // flagged, now that what stands by each scanner (21 % of room_scan2's points within 0.14 m of
  // it) is not taken for something the other scanner saw through (23.8 % "conflicts" before).
  EXPECT_TRUE(FlagsOf(*result).empty()) << FlagsOf(*result).front();
  EXPECT_NEAR(RotationErrorDegrees(t, RigidTransform{}), 40.9, 0.5);
}

}  // namespace
}  // namespace asbuilt
