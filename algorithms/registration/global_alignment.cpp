#include "algorithms/registration/global_alignment.hpp"

#include <pcl/features/fpfh_omp.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/sample_consensus_prerejective.h>

#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>

namespace asbuilt {
namespace {

using Cloud = pcl::PointCloud<pcl::PointNormal>;
using Features = pcl::PointCloud<pcl::FPFHSignature33>;

double Diagonal(const ScanCloud& cloud) {
  Vec3f lo{1e30f, 1e30f, 1e30f}, hi{-1e30f, -1e30f, -1e30f};
  for (const Vec3f& p : cloud.points)
    for (int k = 0; k < 3; ++k)
      lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
  return std::hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
}

// The cloud at the feature voxel, as PCL's points with normals.
Cloud::Ptr ToPcl(const ScanCloud& cloud, double voxel, std::size_t max_points) {
  CloudSampling sampling;
  sampling.voxel = voxel;
  sampling.max_points = max_points;
  const ScanCloud coarse = SamplePoints(cloud.points, cloud.normals, sampling);
  Cloud::Ptr out(new Cloud);
  out->reserve(coarse.points.size());
  for (std::size_t i = 0; i < coarse.points.size(); ++i) {
    pcl::PointNormal p;
    p.x = coarse.points[i][0], p.y = coarse.points[i][1], p.z = coarse.points[i][2];
    p.normal_x = coarse.normals[i][0], p.normal_y = coarse.normals[i][1];
    p.normal_z = coarse.normals[i][2];
    out->push_back(p);
  }
  return out;
}

Features::Ptr Fpfh(const Cloud::Ptr& cloud, double radius) {
  pcl::FPFHEstimationOMP<pcl::PointNormal, pcl::PointNormal, pcl::FPFHSignature33> estimate;
  estimate.setInputCloud(cloud);
  estimate.setInputNormals(cloud);
  estimate.setRadiusSearch(radius);
  Features::Ptr features(new Features);
  estimate.compute(*features);
  return features;
}

}  // namespace

Result<GlobalAlignment> AlignGlobally(const ScanCloud& source, const ScanCloud& target,
                                      const GlobalAlignmentOptions& options) {
  if (source.points.size() < 10 || target.points.size() < 10)
    return Status::InvalidArgument("global alignment needs 10 points in each cloud (source " +
                                   std::to_string(source.points.size()) + ", target " +
                                   std::to_string(target.points.size()) + ")");
  const auto start = std::chrono::steady_clock::now();
  GlobalAlignment out;
  out.voxel = options.voxel > 0 ? options.voxel : Diagonal(target) / options.diagonal_divisions;
  const Cloud::Ptr source_pcl = ToPcl(source, out.voxel, options.max_feature_points);
  const Cloud::Ptr target_pcl = ToPcl(target, out.voxel, options.max_feature_points);
  out.source_points = source_pcl->size();
  out.target_points = target_pcl->size();
  const double radius = options.feature_radius * out.voxel;
  const Features::Ptr source_features = Fpfh(source_pcl, radius);
  const Features::Ptr target_features = Fpfh(target_pcl, radius);

  pcl::SampleConsensusPrerejective<pcl::PointNormal, pcl::PointNormal, pcl::FPFHSignature33> align;
  align.setInputSource(source_pcl);
  align.setSourceFeatures(source_features);
  align.setInputTarget(target_pcl);
  align.setTargetFeatures(target_features);
  align.setMaximumIterations(options.max_iterations);
  align.setNumberOfSamples(3);
  align.setCorrespondenceRandomness(options.correspondence_randomness);
  align.setSimilarityThreshold(static_cast<float>(options.similarity));
  align.setMaxCorrespondenceDistance(options.inlier_distance * out.voxel);
  align.setInlierFraction(static_cast<float>(options.inlier_fraction));
  std::srand(options.seed);  // PCL's sampling draws from rand()
  Cloud aligned;
  align.align(aligned);
  out.found = align.hasConverged();
  out.inlier_fraction = static_cast<double>(align.getInliers().size()) /
                        static_cast<double>(std::max<std::size_t>(source_pcl->size(), 1));
  // PCL's float matrix, made the nearest rotation again (it is orthonormal to ~1e-7 only).
  const Eigen::Matrix4d m = align.getFinalTransformation().cast<double>();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m.topLeftCorner<3, 3>(),
                                              Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d rotation = svd.matrixU() * svd.matrixV().transpose();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      out.target_from_source.rotation[3 * r + c] = rotation(r, c);
    out.target_from_source.translation[r] = m(r, 3);
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

IcpOptions IcpAfterGlobal(double voxel) {
  IcpOptions icp;
  icp.max_distance_start = 2 * voxel;
  icp.max_distance_end = voxel / 8;
  icp.max_point_gap = voxel;
  icp.min_scale = std::min(icp.min_scale, voxel / 100);
  return icp;
}

Result<PairRegistration> AlignWithoutPose(const ScanCloud& source, const ScanCloud& target,
                                          const GlobalAlignmentOptions& global,
                                          const IcpOptions& icp,
                                          const CandidateCheckOptions& check) {
  // A symmetric scene (a rectangular room, a four-sided monument) offers wrong poses that pass
  // the inlier fraction: each round's pose is refined by ICP and judged by what both scanners saw
  // (a pose the other's free space contradicts loses), then by the overlap it reaches; a round
  // that conflicts does not end the search.
  PairRegistration best;
  GlobalAlignment best_initial;
  double best_conflicts = 1;
  GlobalAlignmentOptions round = global;
  for (int k = 0; k < std::max(global.rounds, 1); ++k) {
    round.seed = global.seed + static_cast<unsigned>(k);
    ASBUILT_ASSIGN_OR_RETURN(const GlobalAlignment initial, AlignGlobally(source, target, round));
    IcpOptions options = IcpAfterGlobal(initial.voxel);
    options.degenerate_ratio = icp.degenerate_ratio;
    options.low_overlap = icp.low_overlap;
    PairRegistration refined =
        RegisterPointToPlane(source, target, initial.target_from_source, options);
    const double conflicts =
        CheckVisibility(source, target, refined.target_from_source, check).ConflictShare();
    // Ranked as CheckCandidates ranks: a pose ICP could register first (a pose turned upside
    // down meets nothing and so contradicts nothing), then within the conflicts, then overlap.
    const bool registered = refined.converged, best_registered = best.converged;
    const bool clear = conflicts <= check.max_conflicts,
               best_clear = best_conflicts <= check.max_conflicts;
    const bool better = k == 0 || (initial.found && !best_initial.found) ||
                        (initial.found == best_initial.found &&
                         (registered != best_registered ? registered
                          : clear != best_clear         ? clear
                                                        : refined.overlap > best.overlap));
    if (better) best = std::move(refined), best_initial = initial, best_conflicts = conflicts;
    if (best_initial.found && best.converged && best.overlap >= global.accept_overlap &&
        best_conflicts <= check.max_conflicts)
      break;
  }
  best.method = "fpfh+icp";
  if (!best_initial.found) {
    best.converged = false;
    best.warnings.insert(best.warnings.begin(),
                         "global alignment found no pose with " +
                             std::to_string(static_cast<int>(100 * global.inlier_fraction)) +
                             " % of the feature points within reach (best: " +
                             std::to_string(static_cast<int>(100 * best_initial.inlier_fraction)) +
                             " %)");
  }
  if (best_conflicts > check.max_conflicts)
    best.warnings.push_back(ConflictWarning(best_conflicts, check));
  return best;
}

Result<PairRegistration> RegisterScansWithoutPose(const TileStore& store, const ScanInfo& source,
                                                  const ScanInfo& target,
                                                  const GlobalAlignmentOptions& global,
                                                  const ScanIcpOptions& icp,
                                                  const CandidateCheckOptions& check) {
  CloudSampling sampling;
  sampling.voxel = 0.001;
  sampling.max_points = icp.source_samples;
  ASBUILT_ASSIGN_OR_RETURN(const ScanCloud source_cloud, SampleScan(store, source, sampling));
  sampling.max_points = icp.target_points;
  ASBUILT_ASSIGN_OR_RETURN(const ScanCloud target_cloud, SampleScan(store, target, sampling));
  return AlignWithoutPose(source_cloud, target_cloud, global, icp.icp, check);
}

}  // namespace asbuilt
