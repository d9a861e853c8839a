#include "algorithms/model/construct/steel_frame.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "algorithms/vec3_eigen.hpp"

namespace asbuilt {
namespace {

using model_geometry::A;
using model_geometry::E;
using model_geometry::V;

constexpr double kDegree = std::numbers::pi / 180;

const SteelFeature& Steel(const FrameMember& m) {
  return std::get<SteelFeature>(m.feature->geometry);
}

bool Parallel(const SteelFeature& a, const SteelFeature& b) {
  const V da = (E(a.end) - E(a.start)).normalized(), db = (E(b.end) - E(b.start)).normalized();
  return std::abs(da.dot(db)) >= std::cos(kDegree);
}

}  // namespace

std::vector<SectionVote> FrameVotes(std::span<const FrameMember> members, std::size_t i) {
  const SteelFeature& sa = Steel(members[i]);
  const V a0 = E(sa.start), a1 = E(sa.end), d = (a1 - a0).normalized();
  const double half = 0.5 * std::max(sa.depth, sa.width), length = (a1 - a0).norm();
  std::vector<SectionVote> votes;
  for (std::size_t k = 0; k < members.size(); ++k) {
    if (k == i || members[k].weak || !Parallel(sa, Steel(members[k]))) continue;
    const SteelFeature& sm = Steel(members[k]);
    const V m0 = E(sm.start), m1 = E(sm.end), w = 0.5 * (m0 + m1) - a0;
    double f0 = (m0 - a0).dot(d), f1 = (m1 - a0).dot(d);
    if (f0 > f1) std::swap(f0, f1);
    if ((w - d * d.dot(w)).norm() < half && std::min(f1, length) - std::max(f0, 0.0) >= 0)
      continue;  // a view of the member itself
    votes.push_back({members[k].feature->standard.size, members[k].weight});
  }
  return votes;
}

Vec3 RowShift(std::span<const FrameMember> members, std::size_t i, double reach) {
  if (members[i].weak) return {0, 0, 0};
  const SteelFeature& sa = Steel(members[i]);
  const V a0 = E(sa.start), axis = (E(sa.end) - a0).normalized();
  const V up = E(sa.up).normalized(), side = axis.cross(up);
  V shift = V::Zero();
  for (const V& e : {up, side}) {
    const V f = axis.cross(e);                   // along the row
    std::vector<std::pair<double, double>> row;  // (v along the row, u along e) from a
    for (std::size_t k = 0; k < members.size(); ++k) {
      const FrameMember& b = members[k];
      if (k == i || b.weak || b.feature->standard.size != members[i].feature->standard.size ||
          !Parallel(sa, Steel(b)))
        continue;
      const V w = E(Steel(b).start) - a0;
      if (std::abs(w.dot(e)) <= 2 * reach) row.emplace_back(w.dot(f), w.dot(e));
    }
    if (row.size() < 2) continue;
    // Theil–Sen: the median of the pairs' slopes, the median intercept (a member off its row
    // within reach of it does not tilt the line).
    std::vector<double> slopes, intercepts;
    for (std::size_t p = 0; p < row.size(); ++p)
      for (std::size_t q = p + 1; q < row.size(); ++q)
        if (std::abs(row[q].first - row[p].first) > 1e-6)
          slopes.push_back((row[q].second - row[p].second) / (row[q].first - row[p].first));
    if (slopes.empty()) continue;
    std::nth_element(slopes.begin(), slopes.begin() + slopes.size() / 2, slopes.end());
    const double beta = slopes[slopes.size() / 2];
    for (const auto& [v, u] : row)
      intercepts.push_back(u - beta * v);
    std::nth_element(intercepts.begin(), intercepts.begin() + intercepts.size() / 2,
                     intercepts.end());
    const double alpha = intercepts[intercepts.size() / 2];
    const auto on = std::count_if(row.begin(), row.end(), [&](const auto& p) {
      return std::abs(p.second - alpha - beta * p.first) <= 0.002;
    });
    // u = α at v = 0: the member's offset from the line along e.
    if (on < 2 || std::abs(alpha) < 0.002 || std::abs(alpha) > reach) continue;
    shift += alpha * e;
  }
  return A(shift);
}

}  // namespace asbuilt
