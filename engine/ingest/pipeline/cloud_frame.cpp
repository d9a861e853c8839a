#include "engine/ingest/pipeline/cloud_frame.hpp"

#include <cmath>

namespace asbuilt {
namespace {

// Beyond this a coordinate is garbage, and its quantised value would not fit 64 bits.
constexpr double kMaxCoordinate = 1e9;

}  // namespace

CloudFrame CloudFrame::For(const CloudHeader& header,
                           const std::optional<std::array<double, 3>>& origin) {
  CloudFrame frame;
  if (header.sensor_frame && header.viewpoint) frame.input = *header.viewpoint;
  if (origin) {
    frame.pose[3] = (*origin)[0];
    frame.pose[7] = (*origin)[1];
    frame.pose[11] = (*origin)[2];
  } else if (header.viewpoint) {
    frame.pose = *header.viewpoint;
  }
  frame.identity = frame.input ? *frame.input == frame.pose : frame.pose == CloudFrame{}.pose;
  return frame;
}

void CloudFrame::Turn(const std::array<double, 9>& axes) {
  const auto old = pose;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      double v = 0;
      for (int k = 0; k < 3; ++k)
        v += old[static_cast<std::size_t>(4 * r + k)] * axes[static_cast<std::size_t>(3 * k + c)];
      pose[static_cast<std::size_t>(4 * r + c)] = v;
    }
  identity = false;
}

void CloudFrame::ToScanner(const double* p, double* s) const {
  if (identity) {
    s[0] = p[0];
    s[1] = p[1];
    s[2] = p[2];
    return;
  }
  double w[3] = {p[0], p[1], p[2]};
  if (input) {
    const auto& v = *input;
    for (int i = 0; i < 3; ++i)
      w[i] = v[static_cast<std::size_t>(4 * i)] * p[0] +
             v[static_cast<std::size_t>(4 * i + 1)] * p[1] +
             v[static_cast<std::size_t>(4 * i + 2)] * p[2] + v[static_cast<std::size_t>(4 * i + 3)];
  }
  // s = Rᵀ (w − t)
  const auto& m = pose;
  const double d[3] = {w[0] - m[3], w[1] - m[7], w[2] - m[11]};
  for (int i = 0; i < 3; ++i)
    s[i] = m[static_cast<std::size_t>(i)] * d[0] + m[static_cast<std::size_t>(4 + i)] * d[1] +
           m[static_cast<std::size_t>(8 + i)] * d[2];
}

Status QuantiseBatch(PointBatch& b, const CloudFrame& frame, double quantum,
                     const std::string& name) {
  const std::size_t n = b.size();
  b.q.resize(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!b.valid[i]) {
      b.q[3 * i] = b.q[3 * i + 1] = b.q[3 * i + 2] = 0;
      continue;
    }
    double s[3];
    if (frame.identity) {
      s[0] = b.xyz[3 * i];
      s[1] = b.xyz[3 * i + 1];
      s[2] = b.xyz[3 * i + 2];
    } else {
      frame.ToScanner(&b.xyz[3 * i], s);
    }
    for (int k = 0; k < 3; ++k) {
      if (!(std::abs(s[k]) < kMaxCoordinate))
        return Status::BadInput(name + ": a coordinate beyond 1e9 m in the data before byte " +
                                std::to_string(b.end_offset));
      // std::llround without the library call: |v| < 2^63 here (quantum ≥ 1e-9), v − trunc(v)
      // is exact, and halves go away from zero.
      const double v = s[k] / quantum;
      const auto t = static_cast<std::int64_t>(v);
      const double f = v - static_cast<double>(t);
      b.q[3 * i + static_cast<std::size_t>(k)] = t + (f >= 0.5) - (f <= -0.5);
    }
  }
  return Status::Ok();
}

float FloatIntensityScale(float max) {
  if (!(max > 1.0f)) return 1.0f;
  return max <= 255.0f ? 1.0f / 255.0f : max <= 65535.0f ? 1.0f / 65535.0f : 1.0f;
}

void StoreIntensities(PointBatch& b, float scale) {
  const std::size_t n = b.size();
  b.levels.resize(n);
  std::uint64_t clamped = 0;
  for (std::size_t i = 0; i < n; ++i)
    b.levels[i] = b.valid[i] ? StoredIntensity(b.intensity[i], scale, clamped) : 0;
  b.clamped = clamped;
}

}  // namespace asbuilt
