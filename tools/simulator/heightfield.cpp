#include "tools/simulator/heightfield.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "tools/simulator/counter_rng.hpp"

namespace asbuilt::sim {
namespace {

constexpr std::size_t kMaxNodes = std::size_t{1} << 24;  // 128 MiB of heights: a sane ceiling

double LatticeValue(std::uint64_t seed, std::int64_t ix, std::int64_t iy) {
  const std::uint64_t bits =
      StreamKey(seed, static_cast<std::uint64_t>(ix), static_cast<std::uint64_t>(iy));
  return static_cast<double>(bits >> 11) * 0x1.0p-52 - 1.0;  // [-1, 1)
}

// Value noise in [-1, 1]: lattice values blended with the quintic fade (C² continuous).
double ValueNoise(std::uint64_t seed, double x, double y) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  const double sx = x - fx, sy = y - fy;
  const double wx = sx * sx * sx * (sx * (sx * 6 - 15) + 10);
  const double wy = sy * sy * sy * (sy * (sy * 6 - 15) + 10);
  const double v00 = LatticeValue(seed, ix, iy), v10 = LatticeValue(seed, ix + 1, iy);
  const double v01 = LatticeValue(seed, ix, iy + 1), v11 = LatticeValue(seed, ix + 1, iy + 1);
  const double bottom = v00 + wx * (v10 - v00), top = v01 + wx * (v11 - v01);
  return bottom + wy * (top - bottom);
}

// Möller–Trumbore; accepts t in [t0, t1] and barycentrics with a hair of slack so that rays
// through a shared edge cannot slip between two triangles.
bool IntersectTriangle(const Vec3& o, const Vec3& d, const Vec3& a, const Vec3& b, const Vec3& c,
                       double t0, double t1, double& t_out, Vec3& normal) {
  const Vec3 e1 = b - a, e2 = c - a;
  const Vec3 p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-300) return false;
  const double inv = 1.0 / det;
  const Vec3 s = o - a;
  const double bu = s.dot(p) * inv;
  constexpr double kSlack = 1e-10;
  if (bu < -kSlack || bu > 1 + kSlack) return false;
  const Vec3 q = s.cross(e1);
  const double bv = d.dot(q) * inv;
  if (bv < -kSlack || bu + bv > 1 + kSlack) return false;
  const double t = e2.dot(q) * inv;
  if (!(t >= t0 && t <= t1)) return false;
  t_out = t;
  normal = e1.cross(e2);
  return true;
}

}  // namespace

double HeightFieldShape::ProceduralHeight(double u, double v) const {
  double h = 0;
  if (noise.amplitude > 0) {
    double amplitude = noise.amplitude, frequency = 1.0 / noise.wavelength;
    for (int octave = 0; octave < noise.octaves; ++octave) {
      h += amplitude * ValueNoise(noise.seed + static_cast<std::uint64_t>(octave) * 0x9E37u,
                                  u * frequency, v * frequency);
      amplitude *= 0.5;
      frequency *= 2.0;
    }
  }
  for (const HeightFieldDent& dent : dents) {
    const double qu = (u - dent.center.x()) / dent.radius.x();
    const double qv = (v - dent.center.y()) / dent.radius.y();
    const double q = qu * qu + qv * qv;
    if (q < 1) h -= dent.depth * std::sqrt(1 - q);
  }
  if (erosion.width > 0 && erosion.depth > 0) {
    const double border = std::min(std::min(u, size.x() - u), std::min(v, size.y() - v));
    if (border < erosion.width) {
      const double s = 1 - std::max(border, 0.0) / erosion.width;
      h -= erosion.depth * s * s;
    }
  }
  return h;
}

