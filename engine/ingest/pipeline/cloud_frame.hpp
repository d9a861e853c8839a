// CloudFrame: how a point cloud's input coordinates become the scanner-frame quanta stored in
// tiles, shared by the binned, organized and indexed ingest paths.
//
// Owns: the scan pose chosen for a cloud (--origin, else the reader's viewpoint, else identity;
// Turn() turns it, for a camera's picture whose scanner frame is the camera's, z-up),
// the affine map from the input's frame to that scanner frame (identity when the points already
// are in it, so their values are quantised untouched), quantising a batch, and the 16-bit
// stored intensity.
// Thread-safety: immutable value type; the functions are reentrant.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "engine/ingest/formats/point_reader.hpp"

namespace asbuilt {

struct CloudFrame {
  std::array<double, 16> pose{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};  // world ← scanner
  // world ← input when the input is not in the world frame (E57 points in their scan's frame).
  std::optional<std::array<double, 16>> input;
  bool identity = true;  // input frame = scanner frame: points are quantised as they are

  // The frame of a cloud: `origin` (a world position; the scanner axes are the world's) when
  // given, else the header's viewpoint, else the identity. Input points are in the world frame,
  // or in the viewpoint's frame when header.sensor_frame.
  static CloudFrame For(const CloudHeader& header,
                        const std::optional<std::array<double, 3>>& origin);

  void ToScanner(const double* p, double* s) const;
  // The same origin with the scanner axes turned: `axes` (row-major 3 × 3) is old ← new.
  void Turn(const std::array<double, 9>& axes);
};

// Quantises the valid points of `b` into b.q (round half away from zero, as std::llround).
// kBadInput naming `name` for a coordinate beyond 1e9 m.
Status QuantiseBatch(PointBatch& b, const CloudFrame& frame, double quantum,
                     const std::string& name);

// value · scale as 0..65535, clamped to 0..1 first (counted in `clamped`); rounded half up, as
// std::lround would, without the library call (a float in 0..65535 minus its truncation is exact).
inline std::uint16_t StoredIntensity(float value, float scale, std::uint64_t& clamped) {
  float v = value * scale;
  if (!(v >= 0.0f && v <= 1.0f)) {
    ++clamped;
    v = v > 1.0f ? 1.0f : 0.0f;
  }
  const float scaled = v * 65535.0f;
  const auto whole = static_cast<std::uint16_t>(scaled);
  return static_cast<std::uint16_t>(whole + (scaled - static_cast<float>(whole) >= 0.5f));
}

// The scale of a float intensity whose largest value is `max` (no limits in the file): kept as it
// is when all lie in 0..1, otherwise divided by 255 or 65535, whichever is the smallest that
// bounds the largest value (beyond, kept and clamped).
float FloatIntensityScale(float max);

// The stored intensity of every valid point of `b` into b.levels (0 for the others), the clamped
// ones counted in b.clamped.
void StoreIntensities(PointBatch& b, float scale);

}  // namespace asbuilt
