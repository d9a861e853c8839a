#include "algorithms/update/discrete_contour.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <optional>
#include <span>
#include <unordered_map>
#include <unordered_set>

#include "storage/vec3.hpp"

namespace asbuilt {
namespace {

using vec3::Add;
using vec3::Cross;
using vec3::Dot;
using vec3::Norm;
using vec3::Scale;
using vec3::Sub;
// `d` projected into the plane of unit normal `n` (the seed's correction that turns the 2D
// contour's vectors into vectors of the vertex's tangent plane, §4.5 and Fig 4.6b).
Vec3 Tangent(const Vec3& d, const Vec3& n) {
  return Sub(d, Scale(n, Dot(d, n)));
}
std::optional<Vec3> Unit(const Vec3& a) {
  const double length = Norm(a);
  if (!(length > 1e-12)) return std::nullopt;
  return Scale(a, 1 / length);
}
std::uint64_t EdgeKey(std::uint32_t a, std::uint32_t b) {
  return (std::uint64_t{std::min(a, b)} << 32) | std::max(a, b);
}

// Vertex neighbours and incident triangles in compressed rows.
struct Adjacency {
  std::vector<std::uint32_t> offset, neighbour, tri_offset, tri;
  std::span<const std::uint32_t> Neighbours(std::uint32_t v) const {
    return {neighbour.data() + offset[v], offset[v + 1] - offset[v]};
  }
  std::span<const std::uint32_t> Triangles(std::uint32_t v) const {
    return {tri.data() + tri_offset[v], tri_offset[v + 1] - tri_offset[v]};
  }
  bool Adjacent(std::uint32_t a, std::uint32_t b) const {
    const auto n = Neighbours(a);
    return std::binary_search(n.begin(), n.end(), b);
  }
};

Adjacency BuildAdjacency(const TriangleMesh& mesh) {
  const std::size_t n = mesh.vertices.size();
  Adjacency adj;
  std::vector<std::vector<std::uint32_t>> lists(n);
  adj.tri_offset.assign(n + 1, 0);
  for (const auto& t : mesh.triangles)
    for (int c = 0; c < 3; ++c) {
      lists[t[c]].push_back(t[(c + 1) % 3]);
      lists[t[c]].push_back(t[(c + 2) % 3]);
      ++adj.tri_offset[t[c] + 1];
    }
  adj.offset.assign(n + 1, 0);
  for (std::size_t v = 0; v < n; ++v) {
    std::sort(lists[v].begin(), lists[v].end());
    lists[v].erase(std::unique(lists[v].begin(), lists[v].end()), lists[v].end());
    adj.offset[v + 1] = adj.offset[v] + static_cast<std::uint32_t>(lists[v].size());
  }
  adj.neighbour.reserve(adj.offset[n]);
  for (auto& l : lists) {
    adj.neighbour.insert(adj.neighbour.end(), l.begin(), l.end());
    std::vector<std::uint32_t>().swap(l);
  }
  for (std::size_t v = 0; v < n; ++v)
    adj.tri_offset[v + 1] += adj.tri_offset[v];
  adj.tri.resize(adj.tri_offset[n]);
  std::vector<std::uint32_t> fill(adj.tri_offset.begin(), adj.tri_offset.end() - 1);
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t)
    for (const std::uint32_t v : mesh.triangles[t])
      adj.tri[fill[v]++] = t;
  return adj;
}

// The triangle that traverses a → b in its winding (the region's side of a contour edge).
std::optional<std::uint32_t> LeftTriangle(const TriangleMesh& mesh, const Adjacency& adj,
                                          std::uint32_t a, std::uint32_t b) {
  for (const std::uint32_t t : adj.Triangles(a)) {
    const auto& c = mesh.triangles[t];
    for (int k = 0; k < 3; ++k)
      if (c[k] == a && c[(k + 1) % 3] == b) return t;
  }
  return std::nullopt;
}

// The shortest edge path a → b of at most `depth` edges, its inner vertices (empty when a and b
// are adjacent), through the vertices `only` marks when given; nullopt when there is none.
std::optional<std::vector<std::uint32_t>> ShortPath(const Adjacency& adj, std::uint32_t a,
                                                    std::uint32_t b, int depth,
                                                    const std::vector<char>* only) {
  std::unordered_map<std::uint32_t, std::uint32_t> parent{{a, a}};
  std::vector<std::uint32_t> frontier{a}, next;
  for (int d = 0; d < depth && !frontier.empty(); ++d) {
    next.clear();
    for (const std::uint32_t v : frontier)
      for (const std::uint32_t q : adj.Neighbours(v)) {
        if (q != b && only != nullptr && !(*only)[q]) continue;
        if (!parent.emplace(q, v).second) continue;
        if (q == b) {
          std::vector<std::uint32_t> path;
          for (std::uint32_t x = v; x != a; x = parent[x])
            path.push_back(x);
          std::reverse(path.begin(), path.end());
          return path;
        }
        next.push_back(q);
      }
    std::swap(frontier, next);
  }
  return std::nullopt;
}

// Lobregt & Viergever's resampling on the mesh. Their rules keep consecutive points between a
// shortest and a longest distance, removing a point where two come too close and inserting one
// where they lie too far apart; on a mesh whose points are its vertices both bounds are one
// edge: a point equal to its successor is removed, and two that are no longer neighbours get the
// vertices of the shortest edge path between them inserted, so the contour stays a closed edge
// path of the mesh (what tells the enclosed vertices). A vertex met twice (a spike a b a, or two
// fronts touching) cuts the shorter of the two loops it closes. Inserted points go through the
// pass band where a path that short exists (the contour stays on the changed surface). False when
// it cannot be done (a gap of more than 6 edges, or fewer than 3 points left).
bool Resample(const Adjacency& adj, const std::vector<char>& pass,
              std::vector<std::uint32_t>& contour) {
  std::vector<std::uint32_t> out;
  out.reserve(contour.size() * 2);
  for (std::size_t i = 0; i < contour.size(); ++i) {
    const std::uint32_t a = contour[i], b = contour[(i + 1) % contour.size()];
    out.push_back(a);
    if (a == b || adj.Adjacent(a, b)) continue;
    auto path = ShortPath(adj, a, b, 6, &pass);
    if (!path) path = ShortPath(adj, a, b, 6, nullptr);
    if (!path) return false;
    out.insert(out.end(), path->begin(), path->end());
  }
  for (bool cut = true; cut;) {
    cut = false;
    std::unordered_map<std::uint32_t, std::size_t> seen;
    for (std::size_t j = 0; j < out.size(); ++j) {
      const auto [it, fresh] = seen.emplace(out[j], j);
      if (fresh) continue;
      const std::size_t i = it->second, inner = j - i;
      if (inner <= out.size() - inner)
        out.erase(out.begin() + static_cast<std::ptrdiff_t>(i) + 1,
                  out.begin() + static_cast<std::ptrdiff_t>(j) + 1);
      else
        out = std::vector<std::uint32_t>(out.begin() + static_cast<std::ptrdiff_t>(i),
                                         out.begin() + static_cast<std::ptrdiff_t>(j));
      cut = true;
      break;
    }
  }
  if (out.size() < 3) return false;
  contour = std::move(out);
  return true;
}

// The initial contour: the longest border loop of the triangles with all three corners in the
// set, oriented as those triangles wind (the region on its left, seen from the normals' side).
std::vector<std::uint32_t> BorderLoop(const TriangleMesh& mesh, const Adjacency& adj,
                                      const std::vector<char>& in) {
  std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> next;
  auto inside = [&](std::uint32_t t) {
    const auto& c = mesh.triangles[t];
    return in[c[0]] && in[c[1]] && in[c[2]];
  };
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) {
    if (!inside(t)) continue;
    const auto& c = mesh.triangles[t];
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = c[k], b = c[(k + 1) % 3];
      const auto twin = LeftTriangle(mesh, adj, b, a);
      if (!twin || !inside(*twin)) next[a].push_back(b);
    }
  }
  std::vector<std::uint32_t> best;
  for (auto& [start, outs] : next) {
    while (!outs.empty()) {
      std::vector<std::uint32_t> loop{start};
      std::uint32_t v = outs.back();
      outs.pop_back();
      while (v != start) {
        loop.push_back(v);
        auto it = next.find(v);
        if (it == next.end() || it->second.empty()) break;
        const std::uint32_t w = it->second.back();
        it->second.pop_back();
        v = w;
      }
      if (v == start && loop.size() > best.size()) best = std::move(loop);
    }
  }
  return best;
}

