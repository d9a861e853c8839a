#include "algorithms/registration/plane_accumulator.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "storage/vec3.hpp"

namespace asbuilt {
namespace {

constexpr std::int64_t kVoxelBias = 1 << 20;
constexpr std::uint64_t kVoxelMask = (1u << 21) - 1;

using vec3::Dot;

}  // namespace

std::uint64_t PlaneSupport::VoxelKey(const Vec3& p, double cell) {
  std::uint64_t key = 0;
  for (int c = 0; c < 3; ++c) {
    const auto i = static_cast<std::int64_t>(std::floor(p[c] / cell)) + kVoxelBias;
    key |= (static_cast<std::uint64_t>(std::clamp<std::int64_t>(i, 0, kVoxelMask)) & kVoxelMask)
           << (21 * c);
  }
  return key;
}

Vec3 PlaneSupport::Centre(std::uint64_t key) const {
  Vec3 c{};
  for (int k = 0; k < 3; ++k) {
    const auto i = static_cast<std::int64_t>((key >> (21 * k)) & kVoxelMask) - kVoxelBias;
    c[k] = (static_cast<double>(i) + 0.5) * cell;
  }
  return c;
}

void PlaneAccumulator::Add(const Vec3& p, const Vec3& normal, double confidence) {
  if (n_ == 0) {
    ref_ = p;
    bbox_ = {p[0], p[1], p[2], p[0], p[1], p[2]};
  }
  const Vec3 d{p[0] - ref_[0], p[1] - ref_[1], p[2] - ref_[2]};
  ++n_;
  for (int c = 0; c < 3; ++c) {
    sum_[c] += d[c];
    normal_sum_[c] += normal[c];
    bbox_[c] = std::min(bbox_[c], p[c]);
    bbox_[c + 3] = std::max(bbox_[c + 3], p[c]);
  }
  scatter_[0] += d[0] * d[0];
  scatter_[1] += d[0] * d[1];
  scatter_[2] += d[0] * d[2];
  scatter_[3] += d[1] * d[1];
  scatter_[4] += d[1] * d[2];
  scatter_[5] += d[2] * d[2];
  confidence_sum_ += confidence;
  const std::uint64_t key = PlaneSupport::VoxelKey(p, cell_);
  if (key != last_voxel_) voxels_.insert(key);
  last_voxel_ = key;
}

void PlaneAccumulator::Merge(const PlaneAccumulator& o) {
  if (o.n_ == 0) return;
  if (n_ == 0) {
    *this = o;
    return;
  }
  // o's moments about o.ref_ moved to ref_: with e = o.ref_ − ref_, Σ(p − r) = Σ(p − r') + n e and
  // Σ(p − r)(p − r)ᵀ = Σ(p − r')(p − r')ᵀ + Σ(p − r') eᵀ + e Σ(p − r')ᵀ + n e eᵀ.
  const Vec3 e{o.ref_[0] - ref_[0], o.ref_[1] - ref_[1], o.ref_[2] - ref_[2]};
  const double m = static_cast<double>(o.n_);
  const int pairs[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
  for (int k = 0; k < 6; ++k) {
    const int a = pairs[k][0], b = pairs[k][1];
    scatter_[k] += o.scatter_[k] + o.sum_[a] * e[b] + e[a] * o.sum_[b] + m * e[a] * e[b];
  }
  for (int c = 0; c < 3; ++c) {
    sum_[c] += o.sum_[c] + m * e[c];
    normal_sum_[c] += o.normal_sum_[c];
    bbox_[c] = std::min(bbox_[c], o.bbox_[c]);
    bbox_[c + 3] = std::max(bbox_[c + 3], o.bbox_[c + 3]);
  }
  n_ += o.n_;
  confidence_sum_ += o.confidence_sum_;
  voxels_.insert(o.voxels_.begin(), o.voxels_.end());
  last_voxel_ = UINT64_MAX;
}

Vec3 PlaneAccumulator::MeanNormal() const {
  const double len = std::sqrt(Dot(normal_sum_, normal_sum_));
  if (!(len > 0)) return {0, 0, 0};
  return {normal_sum_[0] / len, normal_sum_[1] / len, normal_sum_[2] / len};
}

SupportedPlane PlaneAccumulator::Plane(bool* conditioned) const {
  SupportedPlane plane;
  plane.points = n_;
  plane.bbox = bbox_;
  if (conditioned) *conditioned = false;
  if (n_ == 0) return plane;
  const double n = static_cast<double>(n_);
  const Vec3 mean{sum_[0] / n, sum_[1] / n, sum_[2] / n};
  Eigen::Matrix3d cov;
  cov(0, 0) = scatter_[0] / n - mean[0] * mean[0];
  cov(0, 1) = cov(1, 0) = scatter_[1] / n - mean[0] * mean[1];
  cov(0, 2) = cov(2, 0) = scatter_[2] / n - mean[0] * mean[2];
  cov(1, 1) = scatter_[3] / n - mean[1] * mean[1];
  cov(1, 2) = cov(2, 1) = scatter_[4] / n - mean[1] * mean[2];
  cov(2, 2) = scatter_[5] / n - mean[2] * mean[2];
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov);
  const Eigen::Vector3d values = solver.eigenvalues();
  const Eigen::Vector3d v = solver.eigenvectors().col(0);
  Vec3 normal{v[0], v[1], v[2]};
  if (Dot(normal, normal_sum_) < 0) normal = {-normal[0], -normal[1], -normal[2]};
  plane.normal = normal;
  plane.centroid = {ref_[0] + mean[0], ref_[1] + mean[1], ref_[2] + mean[2]};
  plane.offset = -Dot(normal, plane.centroid);
  plane.rms = std::sqrt(std::max(0.0, values[0]));
  plane.mean_confidence = confidence_sum_ / n;
  if (conditioned) *conditioned = n_ >= 3 && values[1] > 16 * std::max(values[0], 1e-18);
  return plane;
}

PlaneSupport PlaneAccumulator::Support() const {
  PlaneSupport support;
  support.cell = cell_;
  support.voxels.assign(voxels_.begin(), voxels_.end());
  std::sort(support.voxels.begin(), support.voxels.end());
  return support;
}

std::uint64_t MergeCoplanar(std::vector<PlaneAccumulator>& clusters, double angle_degrees,
                            double distance) {
  const double cos_angle = std::cos(angle_degrees * M_PI / 180);
  std::sort(
      clusters.begin(), clusters.end(),
      [](const PlaneAccumulator& a, const PlaneAccumulator& b) { return a.size() > b.size(); });
  std::uint64_t merged = 0;
  for (bool again = true; again;) {  // a merge moves a plane: repeat until none fits another
    again = false;
    std::vector<PlaneAccumulator> kept;
    std::vector<SupportedPlane> planes;
    for (PlaneAccumulator& c : clusters) {
      const SupportedPlane p = c.Plane();
      bool done = false;
      for (std::size_t k = 0; k < kept.size() && !done; ++k) {
        const SupportedPlane& q = planes[k];
        if (Dot(p.normal, q.normal) < cos_angle) continue;
        if (std::abs(Dot(q.normal, p.centroid) + q.offset) > std::max(distance, 3 * q.rms))
          continue;
        if (std::abs(Dot(p.normal, q.centroid) + p.offset) > std::max(distance, 3 * p.rms))
          continue;
        kept[k].Merge(c);
        planes[k] = kept[k].Plane();
        ++merged;
        again = done = true;
      }
      if (!done) {
        kept.push_back(std::move(c));
        planes.push_back(p);
      }
    }
    clusters = std::move(kept);
  }
  std::sort(
      clusters.begin(), clusters.end(),
      [](const PlaneAccumulator& a, const PlaneAccumulator& b) { return a.size() > b.size(); });
  return merged;
}

}  // namespace asbuilt
