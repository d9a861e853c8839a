#include "engine/ingest/pipeline/pinhole_estimate.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace asbuilt {
namespace {

using Matrix3 = Eigen::Matrix3d;

// The pixel (u, v) as the DLT's normalised coordinates: centred, in picture widths.
struct Normalisation {
  double scale, u0, v0;
};

Normalisation NormalisationOf(std::uint32_t columns, std::uint32_t rows) {
  return {static_cast<double>(columns), (columns - 1) / 2.0, (rows - 1) / 2.0};
}

// M = K R with K upper triangular (positive diagonal) and R orthonormal: RQ through QR of the
// flipped transpose.
void RqDecompose(const Matrix3& m, Matrix3& k, Matrix3& r) {
  Matrix3 flip = Matrix3::Zero();
  flip(0, 2) = flip(1, 1) = flip(2, 0) = 1;
  const Matrix3 flipped = (flip * m).transpose();
  Eigen::HouseholderQR<Matrix3> qr(flipped);
  const Matrix3 q = qr.householderQ();
  const Matrix3 upper = qr.matrixQR().triangularView<Eigen::Upper>();
  k = flip * upper.transpose() * flip;
  r = flip * q.transpose();
  for (int i = 0; i < 3; ++i)
    if (k(i, i) < 0) {
      k.col(i) *= -1;
      r.row(i) *= -1;
    }
}

}  // namespace

PinholeEstimate::PinholeEstimate(std::uint32_t columns, std::uint32_t rows)
    : columns_(columns), rows_(rows) {}

void PinholeEstimate::Add(std::uint32_t column, std::uint32_t row, const double* point) {
  const double norm = std::sqrt(point[0] * point[0] + point[1] * point[1] + point[2] * point[2]);
  if (!(norm > 0)) return;
  const double d[3] = {point[0] / norm, point[1] / norm, point[2] / norm};
  const Normalisation n = NormalisationOf(columns_, rows_);
  const double u = (column - n.u0) / n.scale, v = (row - n.v0) / n.scale;
  // a·m = 0 for m = (m0, m1, m2), the rows of M: (d, 0, −u d) and (0, d, −v d).
  double a[2][9] = {{d[0], d[1], d[2], 0, 0, 0, -u * d[0], -u * d[1], -u * d[2]},
                    {0, 0, 0, d[0], d[1], d[2], -v * d[0], -v * d[1], -v * d[2]}};
  for (const auto& e : a)
    for (int i = 0; i < 9; ++i) {
      if (e[i] == 0) continue;
      for (int j = 0; j < 9; ++j)
        normal_[static_cast<std::size_t>(9 * i + j)] += e[i] * e[j];
    }
  for (int i = 0; i < 3; ++i)
    direction_sum_[static_cast<std::size_t>(i)] += d[i];
  ++points_;
}

std::optional<CameraFit> PinholeEstimate::Finish(std::string* why) const {
  const auto fail = [&](std::string reason) -> std::optional<CameraFit> {
    if (why) *why = std::move(reason);
    return std::nullopt;
  };
  if (points_ < kMinPoints) return fail("fewer than 16 points");
  const Eigen::Map<const Eigen::Matrix<double, 9, 9, Eigen::RowMajor>> normal(normal_.data());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> solver(normal);
  if (solver.info() != Eigen::Success) return fail("the camera's equations do not solve");
  const Eigen::Matrix<double, 9, 1> m = solver.eigenvectors().col(0);
  Matrix3 dlt;
  dlt << m(0), m(1), m(2), m(3), m(4), m(5), m(6), m(7), m(8);
  // Scaled so that the optical axis (the third row) is a unit vector facing the points.
  const Eigen::Vector3d mean(direction_sum_[0], direction_sum_[1], direction_sum_[2]);
  const double axis_norm = dlt.row(2).norm();
  if (!(axis_norm > 0)) return fail("the points do not spread across the picture");
  dlt /= dlt.row(2).dot(mean) < 0 ? -axis_norm : axis_norm;
  const double mean_cosine = dlt.row(2).dot(mean) / static_cast<double>(points_);
  if (!(mean_cosine > 0.05)) return fail("the points do not lie in front of one camera");
  Matrix3 k, r;
  RqDecompose(dlt, k, r);
  if (r.determinant() < 0) return fail("its columns or rows run mirrored against a camera's");
  // The algebraic residual over the depth factor (the cosine) is the reprojection error.
  const double residual = std::max(0.0, solver.eigenvalues()(0)) / (axis_norm * axis_norm);
  const Normalisation n = NormalisationOf(columns_, rows_);
  CameraFit fit;
  fit.camera.rms =
      n.scale * std::sqrt(residual / (2.0 * static_cast<double>(points_))) / mean_cosine;
  // K in pixels: u = scale·u' + u0.
  k /= k(2, 2);
  fit.camera.fx = n.scale * k(0, 0);
  fit.camera.fy = n.scale * k(1, 1);
  fit.camera.skew = n.scale * k(0, 1);
  fit.camera.cx = n.scale * k(0, 2) + n.u0;
  fit.camera.cy = n.scale * k(1, 2) + n.v0;
  if (fit.camera.rms > kMaxRmsPixels)
    return fail("a pinhole camera fits the cells to " + std::to_string(fit.camera.rms) +
                " pixels RMS only");
  // frame ← scanner = (frame ← camera)(camera ← scanner): camera x = −scanner y, camera y =
  // −scanner z, camera z = scanner x.
  Matrix3 camera_of_scanner;
  camera_of_scanner << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  const Matrix3 axes = r.transpose() * camera_of_scanner;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      fit.axes[static_cast<std::size_t>(3 * i + j)] = axes(i, j);
  return fit;
}

}  // namespace asbuilt