constexpr std::size_t kCycleMemory = 8;
constexpr std::uint32_t kStallSteps = 20;

struct Evolution {
  std::vector<std::uint32_t> contour;
  std::uint32_t iterations = 0;
  bool converged = false;
};

// One step of every point (eqs 4.12–4.25); returns how many moved.
std::uint32_t Step(const SectorMesh& s, const Adjacency& adj, const ContourParams& p, double unit,
                   const std::vector<char>& pass, std::vector<std::uint32_t>& contour) {
  const std::size_t n = contour.size();
  const auto& x = s.mesh.vertices;
  std::vector<Vec3> r(n, Vec3{0, 0, 0});
  std::vector<double> kappa(n, 0);
  std::vector<char> valid(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t span = std::min<std::size_t>(p.span, (n - 1) / 2);
    const std::uint32_t prev = contour[(i + n - span) % n], at = contour[i],
                        next = contour[(i + span) % n];
    const Vec3& normal = s.normal[at];
    // d_{i−1} = p_i − p_{i−1}, d_i = p_{i+1} − p_i, projected into p_i's tangent plane.
    const auto d0 = Unit(Tangent(Sub(x[at], x[prev]), normal));
    const auto d1 = Unit(Tangent(Sub(x[next], x[at]), normal));
    if (!d0 || !d1) continue;
    const auto t = Unit(Add(*d1, *d0));  // eq 4.13
    if (!t) continue;
    // Eq 4.14 rotates t̂ a quarter turn in the plane; about n̂ this is n̂ × t̂, which points into
    // the region for a contour running counter-clockwise about n̂ (so β < 0 expands, §4.5).
    r[i] = Cross(normal, *t);
    const Vec3 g = Sub(*d1, *d0);  // g_i = d̂_i − d̂_{i−1}
    kappa[i] = Dot(g, r[i]);       // c_i = (g_i·r̂_i) r̂_i (eq 4.12); c_i·r̂_i its magnitude
    valid[i] = 1;
  }
  std::uint32_t moved = 0;
  std::vector<std::uint32_t> stepped = contour;
  std::vector<std::uint32_t> on_contour = contour;
  std::sort(on_contour.begin(), on_contour.end());
  for (std::size_t i = 0; i < n; ++i) {
    if (!valid[i]) continue;
    // Eq 4.15: f_in = (c·r̂) * h, the convolution Σ_j h_j κ_{i−j} over j = −1, 0, 1.
    const std::size_t span = std::min<std::size_t>(p.span, (n - 1) / 2);
    const double f_in = p.filter[0] * kappa[(i + span) % n] + p.filter[1] * kappa[i] +
                        p.filter[2] * kappa[(i + n - span) % n];
    const std::uint32_t at = contour[i];
    const double f_ex = ExternalForce(s.k[at], p);  // eq 4.19
    // Eqs 4.16, 4.20 and T = w_in F_in + w_ex F_ex (4.21); L&V's forces are in pixels, so F_in
    // is in mesh edge lengths (`unit`) as β is. T drives the velocity (v = T, Δt = 1), not the
    // acceleration, as the seed decides against 4.21–4.23's oscillation.
    const Vec3 total = Scale(r[i], p.w_in * unit * f_in + p.w_ex * p.beta * f_ex);
    // Eqs 4.24–4.25: the move vectors e_j = q_j − p_i in the tangent plane; μ the one closest
    // in direction to T; the move is taken when T's projection on it exceeds τ‖e_μ‖.
    double best = -1e300, best_length = 0;
    std::uint32_t target = at;
    for (const std::uint32_t q : adj.Neighbours(at)) {
      // A step onto another point of the contour would fold it onto itself (a slide along
      // it): those vertices are no move vectors. L&V remove points in the resampling only.
      if (std::binary_search(on_contour.begin(), on_contour.end(), q)) continue;
      const Vec3 e = Tangent(Sub(x[q], x[at]), s.normal[at]);
      // §4.5 wants the contour stopped where K ≈ 0; a pressure alone cannot hold a point there
      // against the internal force, which steps concave points on out over K = 0 vertices (a
      // fringe around the region), so a vertex outside the pass band is no outward move.
      if (p.hold_outside_pass_band && !pass[q] && Dot(e, r[i]) < 0) continue;
      const double length = Norm(e);
      if (!(length > 1e-12)) continue;
      const double along = Dot(total, e) / length;
      if (along > best) best = along, best_length = length, target = q;
    }
    if (target != at && best > p.tau * best_length) {
      stepped[i] = target;
      ++moved;
    }
  }
  contour = std::move(stepped);
  return moved;
}