Status HeightFieldShape::Prepare() {
  if (!(size.x() > 0 && size.y() > 0)) return Status::BadInput("size must be positive");
  if (!(base > 0)) return Status::BadInput("base must be positive");
  if (!((rotation.transpose() * rotation - Mat3::Identity()).norm() < 1e-9))
    return Status::BadInput("rotation is not orthonormal");
  if (explicit_heights.empty()) {
    if (!(cell > 0)) return Status::BadInput("cell must be positive");
    if (!(noise.amplitude >= 0 && noise.wavelength > 0))
      return Status::BadInput("noise needs amplitude >= 0 and wavelength > 0");
    if (noise.octaves < 1 || noise.octaves > 16)
      return Status::BadInput("noise octaves must lie in 1..16");
    for (const HeightFieldDent& dent : dents)
      if (!(dent.radius.minCoeff() > 0 && dent.depth >= 0))
        return Status::BadInput("a dent needs positive radii and a non-negative depth");
    if (!(erosion.width >= 0 && erosion.depth >= 0))
      return Status::BadInput("erosion width and depth must be non-negative");
    const double nu = std::max(1.0, std::round(size.x() / cell));
    const double nv = std::max(1.0, std::round(size.y() / cell));
    if ((nu + 1) * (nv + 1) > static_cast<double>(kMaxNodes))
      return Status::BadInput("grid of " + std::to_string(nu) + " x " + std::to_string(nv) +
                              " cells is too fine (at most 2^24 nodes)");
    cells_u = static_cast<int>(nu);
    cells_v = static_cast<int>(nv);
  } else {
    if (explicit_heights.size() < 2 || explicit_heights[0].size() < 2)
      return Status::BadInput("heights needs at least 2 rows of at least 2 values");
    for (const auto& row : explicit_heights)
      if (row.size() != explicit_heights[0].size())
        return Status::BadInput("heights rows must all have the same length");
    if (explicit_heights.size() * explicit_heights[0].size() > kMaxNodes)
      return Status::BadInput("heights has more than 2^24 nodes");
    cells_u = static_cast<int>(explicit_heights[0].size()) - 1;
    cells_v = static_cast<int>(explicit_heights.size()) - 1;
  }
  du = size.x() / cells_u;
  dv = size.y() / cells_v;
  // Heights stay a centimetre (or half the base) above the bottom so that the block stays a
  // solid with a positive thickness everywhere.
  const double floor_height = -base + std::min(0.01, 0.5 * base);
  heights.assign(static_cast<std::size_t>(cells_u + 1) * (cells_v + 1), 0.0);
  for (int j = 0; j <= cells_v; ++j) {
    for (int i = 0; i <= cells_u; ++i) {
      const double h =
          explicit_heights.empty() ? ProceduralHeight(i * du, j * dv) : explicit_heights[j][i];
      if (!std::isfinite(h)) return Status::BadInput("heights must be finite numbers");
      heights[static_cast<std::size_t>(j) * (cells_u + 1) + i] = std::max(h, floor_height);
    }
  }
  cell_min.assign(static_cast<std::size_t>(cells_u) * cells_v, 0.0);
  cell_max.assign(cell_min.size(), 0.0);
  height_min = kInfinity;
  height_max = -kInfinity;
  for (int j = 0; j < cells_v; ++j) {
    for (int i = 0; i < cells_u; ++i) {
      const double a = NodeHeight(i, j), b = NodeHeight(i + 1, j);
      const double c = NodeHeight(i, j + 1), e = NodeHeight(i + 1, j + 1);
      const std::size_t k = static_cast<std::size_t>(j) * cells_u + i;
      cell_min[k] = std::min(std::min(a, b), std::min(c, e));
      cell_max[k] = std::max(std::max(a, b), std::max(c, e));
      height_min = std::min(height_min, cell_min[k]);
      height_max = std::max(height_max, cell_max[k]);
    }
  }
  return Status::Ok();
}

double HeightFieldShape::SurfaceHeight(double u, double v) const {
  const double x = std::clamp(u / du, 0.0, static_cast<double>(cells_u));
  const double y = std::clamp(v / dv, 0.0, static_cast<double>(cells_v));
  const int i = std::min(static_cast<int>(x), cells_u - 1);
  const int j = std::min(static_cast<int>(y), cells_v - 1);
  const double fu = x - i, fv = y - j;
  const double h00 = NodeHeight(i, j), h10 = NodeHeight(i + 1, j);
  const double h01 = NodeHeight(i, j + 1), h11 = NodeHeight(i + 1, j + 1);
  if (fu >= fv) return h00 + fu * (h10 - h00) + fv * (h11 - h10);
  return h00 + fv * (h01 - h00) + fu * (h11 - h01);
}

