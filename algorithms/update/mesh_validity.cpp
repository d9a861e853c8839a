// Seed 001 §3.2.2.2 and Fig 3.3: the regular-mesh checks. Edges are found by sorting the triangles'
// directed edges by their undirected key; vertex fans by joining the corners at a vertex across
// the edges two triangles share (a manifold vertex has one fan); intersections by CGAL's box
// intersection over the triangles' boxes, then exact predicates per candidate pair, the shared
// corners handled as CGAL PMP's self_intersections does (CGAL 5.5's PMP needs a polygon mesh, and
// a mesh with pathologies need not be one, so its test is applied here to the triangle soup).
#include "algorithms/update/mesh_validity.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/box_intersection_d.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

namespace asbuilt {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;

constexpr std::array<std::string_view, kMeshPathologyCount> kNames = {
    "unreferenced vertices", "dangling edges",      "gaps",
    "self-intersections",    "dangling sections",   "inconsistent orientation",
    "inward orientation",    "degenerate triangles"};
constexpr std::array<std::string_view, kMeshPathologyCount> kKeys = {
    "unreferenced_vertices", "dangling_edges",      "gaps",
    "self_intersections",    "dangling_sections",   "inconsistent_orientation",
    "inward_orientation",    "degenerate_triangles"};

class DisjointSets {
 public:
  explicit DisjointSets(std::size_t n) : parent_(n) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  std::size_t Find(std::size_t x) {
    while (parent_[x] != x)
      x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  void Join(std::size_t a, std::size_t b) { parent_[Find(a)] = Find(b); }

 private:
  std::vector<std::size_t> parent_;
};

// A directed edge of a triangle, keyed by its undirected vertex pair.
struct HalfEdge {
  std::uint32_t lo, hi;  // lo < hi
  std::uint32_t triangle;
  bool forward;  // the triangle goes lo → hi
};

struct Context {
  const TriangleMesh& mesh;
  std::size_t max_examples;
  MeshValidityReport& report;
  std::vector<char> degenerate;  // per triangle

  PathologyFinding& Of(MeshPathology p) { return report.findings[static_cast<int>(p)]; }
  Vec3 Centroid(std::uint32_t t) const {
    const auto& tri = mesh.triangles[t];
    Vec3 c{};
    for (std::uint32_t v : tri)
      for (int k = 0; k < 3; ++k)
        c[k] += mesh.vertices[v][k] / 3;
    return c;
  }
  Vec3 Midpoint(std::uint32_t a, std::uint32_t b) const {
    const Vec3& p = mesh.vertices[a];
    const Vec3& q = mesh.vertices[b];
    return {(p[0] + q[0]) / 2, (p[1] + q[1]) / 2, (p[2] + q[2]) / 2};
  }
  // Counts one element of `p` and keeps it as an example while there is room.
  void Add(MeshPathology p, MeshExample example) {
    PathologyFinding& f = Of(p);
    ++f.count;
    if (f.examples.size() < max_examples) f.examples.push_back(std::move(example));
  }
};

Point ToPoint(const Vec3& v) {
  return {v[0], v[1], v[2]};
}

void FindDegenerate(Context& c) {
  const TriangleMesh& m = c.mesh;
  c.degenerate.assign(m.triangles.size(), 0);
  for (std::uint32_t t = 0; t < m.triangles.size(); ++t) {
    const auto& [a, b, d] = m.triangles[t];
    const bool repeated = a == b || b == d || a == d;
    if (repeated ||
        CGAL::collinear(ToPoint(m.vertices[a]), ToPoint(m.vertices[b]), ToPoint(m.vertices[d]))) {
      c.degenerate[t] = 1;
      c.Add(MeshPathology::kDegenerateTriangles, {{a, b, d}, {t}, c.Centroid(t)});
    }
  }
}

void FindUnreferenced(Context& c) {
  std::vector<char> used(c.mesh.vertices.size(), 0);
  for (const auto& tri : c.mesh.triangles)
    for (std::uint32_t v : tri)
      used[v] = 1;
  for (std::uint32_t v = 0; v < used.size(); ++v)
    if (!used[v]) c.Add(MeshPathology::kUnreferencedVertices, {{v}, {}, c.mesh.vertices[v]});
}

std::vector<HalfEdge> SortedHalfEdges(const Context& c, bool degenerate) {
  std::vector<HalfEdge> edges;
  for (std::uint32_t t = 0; t < c.mesh.triangles.size(); ++t) {
    if (static_cast<bool>(c.degenerate[t]) != degenerate) continue;
    const auto& tri = c.mesh.triangles[t];
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = tri[k], b = tri[(k + 1) % 3];
      if (a == b) continue;
      edges.push_back({std::min(a, b), std::max(a, b), t, a < b});
    }
  }
  std::sort(edges.begin(), edges.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return std::tie(x.lo, x.hi, x.triangle) < std::tie(y.lo, y.hi, y.triangle);
  });
  return edges;
}