Evolution Evolve(const SectorMesh& s, const Adjacency& adj, const ContourParams& p, double unit,
                 const std::vector<char>& pass, std::vector<std::uint32_t> contour) {
  Evolution e;
  // Points stepping out and back in where K falls off keep a contour moving in place: it stops
  // as "no point moved" would when it repeats one of its last few states, or when it has reached
  // no vertex it had not visited for kStallSteps steps.
  std::deque<std::vector<std::uint32_t>> recent;
  std::unordered_set<std::uint32_t> visited(contour.begin(), contour.end());
  std::uint32_t stalled = 0;
  for (; e.iterations < p.max_iterations; ++e.iterations) {
    std::vector<std::uint32_t> next = contour;
    const std::uint32_t moved = Step(s, adj, p, unit, pass, next);
    if (moved == 0) {
      e.converged = true;
      break;
    }
    if (!Resample(adj, pass, next)) break;  // the last good contour stays
    contour = std::move(next);
    bool reached = false;
    for (const std::uint32_t v : contour)
      reached |= visited.insert(v).second;
    stalled = reached ? 0 : stalled + 1;
    std::vector<std::uint32_t> now = contour;
    std::sort(now.begin(), now.end());
    if (stalled >= kStallSteps || std::find(recent.begin(), recent.end(), now) != recent.end()) {
      e.converged = true;
      ++e.iterations;
      break;
    }
    recent.push_back(std::move(now));
    if (recent.size() > kCycleMemory) recent.pop_front();
  }
  e.contour = std::move(contour);
  return e;
}

