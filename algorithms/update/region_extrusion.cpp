// The extruded cover (region_extrusion.hpp): directions from the model's normals at the border,
// the border pushed through the model's surface by sphere tracing its signed distance, and the
// checks that keep the cover off the rest of the model.
#include "algorithms/update/region_extrusion.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "algorithms/vec3_eigen.hpp"

namespace asbuilt {
namespace {

using model_geometry::A;
using model_geometry::E;
using model_geometry::V;

constexpr double kPi = 3.14159265358979323846;

// +1: the cover goes to the model's outside (removed); −1: to its inside (added).
double Sense(RegionSide side) {
  return side == RegionSide::kRemoved ? 1.0 : -1.0;
}

std::string Where(const V& p) {
  char text[96];
  std::snprintf(text, sizeof text, "(%.3f, %.3f, %.3f)", p.x(), p.y(), p.z());
  return text;
}

// Half the lengths of the two border edges at each c_j.
std::vector<double> BorderWeights(const ExtrusionInput& in) {
  const std::size_t m = in.border.size();
  std::vector<double> w(m, 0);
  for (std::size_t j = 0; j < m; ++j) {
    const double length =
        (E(in.patch.vertices[in.border[(j + 1) % m]]) - E(in.patch.vertices[in.border[j]])).norm();
    w[j] += length / 2;
    w[(j + 1) % m] += length / 2;
  }
  return w;
}

// A unit vector normal to `d`.
V AnyNormal(const V& d) {
  const V other = std::abs(d.x()) < 0.9 ? V::UnitX() : V::UnitY();
  return d.cross(other).normalized();
}

struct Scorer {
  std::vector<V> face_normals;  // unit, of the patch's triangles
  std::vector<double> face_areas;
  double total_area = 0;
  std::vector<V> border_normals;  // the model's pseudo-normals at the border
  std::vector<double> border_weights;
  double total_weight = 0;
  double sense = 1;