int CornerOf(const std::array<std::uint32_t, 3>& tri, std::uint32_t v) {
  return tri[0] == v ? 0 : tri[1] == v ? 1 : 2;
}

// Vertex fans: a vertex whose corners fall into several fans joins sections at a point (two
// shells touching at a vertex, a cone of triangles); those on a non-manifold edge are counted
// with that edge already.
void FindNonManifoldVertices(Context& c, DisjointSets& corners,
                             const std::vector<char>& on_non_manifold) {
  const TriangleMesh& m = c.mesh;
  std::vector<std::vector<std::size_t>> fans(m.vertices.size());
  for (std::uint32_t t = 0; t < m.triangles.size(); ++t) {
    if (c.degenerate[t]) continue;
    for (int k = 0; k < 3; ++k)
      fans[m.triangles[t][k]].push_back(corners.Find(t * 3 + k));
  }
  for (std::uint32_t v = 0; v < m.vertices.size(); ++v) {
    std::vector<std::size_t>& roots = fans[v];
    std::sort(roots.begin(), roots.end());
    roots.erase(std::unique(roots.begin(), roots.end()), roots.end());
    if (roots.size() > 1 && !on_non_manifold[v])
      c.Add(MeshPathology::kDanglingSections, {{v}, {}, m.vertices[v]});
  }
}

// Dangling edges: a degenerate triangle's edges are segments, not faces, unless a face has them.
void FindDanglingEdges(Context& c,
                       std::vector<std::pair<std::uint32_t, std::uint32_t>> real_edges) {
  std::sort(real_edges.begin(), real_edges.end());
  const std::vector<HalfEdge> segments = SortedHalfEdges(c, true);
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const HalfEdge& e = segments[i];
    if (i > 0 && segments[i - 1].lo == e.lo && segments[i - 1].hi == e.hi) continue;
    if (std::binary_search(real_edges.begin(), real_edges.end(), std::pair{e.lo, e.hi})) continue;
    c.Add(MeshPathology::kDanglingEdges, {{e.lo, e.hi}, {e.triangle}, c.Midpoint(e.lo, e.hi)});
  }
}

// Border, non-manifold and same-direction edges; the fans at each vertex; the shells; dangling
// edges (those of degenerate triangles that no real face has).
void FindEdgeProblems(Context& c, DisjointSets& shells) {
  const TriangleMesh& m = c.mesh;
  const std::vector<HalfEdge> edges = SortedHalfEdges(c, false);
  DisjointSets corners(m.triangles.size() * 3);
  DisjointSets border_graph(m.vertices.size());
  std::vector<char> on_border(m.vertices.size(), 0), on_non_manifold(m.vertices.size(), 0);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> real_edges;
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi)
      ++j;
    const std::uint32_t a = edges[i].lo, b = edges[i].hi;
    real_edges.emplace_back(a, b);
    for (std::size_t k = i + 1; k < j; ++k)
      shells.Join(edges[i].triangle, edges[k].triangle);
    const std::size_t uses = j - i;
    MeshExample example{{a, b}, {}, c.Midpoint(a, b)};
    for (std::size_t k = i; k < j; ++k)
      example.triangles.push_back(edges[k].triangle);
    if (uses == 1) {
      c.Add(MeshPathology::kGaps, std::move(example));
      border_graph.Join(a, b);
      on_border[a] = on_border[b] = 1;
    } else if (uses > 2) {
      c.Add(MeshPathology::kDanglingSections, std::move(example));
      on_non_manifold[a] = on_non_manifold[b] = 1;
    } else {
      const HalfEdge& e = edges[i];
      const HalfEdge& f = edges[i + 1];
      if (e.forward == f.forward) c.Add(MeshPathology::kInconsistentOrientation, example);
      for (std::uint32_t v : {a, b})
        corners.Join(e.triangle * 3 + CornerOf(m.triangles[e.triangle], v),
                     f.triangle * 3 + CornerOf(m.triangles[f.triangle], v));
    }
    i = j;
  }
  c.report.edges = real_edges.size();
  // Border loops: connected components of the border edges' graph.
  PathologyFinding& gaps = c.Of(MeshPathology::kGaps);
  for (std::uint32_t v = 0; v < m.vertices.size(); ++v)
    if (on_border[v] && border_graph.Find(v) == v) ++gaps.loops;
  FindNonManifoldVertices(c, corners, on_non_manifold);
  FindDanglingEdges(c, std::move(real_edges));
}

