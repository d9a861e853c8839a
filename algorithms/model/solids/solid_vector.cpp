#include "algorithms/model/solids/solid_vector.hpp"

#include <algorithm>
#include <cstdio>

namespace asbuilt::solid_vector {

std::string Text(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.9g", value);
  return text;
}

double TwiceSignedArea(const std::vector<std::array<double, 2>>& polygon) {
  double sum = 0;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const auto& a = polygon[i];
    const auto& b = polygon[(i + 1) % polygon.size()];
    sum += a[0] * b[1] - a[1] * b[0];
  }
  return sum;
}

namespace {

using P2 = std::array<double, 2>;

double Orient(const P2& a, const P2& b, const P2& c) {
  return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

bool OnSegment(const P2& a, const P2& b, const P2& p) {
  return std::min(a[0], b[0]) <= p[0] && p[0] <= std::max(a[0], b[0]) &&
         std::min(a[1], b[1]) <= p[1] && p[1] <= std::max(a[1], b[1]);
}

// Whether closed segments ab and cd share a point (exact orientation signs).
bool SegmentsMeet(const P2& a, const P2& b, const P2& c, const P2& d) {
  const double o1 = Orient(a, b, c), o2 = Orient(a, b, d), o3 = Orient(c, d, a),
               o4 = Orient(c, d, b);
  if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0)))
    return true;
  return (o1 == 0 && OnSegment(a, b, c)) || (o2 == 0 && OnSegment(a, b, d)) ||
         (o3 == 0 && OnSegment(c, d, a)) || (o4 == 0 && OnSegment(c, d, b));
}

std::string Vertex(std::size_t i) {
  return "vertex " + std::to_string(i);
}

}  // namespace

std::string PolygonProblem(const std::vector<std::array<double, 2>>& polygon) {
  const std::size_t n = polygon.size();
  if (n < 3) return "the polygon has " + std::to_string(n) + " vertices (at least 3)";
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(polygon[i][0]) || !std::isfinite(polygon[i][1]))
      return "polygon " + Vertex(i) + " is not finite";
  }
  for (std::size_t i = 0; i < n; ++i) {
    const P2& a = polygon[i];
    const P2& b = polygon[(i + 1) % n];
    const P2& c = polygon[(i + 2) % n];
    if (a == b) return "polygon " + Vertex(i) + " repeats at " + Vertex((i + 1) % n);
    // b → c turning straight back along a → b: the outline overlaps itself.
    const double dot = (b[0] - a[0]) * (c[0] - b[0]) + (b[1] - a[1]) * (c[1] - b[1]);
    if (Orient(a, b, c) == 0 && dot < 0)
      return "polygon edges at " + Vertex((i + 1) % n) + " double back on each other";
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // adjacent through the closing edge
      if (SegmentsMeet(polygon[i], polygon[(i + 1) % n], polygon[j], polygon[(j + 1) % n]))
        return "the polygon is self-intersecting: edge " + std::to_string(i) + " (" + Vertex(i) +
               " to " + Vertex((i + 1) % n) + ") meets edge " + std::to_string(j) + " (" +
               Vertex(j) + " to " + Vertex((j + 1) % n) + ")";
    }
  }
  if (TwiceSignedArea(polygon) == 0) return "the polygon encloses no area";
  return "";
}

}  // namespace asbuilt::solid_vector