// The vertices the contour encloses: the triangles on its left, flooded up to its edges; their
// corners, less the contour's own points outside the pass band (f_ex < 0.5: the points the
// contour stopped on, where K has fallen back to ≈ 0).
std::vector<std::uint32_t> Enclosed(const SectorMesh& s, const Adjacency& adj,
                                    const ContourParams& p,
                                    const std::vector<std::uint32_t>& contour) {
  const auto& mesh = s.mesh;
  std::unordered_set<std::uint64_t> walls;
  const std::size_t n = contour.size();
  for (std::size_t i = 0; i < n; ++i)
    walls.insert(EdgeKey(contour[i], contour[(i + 1) % n]));
  std::vector<char> filled(mesh.triangles.size(), 0);
  std::deque<std::uint32_t> queue;
  for (std::size_t i = 0; i < n; ++i)
    if (const auto t = LeftTriangle(mesh, adj, contour[i], contour[(i + 1) % n]);
        t && !filled[*t]) {
      filled[*t] = 1;
      queue.push_back(*t);
    }
  std::unordered_set<std::uint32_t> vertices;
  while (!queue.empty()) {
    const std::uint32_t t = queue.front();
    queue.pop_front();
    const auto& c = mesh.triangles[t];
    for (int k = 0; k < 3; ++k) {
      vertices.insert(c[k]);
      const std::uint32_t a = c[k], b = c[(k + 1) % 3];
      if (walls.count(EdgeKey(a, b))) continue;
      for (const std::uint32_t u : adj.Triangles(a)) {
        if (filled[u]) continue;
        const auto& d = mesh.triangles[u];
        if (d[0] == b || d[1] == b || d[2] == b) {
          filled[u] = 1;
          queue.push_back(u);
        }
      }
    }
  }
  for (const std::uint32_t v : contour)
    if (ExternalForce(s.k[v], p) < 0.5) vertices.erase(v);
  std::vector<std::uint32_t> out(vertices.begin(), vertices.end());
  std::sort(out.begin(), out.end());
  return out;
}