double TriangleVolume(const TriangleMesh& m, std::uint32_t t) {
  const Vec3& a = m.vertices[m.triangles[t][0]];
  const Vec3& b = m.vertices[m.triangles[t][1]];
  const Vec3& d = m.vertices[m.triangles[t][2]];
  return (a[0] * (b[1] * d[2] - b[2] * d[1]) - a[1] * (b[0] * d[2] - b[2] * d[0]) +
          a[2] * (b[0] * d[1] - b[1] * d[0])) /
         6;
}

// Each shell's signed volume, judged only where the shell is closed and consistently oriented
// (elsewhere the sign means nothing). A cavity (an inner shell wound inward) is reported too: the
// check is per shell, not of the nesting.
void FindInward(Context& c, DisjointSets& shells) {
  const TriangleMesh& m = c.mesh;
  const bool judged = c.Of(MeshPathology::kGaps).count == 0 &&
                      c.Of(MeshPathology::kDanglingSections).count == 0 &&
                      c.Of(MeshPathology::kInconsistentOrientation).count == 0;
  std::vector<double> volume(m.triangles.size(), 0);
  std::vector<std::uint32_t> first(m.triangles.size(), UINT32_MAX);
  for (std::uint32_t t = 0; t < m.triangles.size(); ++t) {
    if (c.degenerate[t]) continue;
    const std::size_t root = shells.Find(t);
    const double v = TriangleVolume(m, t);
    volume[root] += v;
    c.report.signed_volume += v;
    if (first[root] == UINT32_MAX) {
      first[root] = t;
      ++c.report.shells;
    }
  }
  if (!judged) return;
  for (std::uint32_t t = 0; t < m.triangles.size(); ++t)
    if (!c.degenerate[t] && shells.Find(t) == t && !(volume[t] > 0))
      c.Add(MeshPathology::kInwardOrientation, {{}, {first[t]}, c.Centroid(first[t])});
}

// Whether triangles s and t (non-degenerate, distinct) meet other than in the corners they share.
bool Intersect(const TriangleMesh& m, std::uint32_t s, std::uint32_t t) {
  const auto& a = m.triangles[s];
  const auto& b = m.triangles[t];
  int shared = 0;
  int ia = -1, ib = -1;  // a shared corner's position in a and in b
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (a[i] == b[j]) {
        ++shared;
        ia = i;
        ib = j;
      }
  auto P = [&m](std::uint32_t v) { return ToPoint(m.vertices[v]); };
  const Kernel::Triangle_3 ta(P(a[0]), P(a[1]), P(a[2])), tb(P(b[0]), P(b[1]), P(b[2]));
  if (shared == 0) return CGAL::do_intersect(ta, tb);
  if (shared == 3) return true;  // a duplicate face
  if (shared == 2) {
    // The edge p q is shared; the faces overlap when the third corners r, s are coplanar with it
    // and on the same side.
    std::uint32_t r = 0, q2 = 0;
    for (std::uint32_t v : a)
      if (std::find(b.begin(), b.end(), v) == b.end()) r = v;
    for (std::uint32_t v : b)
      if (std::find(a.begin(), a.end(), v) == a.end()) q2 = v;
    std::uint32_t p = UINT32_MAX, q = UINT32_MAX;
    for (std::uint32_t v : a)
      if (v != r) (p == UINT32_MAX ? p : q) = v;
    return CGAL::orientation(P(p), P(q), P(r), P(q2)) == CGAL::COPLANAR &&
           CGAL::coplanar_orientation(P(p), P(q), P(r), P(q2)) == CGAL::POSITIVE;
  }
  // One shared corner: they meet elsewhere when an opposite edge reaches the other triangle.
  const Kernel::Segment_3 ea(P(a[(ia + 1) % 3]), P(a[(ia + 2) % 3]));
  const Kernel::Segment_3 eb(P(b[(ib + 1) % 3]), P(b[(ib + 2) % 3]));
  return CGAL::do_intersect(ea, tb) || CGAL::do_intersect(eb, ta);
}

// A fixed rotation about a generic axis (0.48, 0.6, 0.64) by 0.7 rad (Rodrigues): no plane a
// model is made of (axis-aligned, at 45°, ...) stays normal to a coordinate axis under it.
constexpr double kAxis[3] = {0.48, 0.6, 0.64};
std::array<double, 9> GenericRotation() {
  const double c = std::cos(0.7), s = std::sin(0.7), t = 1 - c;
  const double x = kAxis[0], y = kAxis[1], z = kAxis[2];
  return {t * x * x + c,     t * x * y - s * z, t * x * z + s * y, t * x * y + s * z, t * y * y + c,
          t * y * z - s * x, t * x * z - s * y, t * y * z + s * x, t * z * z + c};
}

