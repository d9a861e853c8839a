// Whether ICP's information (icp.hpp) says how far its pose is from the truth: on simulated
// station pairs, whose true target ← source the simulator knows, the Mahalanobis error eᵀ I e of
// each pair's result (e its correction to the truth) should be of χ²(6)'s order (median 5.35),
// so that the pose graph's χ² test (22.46 at 99.9 %) keeps good links and rejects a wrong one.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "algorithms/registration/icp.hpp"
#include "tests/support/station_pair.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;

// δ = (ω, τ) with estimate = Exp(δ) ∘ truth, to first order in τ (registration_types.hpp).
Vec6 Correction(const RigidTransform& estimate, const RigidTransform& truth) {
  const RigidTransform d = Compose(estimate, Inverse(truth));
  const std::array<double, 4> q = ToQuaternion(d);
  const double s = std::hypot(q[1], q[2], q[3]);
  const double angle = 2 * std::atan2(s, q[0]);
  Vec6 e;
  for (int k = 0; k < 3; ++k) {
    e(k) = s > 0 ? angle * q[1 + k] / s : 0;
    e(3 + k) = d.translation[k];
  }
  return e;
}

double Mahalanobis(const Vec6& e, const std::array<double, 36>& information) {
  const Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>> i(information.data());
  return e.dot(i * e);
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

struct Measured {
  std::vector<double> chi2;   // of each pair's result against the truth
  std::vector<double> wrong;  // of the truth moved 3 cm and 0.1°, against the same information
};

// Four stations of `scene` (720 × 360), simulated once for the binary.
const testing::StationPair* Site(const std::string& scene) {
  static std::map<std::string, std::pair<testing::TempDir*, testing::StationPair*>> made;
  auto& site = made[scene];
  if (!site.first) {
    site.first = new testing::TempDir();
    testing::StationPairSpec spec;
    spec.scene = scene;
    spec.stations = 4;
    auto pair = testing::MakeStationPair(site.first->path().string(), spec);
    EXPECT_TRUE(pair.ok()) << pair.status().ToString();
    if (pair.ok()) site.second = new testing::StationPair(std::move(pair).value());
  }
  return site.second;
}

// ICP of every pair of the site's stations from 0.3° and 5 cm off the truth.
Measured Measure(const std::string& scene, const IcpOptions& icp) {
  Measured out;
  const testing::StationPair* made = Site(scene);
  if (!made) return out;
  const std::vector<ScanInfo> scans = ReadScans(*made->store).value();
  ScanIcpOptions options;
  options.icp = icp;
  options.icp.max_distance_start = 0.4;
  for (std::size_t t = 0; t < scans.size(); ++t)
    for (std::size_t s = t + 1; s < scans.size(); ++s) {
      const RigidTransform truth = PoseInitialGuess(scans[s], scans[t]).value();
      const RigidTransform start =
          Compose(FromAxisAngle({0.3, -0.5, 1.0}, 0.3, {0.03, -0.04, 0.01}).value(), truth);
      const auto r = RegisterScansIcp(*made->store, scans[s], scans[t], start, options);
      if (!r.ok()) {
        ADD_FAILURE() << r.status().ToString();
        continue;
      }
      if (!r->converged || !r->warnings.empty()) {
        std::printf("%s %zu <- %zu: flagged, left out (%s)\n", scene.c_str(), t, s,
                    r->warnings.empty() ? "not converged" : r->warnings[0].c_str());
        continue;
      }
      const double chi2 = Mahalanobis(Correction(r->target_from_source, truth), r->information);
      const RigidTransform off =
          Compose(FromAxisAngle({1, 0.2, 0.1}, 0.1, {0.03, 0, 0}).value(), truth);
      const double wrong = Mahalanobis(Correction(r->target_from_source, off), r->information);
      std::printf(
          "%s %zu <- %zu: %.4f deg, %.3f mm, rms %.2f mm, %llu correspondences: chi2 "
          "%.3g, 3 cm / 0.1 deg off %.3g\n",
          scene.c_str(), t, s, RotationErrorDegrees(r->target_from_source, truth),
          1e3 * TranslationError(r->target_from_source, truth), 1e3 * r->residual_rms,
          static_cast<unsigned long long>(r->correspondences), chi2, wrong);
      out.chi2.push_back(chi2);
      out.wrong.push_back(wrong);
    }
  return out;
}

TEST(SlowIcpInformation, MahalanobisErrorsOfSimulatedPairsAreOfChiSquare6Order) {
  Measured all;
  for (const char* scene : {"hall", "pipe-rack"}) {
    const Measured m = Measure(scene, IcpOptions{});
    all.chi2.insert(all.chi2.end(), m.chi2.begin(), m.chi2.end());
    all.wrong.insert(all.wrong.end(), m.wrong.begin(), m.wrong.end());
  }
  ASSERT_GE(all.chi2.size(), 6u);
  const double median = Median(all.chi2);
  std::printf("median chi2 %.3g over %zu pairs (chi2(6): 5.35); wrong links: least %.3g\n", median,
              all.chi2.size(), *std::min_element(all.wrong.begin(), all.wrong.end()));
  EXPECT_GT(median, 5.35 / 3);
  EXPECT_LT(median, 5.35 * 3);
  for (const double w : all.wrong)
    EXPECT_GT(w, 22.46);  // the pose graph's bound
}

// Why the cells: every correspondence counted independent (information_cell 0), the hall's
// pairs' errors are 10 times what the information says (median 51; reg3's pose graph rejected
// 5 good links of the 8-station hall at χ² 43–134).
TEST(SlowIcpInformation, EveryCorrespondenceIndependentIsOverConfident) {
  IcpOptions raw;
  raw.information_cell = 0;
  const Measured m = Measure("hall", raw);
  ASSERT_GE(m.chi2.size(), 4u);
  std::printf("every correspondence independent: median chi2 %.3g\n", Median(m.chi2));
  EXPECT_GT(Median(m.chi2), 3 * 5.35);
}

}  // namespace
}  // namespace asbuilt