  // The fraction of the patch area, and of the (near-model) border, not facing along d by 2°.
  ExtrusionDirection Score(const V& d, double tilt_deg) const {
    const double margin = std::sin(2.0 * kPi / 180);
    ExtrusionDirection out{A(d), tilt_deg, 0, 0};
    for (std::size_t t = 0; t < face_normals.size(); ++t)
      if (sense * face_normals[t].dot(d) < margin) out.bad_area += face_areas[t];
    for (std::size_t j = 0; j < border_normals.size(); ++j)
      if (border_normals[j].dot(d) * sense <= 0) out.bad_border += border_weights[j];
    out.bad_area /= total_area;
    out.bad_border /= total_weight;
    return out;
  }
};

}  // namespace

Result<std::vector<ExtrusionDirection>> ExtrusionDirections(const ExtrusionInput& in,
                                                            const Vec3& plane_normal,
                                                            std::size_t count,
                                                            const std::optional<Vec3>& station) {
  if (!in.model.is_signed())
    return Status::BadInput(
        "close: the extruded cover needs a closed model (its distances are "
        "unsigned: " +
        std::to_string(in.model.unpaired_edges()) + " unpaired edges)");
  Scorer scorer;
  scorer.sense = Sense(in.side);
  V area = V::Zero(), centroid = V::Zero();
  for (const auto& t : in.patch.triangles) {
    const V a = E(in.patch.vertices[t[0]]);
    const V n = (E(in.patch.vertices[t[1]]) - a).cross(E(in.patch.vertices[t[2]]) - a);
    area += n / 2;
    centroid += n.norm() / 2 * (a + E(in.patch.vertices[t[1]]) + E(in.patch.vertices[t[2]])) / 3;
    scorer.face_areas.push_back(n.norm() / 2);
    scorer.face_normals.push_back(n.norm() > 0 ? V(n.normalized()) : V::Zero());
    scorer.total_area += n.norm() / 2;
  }
  const std::vector<double> w = BorderWeights(in);
  V mean = V::Zero();
  for (std::size_t j = 0; j < in.border.size(); ++j) {
    const DistanceModel::Nearest q = in.model.NearestPoint(in.patch.vertices[in.border[j]]);
    // A border vertex far from the model (an edge seen in front of what the scanner could not
    // see) says little about the model's side there.
    const double closeness = 1 / (1 + std::pow(q.distance / std::max(in.offset, 1e-9), 2));
    scorer.border_normals.push_back(E(q.normal));
    scorer.border_weights.push_back(w[j] * closeness);
    scorer.total_weight += w[j] * closeness;
    mean += w[j] * closeness * E(q.normal);
  }
  if (!(scorer.total_weight > 0) || !(scorer.total_area > 0))
    return Status::BadInput("close: the region's border or patch has no extent to extrude");
  // Removed: outward, along the model's normals; added: inward.
  mean *= scorer.sense;
  if (mean.norm() < 1e-6 * scorer.total_weight) mean = scorer.sense * area;
  const V base = mean.normalized();
  std::vector<ExtrusionDirection> candidates{scorer.Score(base, 0)};
  const V e1 = AnyNormal(base), e2 = base.cross(e1);
  for (const double tilt : {2.5, 5.0, 10.0, 15.0, 20.0, 30.0, 45.0})
    for (int k = 0; k < 8; ++k) {
      const double phi = k * kPi / 4, a = tilt * kPi / 180;
      const V d = std::cos(a) * base + std::sin(a) * (std::cos(phi) * e1 + std::sin(phi) * e2);
      candidates.push_back(scorer.Score(d.normalized(), tilt));
    }
  for (const V& d : {E(plane_normal), V(scorer.sense * area)})
    if (d.norm() > 0) {
      const double tilt = std::acos(std::clamp(d.normalized().dot(base), -1.0, 1.0)) * 180 / kPi;
      candidates.push_back(scorer.Score(d.normalized(), tilt));
    }
  // Those within 1 % of the fewest faults first, least tilted first (a scanned patch's noisy
  // normals are no reason to tilt further: each degree tilts the cover's unseen sides), then the
  // rest by their faults.
  const auto faults = [](const ExtrusionDirection& c) { return c.bad_area + c.bad_border; };
  double fewest = faults(candidates.front());
  for (const ExtrusionDirection& c : candidates)
    fewest = std::min(fewest, faults(c));
  std::stable_sort(candidates.begin(), candidates.end(),
                   [&](const ExtrusionDirection& a, const ExtrusionDirection& b) {
                     const bool good_a = faults(a) <= fewest + 0.01;
                     const bool good_b = faults(b) <= fewest + 0.01;
                     if (good_a != good_b) return good_a;
                     if (good_a || faults(a) == faults(b)) return a.tilt_deg < b.tilt_deg;
                     return faults(a) < faults(b);
                   });
  if (candidates.size() > count) candidates.resize(count);
  // Removed and seen from a station: towards it first (the header's space carving), then tilted
  // by 2.5° and 5° (the rays along a shadow line graze the edge that casts it).
  const V view = station ? V(E(*station) - centroid / scorer.total_area) : V::Zero();
  if (in.side == RegionSide::kRemoved && view.norm() > 0) {
    std::vector<ExtrusionDirection> seen;
    const V v = view.normalized(), f1 = AnyNormal(v), f2 = v.cross(f1);
    const double tilt = std::acos(std::clamp(v.dot(base), -1.0, 1.0)) * 180 / kPi;
    seen.push_back(scorer.Score(v, tilt));
    for (const double off : {2.5, 5.0})
      for (int k = 0; k < 8; ++k) {
        const double phi = k * kPi / 4, a = off * kPi / 180;
        const V d = std::cos(a) * v + std::sin(a) * (std::cos(phi) * f1 + std::sin(phi) * f2);
        seen.push_back(scorer.Score(d.normalized(), tilt));
      }
    candidates.insert(candidates.begin(), seen.begin(), seen.end());
  }
  return candidates;
}

Result<Extrusion> ExtrudeBorder(const ExtrusionInput& in, const Vec3& direction) {
  const V d = E(direction).normalized();
  const double sense = Sense(in.side);
  const double margin = std::max(in.offset / 100, 1e-6);
  V lo = E(in.patch.vertices.front()), hi = lo;
  double top = -std::numeric_limits<double>::infinity();
  for (const Vec3& p : in.patch.vertices) {
    lo = lo.cwiseMin(E(p));
    hi = hi.cwiseMax(E(p));
    top = std::max(top, E(p).dot(d));
  }
  const double bound = (hi - lo).norm();
  const std::size_t m = in.border.size();
  std::vector<double> push(m, 0);
  Extrusion out;
  for (std::size_t j = 0; j < m; ++j) {
    const V c = E(in.patch.vertices[in.border[j]]);
    // Sphere tracing: |∇K| ≤ 1, so sense·K cannot reach the margin before (margin − sense·K) on.
    double t = 0;
    for (int step = 0;; ++step) {
      const double k = sense * in.model.Distance(A(c + t * d));
      if (k >= margin) break;
      t += std::max(margin - k, 1e-3 * margin);
      if (t > bound || step > 10000)
        return Status::BadInput("close: border vertex " + std::to_string(j) + " at " + Where(c) +
                                " does not reach " + (sense > 0 ? "the outside" : "the inside") +
                                " of the model within " + std::to_string(bound) +
                                " m (the patch's size) along the extrusion direction " + Where(d) +
                                " (at " + std::to_string(t) + " m its distance to the model is " +
                                std::to_string(in.model.Distance(A(c + t * d))) + " m)");
    }
    push[j] = t;
    top = std::max(top, c.dot(d) + t);
  }
  const double cap = top + in.offset / 2 + in.offset;
  out.min_push = *std::min_element(push.begin(), push.end());
  out.max_push = *std::max_element(push.begin(), push.end());
  out.min_length = std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < m; ++j) {
    const V c = E(in.patch.vertices[in.border[j]]);
    const double length = cap - c.dot(d);
    out.f.push_back(A(c + length * d));
    out.min_length = std::min(out.min_length, length);
    out.max_length = std::max(out.max_length, length);
  }
  // The strip beyond the pushed loop must stay clear of the model: where it meets it, C would
  // reach another part of S. It is checked from a quarter of d beyond the pushed vertices: the
  // margin they are pushed to is small (a toe of earth a few centimetres above the model's base
  // must pass), and between two of them the strip may graze the surface it has just left.
  for (std::size_t j = 0; j < m; ++j) {
    const std::size_t n = (j + 1) % m;
    const double level = std::max(push[j], push[n]) + in.offset / 4;
    const V a = E(in.patch.vertices[in.border[j]]) + level * d;
    const V b = E(in.patch.vertices[in.border[n]]) + level * d;
    if (in.model.Intersects(A(a), A(b), out.f[n]) || in.model.Intersects(A(a), out.f[n], out.f[j]))
      return Status::BadInput("close: the extrusion along " + Where(d) +
                              " meets the model beyond the region's border near " +
                              Where((a + b) / 2));
  }
  return out;
}

Status CheckCapClear(const DistanceModel& model, const std::vector<Vec3>& f,
                     const std::vector<std::array<std::uint32_t, 3>>& cap) {
  for (const auto& t : cap)
    if (model.Intersects(f[t[0]], f[t[1]], f[t[2]]))
      return Status::BadInput("close: the extruded cover's cap meets the model near " +
                              Where((E(f[t[0]]) + E(f[t[1]]) + E(f[t[2]])) / 3));
  return Status::Ok();
}

}  // namespace asbuilt
