#include "algorithms/model/construct/outline.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "algorithms/vec3_eigen.hpp"

namespace asbuilt {
namespace {

using model_geometry::A;
using model_geometry::E;
using model_geometry::V;

using Lines = std::vector<std::vector<Vec3>>;
constexpr double kTau = 2 * std::numbers::pi;

std::vector<Vec3> Circle(const V& centre, const V& axis, double radius, int segments) {
  const V u = axis.unitOrthogonal(), v = axis.normalized().cross(u);
  std::vector<Vec3> circle;
  for (int i = 0; i <= segments; ++i) {
    const double a = kTau * i / segments;
    circle.push_back(A(centre + radius * (std::cos(a) * u + std::sin(a) * v)));
  }
  return circle;
}

// A cylinder or frustum from a (radius ra) to b (radius rb): end circles and four generators.
void Tube(Lines& lines, const V& a, const V& b, double ra, double rb, int segments) {
  const V axis = (b - a).normalized();
  lines.push_back(Circle(a, axis, ra, segments));
  lines.push_back(Circle(b, axis, rb, segments));
  const V u = axis.unitOrthogonal(), v = axis.cross(u);
  for (const V& d : {u, v, V(-u), V(-v)})
    lines.push_back({A(a + ra * d), A(b + rb * d)});
}

struct Outline {
  int segments;
  Lines operator()(const PipeFeature& p) const {
    Lines lines;
    Tube(lines, E(p.start), E(p.end), 0.5 * p.outer_diameter, 0.5 * p.outer_diameter, segments);
    return lines;
  }
  Lines operator()(const ElbowFeature& e) const {
    Lines lines;
    const V n = E(e.normal).normalized(), d0 = E(e.start_dir).normalized(), c = E(e.centre);
    const double r = 0.5 * e.outer_diameter;
    std::vector<Vec3> inner, centre_line, outer;
    for (int i = 0; i <= segments; ++i) {
      const V d = Eigen::AngleAxisd(e.angle * i / segments, n) * d0;
      inner.push_back(A(c + (e.bend_radius - r) * d));
      centre_line.push_back(A(c + e.bend_radius * d));
      outer.push_back(A(c + (e.bend_radius + r) * d));
    }
    const V d1 = Eigen::AngleAxisd(e.angle, n) * d0;
    lines.push_back(Circle(c + e.bend_radius * d0, n.cross(d0), r, segments));
    lines.push_back(Circle(c + e.bend_radius * d1, n.cross(d1), r, segments));
    lines.push_back(inner);
    lines.push_back(outer);
    return lines;
  }
  Lines operator()(const TeeFeature& t) const {
    Lines lines;
    Tube(lines, E(t.run_start), E(t.run_end), 0.5 * t.run_diameter, 0.5 * t.run_diameter, segments);
    const V up = (E(t.branch_end) - E(t.branch_origin)).normalized();
    Tube(lines, E(t.branch_origin) + 0.5 * t.run_diameter * up, E(t.branch_end),
         0.5 * t.branch_diameter, 0.5 * t.branch_diameter, segments);
    return lines;
  }
  Lines operator()(const ReducerFeature& r) const {
    Lines lines;
    Tube(lines, E(r.start), E(r.end) + r.eccentric_offset * E(r.offset_dir), 0.5 * r.start_diameter,
         0.5 * r.end_diameter, segments);
    return lines;
  }
  Lines operator()(const CapFeature& cap) const {
    Lines lines;
    const V d = E(cap.direction).normalized();
    Tube(lines, E(cap.base), E(cap.base) + cap.height * d, 0.5 * cap.outer_diameter,
         0.1 * cap.outer_diameter, segments);
    return lines;
  }
  Lines operator()(const FlangeFeature& f) const {
    Lines lines;
    const V d = E(f.direction).normalized();
    Tube(lines, E(f.face), E(f.face) + f.thickness * d, 0.5 * f.outer_diameter,
         0.5 * f.outer_diameter, segments);
    return lines;
  }
  Lines operator()(const SteelFeature& s) const {
    if (s.kind == SectionKind::kRoundBar) {  // drawn as a pipe is
      Lines lines;
      Tube(lines, E(s.start), E(s.end), 0.5 * s.depth, 0.5 * s.depth, segments);
      return lines;
    }
    const V a = E(s.start), b = E(s.end), axis = (b - a).normalized();
    const V up = E(s.up).normalized(), side = axis.cross(up);
    const double h = 0.5 * s.depth, w = 0.5 * s.width;
    // The section's bounding rectangle at both ends and its four long edges.
    const V corners[4] = {h * up + w * side, h * up - w * side, -h * up - w * side,
                          -h * up + w * side};
    Lines lines(2);
    for (int k = 0; k <= 4; ++k) {
      lines[0].push_back(A(a + corners[k % 4]));
      lines[1].push_back(A(b + corners[k % 4]));
    }
    for (const V& c : corners)
      lines.push_back({A(a + c), A(b + c)});
    return lines;
  }
  Lines operator()(const BallFeature& b) const {
    Lines lines;
    for (int k = 0; k < 3; ++k)
      lines.push_back(Circle(E(b.centre), V::Unit(k), b.radius, segments));
    return lines;
  }
  Lines operator()(const PrismFeature& p) const {
    const V n = E(p.normal).normalized(), u = E(p.u_axis).normalized(), v = n.cross(u);
    const V o = E(p.origin), top = p.thickness * n;
    Lines lines(2);
    for (std::size_t i = 0; i <= p.polygon.size() && !p.polygon.empty(); ++i) {
      const auto& q = p.polygon[i % p.polygon.size()];
      const V base = o + q[0] * u + q[1] * v;
      lines[0].push_back(A(base));
      lines[1].push_back(A(base + top));
      if (i < p.polygon.size()) lines.push_back({A(base), A(base + top)});
    }
    return lines;
  }
  Lines operator()(const BoxFeature& b) const {
    const V x = E(b.x_axis).normalized(), y = E(b.y_axis).normalized(), z = x.cross(y);
    const V c = E(b.centre), hx = 0.5 * b.size[0] * x, hy = 0.5 * b.size[1] * y,
            hz = 0.5 * b.size[2] * z;
    auto corner = [&](int i) {
      return A(c + (i & 1 ? hx : V(-hx)) + (i & 2 ? hy : V(-hy)) + (i & 4 ? hz : V(-hz)));
    };
    Lines lines;
    for (int i = 0; i < 8; ++i)
      for (int bit : {1, 2, 4})
        if (!(i & bit)) lines.push_back({corner(i), corner(i | bit)});
    return lines;
  }
  Lines operator()(const BooleanFeature&) const { return {}; }  // its operands are drawn
};

}  // namespace

std::vector<std::vector<Vec3>> FeatureOutline(const Feature& feature, int segments) {
  return std::visit(Outline{segments}, feature.geometry);
}

}  // namespace asbuilt