void FindSelfIntersections(Context& c) {
  using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, std::uint32_t,
                                                        CGAL::Box_intersection_d::ID_EXPLICIT>;
  const TriangleMesh& m = c.mesh;
  // The candidate pairs come from boxes of the triangles turned by a generic rotation, not of the
  // triangles as they are. The triangles of an axis-aligned face (a box-like model re-meshed,
  // §4.4) all share one coordinate, and CGAL's segment tree cannot split points of equal
  // coordinate: it falls back to a two-way scan of the whole face ("unable to split points",
  // Box_intersection_d/segment_tree.h), ~n^1.5 along a face of n triangles. Turned, no face is
  // axis-aligned. Two triangles that meet meet when turned, so their turned boxes overlap; each
  // box is widened by the rotation's rounding (a few units in the last place of the largest
  // coordinate) so that none is lost to it. The exact tests below run on the coordinates as they
  // are, so the pairs found are the same.
  const std::array<double, 9> r = GenericRotation();
  std::vector<std::array<double, 3>> turned(m.vertices.size());
  double largest = 0;
  for (std::size_t v = 0; v < m.vertices.size(); ++v) {
    const auto& p = m.vertices[v];
    for (int a = 0; a < 3; ++a) {
      turned[v][a] = r[3 * a] * p[0] + r[3 * a + 1] * p[1] + r[3 * a + 2] * p[2];
      largest = std::max({largest, std::abs(p[a]), std::abs(turned[v][a])});
    }
  }
  const double slack = 16 * std::numeric_limits<double>::epsilon() * largest;
  std::vector<Box> boxes;
  boxes.reserve(m.triangles.size());
  for (std::uint32_t t = 0; t < m.triangles.size(); ++t) {
    if (c.degenerate[t]) continue;
    const auto& tri = m.triangles[t];
    double lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min({turned[tri[0]][a], turned[tri[1]][a], turned[tri[2]][a]}) - slack;
      hi[a] = std::max({turned[tri[0]][a], turned[tri[1]][a], turned[tri[2]][a]}) + slack;
    }
    boxes.emplace_back(CGAL::Bbox_3(lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]), t);
  }
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  CGAL::box_self_intersection_d(boxes.begin(), boxes.end(), [&](const Box& x, const Box& y) {
    if (Intersect(m, x.info(), y.info()))
      pairs.emplace_back(std::min(x.info(), y.info()), std::max(x.info(), y.info()));
  });
  std::sort(pairs.begin(), pairs.end());
  for (const auto& [s, t] : pairs)
    c.Add(MeshPathology::kSelfIntersections, {{}, {s, t}, c.Centroid(s)});
}

}  // namespace

std::string_view MeshPathologyName(MeshPathology pathology) {
  return kNames[static_cast<int>(pathology)];
}

std::string_view MeshPathologyKey(MeshPathology pathology) {
  return kKeys[static_cast<int>(pathology)];
}

bool MeshValidityReport::Valid() const {
  return std::all_of(findings.begin(), findings.end(),
                     [](const PathologyFinding& f) { return f.count == 0; });
}

std::string MeshValidityReport::Summary() const {
  static constexpr std::array<std::string_view, kMeshPathologyCount> kUnits = {
      "vertices",          "edges", "border edges", "triangle pairs",
      "edges or vertices", "edges", "shells",       "triangles"};
  std::string text;
  for (const PathologyFinding& f : findings) {
    if (f.count == 0) continue;
    const int i = static_cast<int>(f.pathology);
    if (!text.empty()) text += "; ";
    text += std::string(kNames[i]) + ": " + std::to_string(f.count) + " " + std::string(kUnits[i]);
    if (f.pathology == MeshPathology::kGaps)
      text += " in " + std::to_string(f.loops) + (f.loops == 1 ? " loop" : " loops");
  }
  return text.empty() ? "valid" : text;
}

Result<MeshValidityReport> CheckMeshValidity(const TriangleMesh& mesh,
                                             const MeshValidityOptions& options) {
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    for (double x : mesh.vertices[v])
      if (!std::isfinite(x))
        return Status::InvalidArgument("mesh vertex " + std::to_string(v) + " is not finite");
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (std::uint32_t v : mesh.triangles[t])
      if (v >= mesh.vertices.size())
        return Status::InvalidArgument("mesh triangle " + std::to_string(t) + " refers to vertex " +
                                       std::to_string(v) + " of " +
                                       std::to_string(mesh.vertices.size()));
  MeshValidityReport report;
  report.vertices = mesh.vertices.size();
  report.triangles = mesh.triangles.size();
  for (int i = 0; i < kMeshPathologyCount; ++i)
    report.findings[i].pathology = static_cast<MeshPathology>(i);
  Context c{mesh, static_cast<std::size_t>(std::max(0, options.max_examples)), report, {}};
  FindDegenerate(c);
  FindUnreferenced(c);
  DisjointSets shells(mesh.triangles.size());
  FindEdgeProblems(c, shells);
  FindInward(c, shells);
  FindSelfIntersections(c);
  return report;
}

}  // namespace asbuilt