bool HeightFieldShape::IntersectCell(int i, int j, const Vec3& o, const Vec3& d, double t0,
                                     double t1, Hit& hit) const {
  const Vec3 p00(i * du, j * dv, NodeHeight(i, j));
  const Vec3 p10((i + 1) * du, j * dv, NodeHeight(i + 1, j));
  const Vec3 p01(i * du, (j + 1) * dv, NodeHeight(i, j + 1));
  const Vec3 p11((i + 1) * du, (j + 1) * dv, NodeHeight(i + 1, j + 1));
  double t = kInfinity, candidate;
  Vec3 normal, n;
  if (IntersectTriangle(o, d, p00, p10, p11, t0, t1, candidate, n)) {
    t = candidate;
    normal = n;
  }
  if (IntersectTriangle(o, d, p00, p11, p01, t0, std::min(t1, t), candidate, n)) {
    t = candidate;
    normal = n;
  }
  if (!(t < kInfinity)) return false;
  hit.t = t;
  hit.normal = rotation * normal.normalized();
  return true;
}

bool HeightFieldShape::Intersect(const Ray& ray, double tmin, double tmax, Hit& hit) const {
  const Vec3 o = rotation.transpose() * (ray.origin - origin);
  const Vec3 d = rotation.transpose() * ray.direction;
  const double lower[3] = {0, 0, -base};
  const double upper[3] = {size.x(), size.y(), height_max};
  double lo = tmin, hi = tmax;
  int entry_axis = -1;
  bool entry_upper = false;
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0) {
      if (o[k] < lower[k] || o[k] > upper[k]) return false;
      continue;
    }
    double t0 = (lower[k] - o[k]) / d[k], t1 = (upper[k] - o[k]) / d[k];
    bool upper0 = false;
    if (t0 > t1) {
      std::swap(t0, t1);
      upper0 = true;
    }
    if (t0 > lo) {
      lo = t0;
      entry_axis = k;
      entry_upper = upper0;
    }
    hi = std::min(hi, t1);
  }
  if (!(lo <= hi)) return false;
  if (entry_axis == 2 && !entry_upper) {
    hit.t = lo;  // the flat bottom of the block
    hit.normal = -rotation.col(2);
    return true;
  }
  if (entry_axis == 0 || entry_axis == 1) {
    const Vec3 p = o + lo * d;
    if (p.z() <= SurfaceHeight(p.x(), p.y())) {
      hit.t = lo;  // a side wall, below the surface's edge
      hit.normal = rotation.col(entry_axis) * (entry_upper ? 1.0 : -1.0);
      return true;
    }
  }
  // Walk the cells under the ray (2D DDA) and test only those whose height range it crosses.
  const Vec3 start = o + lo * d;
  int i = std::clamp(static_cast<int>(std::floor(start.x() / du)), 0, cells_u - 1);
  int j = std::clamp(static_cast<int>(std::floor(start.y() / dv)), 0, cells_v - 1);
  const int step_i = d.x() > 0 ? 1 : -1, step_j = d.y() > 0 ? 1 : -1;
  double next_u = d.x() != 0 ? ((i + (d.x() > 0 ? 1 : 0)) * du - o.x()) / d.x() : kInfinity;
  double next_v = d.y() != 0 ? ((j + (d.y() > 0 ? 1 : 0)) * dv - o.y()) / d.y() : kInfinity;
  const double delta_u = d.x() != 0 ? du / std::abs(d.x()) : kInfinity;
  const double delta_v = d.y() != 0 ? dv / std::abs(d.y()) : kInfinity;
  constexpr double kEps = 1e-9;
  double t_cell = lo;
  for (;;) {
    const double t_exit = std::min(std::min(next_u, next_v), hi);
    const double wa = o.z() + t_cell * d.z(), wb = o.z() + t_exit * d.z();
    const std::size_t k = static_cast<std::size_t>(j) * cells_u + i;
    if (std::min(wa, wb) <= cell_max[k] + kEps && std::max(wa, wb) >= cell_min[k] - kEps) {
      if (IntersectCell(i, j, o, d, std::max(tmin, t_cell - kEps), std::min(tmax, t_exit + kEps),
                        hit) &&
          hit.t > tmin)
        return true;
    }
    if (t_exit >= hi) return false;
    if (next_u < next_v) {
      i += step_i;
      t_cell = next_u;
      next_u += delta_u;
    } else {
      j += step_j;
      t_cell = next_v;
      next_v += delta_v;
    }
    if (i < 0 || i >= cells_u || j < 0 || j >= cells_v) return false;
  }
}

Aabb HeightFieldShape::Bounds() const {
  Aabb box;
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 local((corner & 1) ? size.x() : 0.0, (corner & 2) ? size.y() : 0.0,
                     (corner & 4) ? height_max : -base);
    box.Extend(origin + rotation * local);
  }
  return box;
}

}  // namespace asbuilt::sim