void AssignIds(std::size_t vertices, Segmentation& seg) {
  seg.region.assign(vertices, 0);
  for (const SegmentedRegion& r : seg.regions)
    for (const std::uint32_t v : r.vertices) {
      if (seg.region[v] == 0)
        seg.region[v] = r.id;
      else
        ++seg.overlapping;
    }
}

}  // namespace

double ExternalForce(double k, const ContourParams& params) {
  const double ks = params.k_scale * std::abs(k);
  return 1 - 1 / (1 + std::pow(ks, params.alpha));  // eq 4.19
}

double ContourResolution(const TriangleMesh& mesh) {
  double sum = 0;
  std::uint64_t count = 0;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      sum += Norm(Sub(mesh.vertices[t[k]], mesh.vertices[t[(k + 1) % 3]]));
      ++count;
    }
  return count == 0 ? 0 : sum / static_cast<double>(count);
}

ContourParams ResolveParams(const TriangleMesh& mesh, ContourParams params) {
  // §4.5: K scaled so that 0..band maps onto 0..0.86 of eq 4.19 (the pass band of Fig 4.7a).
  if (params.k_scale == 0) params.k_scale = std::pow(0.86 / 0.14, 1 / params.alpha) / params.band;
  if (params.beta == 0) params.beta = -ContourResolution(mesh);  // §4.5: β = −resolution
  return params;
}

std::vector<std::vector<std::uint32_t>> ThresholdComponents(const SectorMesh& sector,
                                                            double threshold,
                                                            std::uint32_t min_vertices,
                                                            std::uint64_t* dropped) {
  const Adjacency adj = BuildAdjacency(sector.mesh);
  const std::size_t n = sector.size();
  std::vector<char> seen(n, 0);
  std::vector<std::vector<std::uint32_t>> components;
  std::uint64_t small = 0;
  for (std::uint32_t v = 0; v < n; ++v) {
    if (seen[v] || !(std::abs(sector.k[v]) > threshold)) continue;
    const bool positive = sector.k[v] > 0;
    std::vector<std::uint32_t> component{v};
    seen[v] = 1;
    for (std::size_t i = 0; i < component.size(); ++i)
      for (const std::uint32_t q : adj.Neighbours(component[i]))
        if (!seen[q] && std::abs(sector.k[q]) > threshold && (sector.k[q] > 0) == positive) {
          seen[q] = 1;
          component.push_back(q);
        }
    if (component.size() < min_vertices) {
      ++small;
      continue;
    }
    std::sort(component.begin(), component.end());
    components.push_back(std::move(component));
  }
  std::stable_sort(components.begin(), components.end(),
                   [](const auto& a, const auto& b) { return a.size() > b.size(); });
  if (dropped != nullptr) *dropped = small;
  return components;
}

