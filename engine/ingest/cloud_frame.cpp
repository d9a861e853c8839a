#include "engine/ingest/cloud_frame.hpp"

#include <cmath>

#include "index/angular_grid.hpp"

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

Status QuantiseBatch(PointBatch& b, const CloudFrame& frame, double quantum, bool directions,
                     const std::string& name) {
  const std::size_t n = b.size();
  b.q.assign(3 * n, 0);
  b.cells.assign(n, kNoCell);
  if (directions) b.directions.assign(2 * n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!b.valid[i]) continue;
    double s[3];
    frame.ToScanner(&b.xyz[3 * i], s);
    for (int k = 0; k < 3; ++k) {
      if (!(std::abs(s[k]) < kMaxCoordinate))
        return Status::BadInput(name + ": a coordinate beyond 1e9 m in the data before byte " +
                                std::to_string(b.end_offset));
      b.q[3 * i + static_cast<std::size_t>(k)] = std::llround(s[k] / quantum);
    }
    if (!directions) continue;
    const Direction d = DirectionOf(static_cast<double>(b.q[3 * i]) * quantum,
                                    static_cast<double>(b.q[3 * i + 1]) * quantum,
                                    static_cast<double>(b.q[3 * i + 2]) * quantum);
    if (!(d.range > 0)) continue;
    b.directions[2 * i] = d.azimuth;
    b.directions[2 * i + 1] = d.zenith;
    b.cells[i] = 0;
  }
  return Status::Ok();
}

std::uint16_t StoredIntensity(float value, float scale, std::uint64_t& clamped) {
  float v = value * scale;
  if (!(v >= 0.0f && v <= 1.0f)) {
    ++clamped;
    v = v > 1.0f ? 1.0f : 0.0f;
  }
  return static_cast<std::uint16_t>(std::lround(v * 65535.0f));
}

}  // namespace asbuilt
