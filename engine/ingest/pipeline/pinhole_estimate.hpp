// PinholeEstimate: the pinhole camera of an organized cloud (a depth or stereo camera's picture of
// points, PCD width × height), from its points, so that the cloud is a lattice of directions that
// images, views, picks and fits work in (index/projection.hpp ScanLattice::Pinhole).
//
// Owns: the direct linear transform of the camera at the frame's origin, u ≃ M d (u the cell
// (column, row, 1), d the point's unit direction; M = K R, K the intrinsics, R camera ← frame),
// from the running normal matrix of its two equations per point (so it streams, in any order):
// M is the eigenvector of its smallest eigenvalue, split into K and R by an RQ decomposition with
// K's diagonal positive, scaled so that R's third row — the optical axis — faces the points.
// Directions, not points, go in: the camera sees rays, and unit vectors keep the system
// conditioned whatever the ranges. Accepted when every point lies in front of the camera, enough of
// them spread over the picture, R is a rotation (not a mirror) and the RMS reprojection error is at
// most kMaxRmsPixels. The frame it gives the scan turns the camera's axes (x right, y down, z
// forward) into a scanner's (x forward along the optical axis, y to the left, z up the picture),
// so that images, views and web maps of the picture look as every scan's do.
// Thread-safety: one thread at a time (a pipeline's serial stage).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "storage/archive_meta.hpp"

namespace asbuilt {

struct CameraFit {
  PinholeCamera camera;        // intrinsics (pixels) and the fit's RMS reprojection error
  std::array<double, 9> axes;  // row-major: the frame's axes ← the scanner axes it gives the scan
};

class PinholeEstimate {
 public:
  // Quantisation and the depth noise of stereo move points along their rays, not across: a true
  // camera's cloud fits to a small fraction of a pixel, a scanner's organized cloud not at all.
  static constexpr double kMaxRmsPixels = 0.5;
  static constexpr std::uint64_t kMinPoints = 16;

  PinholeEstimate(std::uint32_t columns, std::uint32_t rows);

  // The point (the cloud's frame, its origin the camera's centre) of cell (column, row).
  void Add(std::uint32_t column, std::uint32_t row, const double* point);

  // The camera when the points fit one; else none, with `why` saying what failed.
  std::optional<CameraFit> Finish(std::string* why) const;

 private:
  std::uint32_t columns_, rows_;
  std::array<double, 81> normal_{};  // Σ aᵀa over both equations of every point
  std::array<double, 3> direction_sum_{};
  std::uint64_t points_ = 0;
};

}  // namespace asbuilt