Result<Segmentation> SegmentByThreshold(const SectorMesh& sector, double threshold,
                                        std::uint32_t min_vertices) {
  Segmentation seg;
  auto components = ThresholdComponents(sector, threshold, min_vertices, &seg.dropped_components);
  if (components.empty())
    return Status::BadInput("no vertex set of at least " + std::to_string(min_vertices) +
                            " connected vertices has |K| > " + std::to_string(threshold) + " m (" +
                            std::to_string(seg.dropped_components) + " smaller ones)");
  for (std::size_t i = 0; i < components.size(); ++i) {
    SegmentedRegion r;
    r.id = static_cast<std::uint32_t>(i + 1);
    r.vertices = std::move(components[i]);
    r.converged = true;
    seg.regions.push_back(std::move(r));
  }
  AssignIds(sector.size(), seg);
  return seg;
}

std::vector<std::uint32_t> VerticesInCells(const SectorMesh& sector, std::uint32_t scan,
                                           const CellRect& rect) {
  std::vector<std::uint32_t> out;
  for (std::uint32_t v = 0; v < sector.size(); ++v)
    if (sector.scan[v] == scan && rect.Contains(sector.cell[v])) out.push_back(v);
  return out;
}

Result<Segmentation> SegmentByContour(const SectorMesh& sector,
                                      const std::vector<std::vector<std::uint32_t>>& seeds,
                                      const ContourParams& given) {
  if (seeds.empty()) return Status::BadInput("no seed region to start a contour from");
  const ContourParams p = ResolveParams(sector.mesh, given);
  const double unit = -p.beta;  // the mesh's resolution: L&V's pixel
  const Adjacency adj = BuildAdjacency(sector.mesh);
  std::vector<char> pass(sector.size());
  for (std::size_t v = 0; v < sector.size(); ++v)
    pass[v] = ExternalForce(sector.k[v], p) >= 0.5;
  Segmentation seg;
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    const std::string name = "seed region " + std::to_string(i + 1);
    if (seeds[i].empty()) return Status::BadInput(name + " holds no mesh vertex of the sector");
    double max_abs = 0;
    for (const std::uint32_t v : seeds[i]) {
      if (v >= sector.size()) return Status::InvalidArgument(name + ": vertex past the sector");
      max_abs = std::max(max_abs, std::abs(sector.k[v]));
    }
    if (ExternalForce(max_abs, p) < 0.5)
      return Status::BadInput(name + " lies where K ≈ 0 (max |K| " + std::to_string(max_abs * 1e3) +
                              " mm, f_ex " + std::to_string(ExternalForce(max_abs, p)) +
                              " < 0.5): no changed surface to segment there");
    std::vector<char> in(sector.size(), 0);
    std::vector<std::uint32_t> ring(seeds[i]);
    for (const std::uint32_t v : ring)
      in[v] = 1;
    for (std::uint32_t k = 0; k < p.seed_rings; ++k) {
      std::vector<std::uint32_t> grown;
      for (const std::uint32_t v : ring)
        for (const std::uint32_t q : adj.Neighbours(v))
          if (!in[q]) in[q] = 1, grown.push_back(q);
      ring = std::move(grown);
    }
    std::vector<std::uint32_t> contour = BorderLoop(sector.mesh, adj, in);
    if (contour.size() < 3) return Status::BadInput(name + " spans no mesh triangle");
    Evolution e = Evolve(sector, adj, p, unit, pass, std::move(contour));
    SegmentedRegion r;
    r.id = static_cast<std::uint32_t>(i + 1);
    r.vertices = Enclosed(sector, adj, p, e.contour);
    r.iterations = e.iterations;
    r.converged = e.converged;
    r.contour_points = static_cast<std::uint32_t>(e.contour.size());
    if (r.vertices.empty()) return Status::BadInput(name + ": the contour encloses no vertex");
    seg.regions.push_back(std::move(r));
  }
  AssignIds(sector.size(), seg);
  return seg;
}

}  // namespace asbuilt
