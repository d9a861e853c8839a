// Seed 001 §4.6 feature formation. The patch is cleaned as a polygon soup (CGAL PMP: duplicate
// points and faces merged, degenerate faces dropped, orientation made consistent, non-manifold
// vertices split), its largest edge-connected piece kept, its openings found (§4.6.1) and all but
// the boundary filled (triangulate_refine_and_fair_hole, Liepa 2003); then the cover (§4.6.2) and
// the strip (§4.6.3) are built from the boundary, vertex to vertex, and G* is checked.
#include "algorithms/update/region_closing.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <list>
#include <map>
#include <numbers>
#include <numeric>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "algorithms/update/mesh_measures.hpp"
#include "algorithms/update/mesh_validity.hpp"
#include "algorithms/update/region_extrusion.hpp"
#include "algorithms/vec3_eigen.hpp"

namespace asbuilt {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using VertexIndex = Mesh::Vertex_index;
using FaceIndex = Mesh::Face_index;
using HalfedgeIndex = Mesh::Halfedge_index;
namespace PMP = CGAL::Polygon_mesh_processing;
using model_geometry::A;
using model_geometry::E;
using model_geometry::V;

using Polygon = std::vector<std::size_t>;

std::string Count(std::uint64_t n, const char* what) {
  return std::to_string(n) + " " + what;
}

// The patch as a soup, cleaned: duplicate points merged, faces repeating a corner or with
// collinear corners dropped, duplicate faces merged, unused points removed — all counted.
Status CleanSoup(const TriangleMesh& patch, std::vector<Point>& points,
                 std::vector<Polygon>& polygons, CloseReport& report) {
  for (std::size_t i = 0; i < patch.vertices.size(); ++i) {
    const Vec3& v = patch.vertices[i];
    if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
      return Status::BadInput("close: patch vertex " + std::to_string(i) + " is not finite");
    points.emplace_back(v[0], v[1], v[2]);
  }
  for (std::size_t t = 0; t < patch.triangles.size(); ++t) {
    const auto& tri = patch.triangles[t];
    for (std::uint32_t k : tri)
      if (k >= patch.vertices.size())
        return Status::BadInput("close: patch triangle " + std::to_string(t) + " names vertex " +
                                std::to_string(k) + " of " + std::to_string(patch.vertices.size()));
    polygons.push_back({tri[0], tri[1], tri[2]});
  }
  const std::size_t points_in = points.size(), polygons_in = polygons.size();
  PMP::merge_duplicate_points_in_polygon_soup(points, polygons);
  const auto degenerate = [&points](const Polygon& p) {
    return p[0] == p[1] || p[1] == p[2] || p[0] == p[2] ||
           CGAL::collinear(points[p[0]], points[p[1]], points[p[2]]);
  };
  polygons.erase(std::remove_if(polygons.begin(), polygons.end(), degenerate), polygons.end());
  if (polygons.empty())
    return Status::BadInput("close: the patch is degenerate: none of its " +
                            Count(polygons_in, "triangles") +
                            " has an area (repeated or collinear corners: a line or a point)");
  PMP::merge_duplicate_polygons_in_polygon_soup(points, polygons);
  report.degenerate_dropped = polygons_in - polygons.size();
  PMP::remove_isolated_points_in_polygon_soup(points, polygons);
  report.vertices_merged = points_in - points.size();
  return Status::Ok();
}

// Σ (b − a) × (c − a) / 2 over the triangles: the area vector, whose direction is the patch's
// prevailing normal.
V AreaVector(const TriangleMesh& mesh) {
  V sum = V::Zero();
  for (const auto& t : mesh.triangles) {
    const V a = E(mesh.vertices[t[0]]), b = E(mesh.vertices[t[1]]), c = E(mesh.vertices[t[2]]);
    sum += (b - a).cross(c - a) / 2;
  }
  return sum;
}

// Copies of one vertex that the splitting of non-manifold vertices left at one position (shells
// touching at a point, a border pinched at a vertex) would make the border touch itself: each is
// moved by a thousandth of its mean edge towards the centroid of its own neighbours.
std::uint64_t SeparatePinches(Mesh& mesh) {
  std::map<std::array<double, 3>, std::vector<VertexIndex>> at;
  for (VertexIndex v : mesh.vertices()) {
    const Point& p = mesh.point(v);
    at[{p.x(), p.y(), p.z()}].push_back(v);
  }
  std::uint64_t pinches = 0;
  for (const auto& [position, copies] : at) {
    if (copies.size() < 2) continue;
    ++pinches;
    for (VertexIndex v : copies) {
      const V p = E(position);
      V centroid = V::Zero();
      double length = 0;
      int n = 0;
      for (VertexIndex w : CGAL::vertices_around_target(mesh.halfedge(v), mesh)) {
        const Point& q = mesh.point(w);
        centroid += V(q.x(), q.y(), q.z());
        length += (V(q.x(), q.y(), q.z()) - p).norm();
        ++n;
      }
      if (n == 0) continue;
      const V towards = (centroid / n - p).normalized();
      const V moved = p + 1e-3 * (length / n) * towards;
      mesh.point(v) = Point(moved.x(), moved.y(), moved.z());
    }
  }
  return pinches;
}

// The soup as a consistently oriented manifold surface mesh, its largest piece only, wound as the
// input mostly was (orient_polygon_soup may reverse a piece to make it consistent).
Result<Mesh> RegularSurface(std::vector<Point>& points, std::vector<Polygon>& polygons,
                            const V& input_area, CloseReport& report) {
  const std::size_t points_before = points.size();
  PMP::orient_polygon_soup(points, polygons);  // duplicates points where it must (counted below)
  Mesh mesh;
  PMP::polygon_soup_to_polygon_mesh(points, polygons, mesh);
  report.vertices_split = points.size() - points_before;
  report.vertices_split += PMP::duplicate_non_manifold_vertices(mesh);
  const std::size_t faces_before = mesh.number_of_faces();
  report.components_dropped = PMP::keep_largest_connected_components(mesh, 1);
  mesh.collect_garbage();
  report.triangles_dropped = faces_before - mesh.number_of_faces();
  report.pinches_separated = SeparatePinches(mesh);
  V area = V::Zero();
  for (FaceIndex f : mesh.faces()) {
    const HalfedgeIndex h = mesh.halfedge(f);
    const Point a = mesh.point(mesh.source(h)), b = mesh.point(mesh.target(h)),
                c = mesh.point(mesh.target(mesh.next(h)));
    area += E({b.x() - a.x(), b.y() - a.y(), b.z() - a.z()})
                .cross(E({c.x() - a.x(), c.y() - a.y(), c.z() - a.z()})) /
            2;
  }
  if (area.dot(input_area) < 0) PMP::reverse_face_orientations(mesh);
  return mesh;
}

std::vector<VertexIndex> LoopVertices(const Mesh& mesh, HalfedgeIndex border) {
  std::vector<VertexIndex> loop;
  HalfedgeIndex h = border;
  do {
    loop.push_back(mesh.target(h));
    h = mesh.next(h);
  } while (h != border);
  return loop;
}

PatchLoop DescribeLoop(const Mesh& mesh, HalfedgeIndex border) {
  PatchLoop loop;
  V sum = V::Zero();
  HalfedgeIndex h = border;
  do {
    const Point& a = mesh.point(mesh.source(h));
    const Point& b = mesh.point(mesh.target(h));
    loop.length += std::sqrt(CGAL::squared_distance(a, b));
    sum += V(b.x(), b.y(), b.z());
    ++loop.edges;
    h = mesh.next(h);
  } while (h != border);
  loop.centroid = A(sum / static_cast<double>(loop.edges));
  return loop;
}

// §4.6.1: the openings, longest first; the one ranked `boundary_loop` is C_i, the others gaps,
// filled. Returns C_i's border halfedge.
Result<HalfedgeIndex> ExtractBorder(Mesh& mesh, const CloseParams& params, CloseReport& report) {
  std::vector<HalfedgeIndex> cycles;
  PMP::extract_boundary_cycles(mesh, std::back_inserter(cycles));
  if (cycles.empty())
    return Status::BadInput("close: the patch has no border (it is closed already: " +
                            Count(mesh.number_of_faces(), "triangles") +
                            "); check it with check-solid instead");
  std::vector<PatchLoop> loops;
  for (HalfedgeIndex h : cycles)
    loops.push_back(DescribeLoop(mesh, h));
  std::vector<std::size_t> order(cycles.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return loops[a].length > loops[b].length; });
  for (std::size_t i : order)
    report.loops.push_back(loops[i]);
  if (params.boundary_loop >= order.size())
    return Status::BadInput("close: boundary loop " + std::to_string(params.boundary_loop) +
                            " asked for, the patch has " + Count(order.size(), "loops") +
                            " (0 = the longest)");
  const HalfedgeIndex boundary = cycles[order[params.boundary_loop]];
  for (std::size_t i : order) {
    if (cycles[i] == boundary) continue;
    std::vector<FaceIndex> faces;
    std::vector<VertexIndex> vertices;
    const bool faired = std::get<0>(PMP::triangulate_refine_and_fair_hole(
        mesh, cycles[i], std::back_inserter(faces), std::back_inserter(vertices)));
    if (faces.empty())
      return Status::BadInput("close: a gap of " + Count(loops[i].edges, "edges") + " at (" +
                              std::to_string(loops[i].centroid[0]) + ", " +
                              std::to_string(loops[i].centroid[1]) + ", " +
                              std::to_string(loops[i].centroid[2]) + ") could not be filled");
    ++report.gaps_filled;
    report.gap_triangles += faces.size();
    report.gaps_not_faired += faired ? 0 : 1;
  }
  return boundary;
}

}  // namespace

namespace {

// The cleaned patch as a TriangleMesh and its boundary C_i as vertex indices c_0..c_{m−1}, in the
// order the patch's own triangles traverse its border edges (c_j → c_{j+1}).
struct PatchAndBorder {
  TriangleMesh patch;
  std::vector<std::uint32_t> border;
};

PatchAndBorder ToPatch(const Mesh& mesh, HalfedgeIndex boundary) {
  PatchAndBorder out;
  std::vector<std::uint32_t> index(mesh.num_vertices(), 0);
  for (VertexIndex v : mesh.vertices()) {
    index[v.idx()] = static_cast<std::uint32_t>(out.patch.vertices.size());
    const Point& p = mesh.point(v);
    out.patch.vertices.push_back({p.x(), p.y(), p.z()});
  }
  for (FaceIndex f : mesh.faces()) {
    const HalfedgeIndex h = mesh.halfedge(f);
    out.patch.triangles.push_back({index[mesh.source(h).idx()], index[mesh.target(h).idx()],
                                   index[mesh.target(mesh.next(h)).idx()]});
  }
  // The border halfedges run v_k → v_{k+1}; the patch's halfedges beside them the other way.
  const std::vector<VertexIndex> loop = LoopVertices(mesh, boundary);
  for (auto it = loop.rbegin(); it != loop.rend(); ++it)
    out.border.push_back(index[it->idx()]);
  return out;
}

struct Plane {
  V point, normal, u, v;  // a right-handed frame (u, v, normal)
  double rms = 0;
};

// P by least squares (the smallest principal axis of C_i's vertices), its normal turned to the
// patch's prevailing normal `area`.
Plane FitPlane(const TriangleMesh& patch, const std::vector<std::uint32_t>& border, const V& area) {
  Plane plane;
  plane.point = V::Zero();
  for (std::uint32_t i : border)
    plane.point += E(patch.vertices[i]);
  plane.point /= static_cast<double>(border.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (std::uint32_t i : border) {
    const V d = E(patch.vertices[i]) - plane.point;
    covariance += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  plane.normal = solver.eigenvectors().col(0).normalized();
  if (plane.normal.dot(area) < 0) plane.normal = -plane.normal;
  plane.u = solver.eigenvectors().col(2).normalized();
  plane.v = plane.normal.cross(plane.u);
  plane.rms =
      std::sqrt(std::max(0.0, solver.eigenvalues()(0)) / static_cast<double>(border.size()));
  return plane;
}

// The cover's triangles over the border's projection onto P (CGAL's constrained Delaunay, the
// border's edges its constraints, the faces inside it by the nesting of the constraints), as
// indices into the border, wound so that the cover traverses its border f_{j+1} → f_j (the strip
// takes f_j → f_{j+1}).
using CdtVertex = CGAL::Triangulation_vertex_base_with_info_2<std::size_t, Kernel>;
struct FaceInfo {
  int nesting = -1;
};
using CdtFaceBase = CGAL::Triangulation_face_base_with_info_2<FaceInfo, Kernel>;
using CdtFace = CGAL::Constrained_triangulation_face_base_2<Kernel, CdtFaceBase>;
using CdtTds = CGAL::Triangulation_data_structure_2<CdtVertex, CdtFace>;
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<Kernel, CdtTds, CGAL::Exact_predicates_tag>;

void MarkNesting(Cdt& cdt) {
  std::list<Cdt::Edge> borders;
  const auto flood = [&](Cdt::Face_handle start, int level) {
    if (start->info().nesting != -1) return;
    std::list<Cdt::Face_handle> queue{start};
    while (!queue.empty()) {
      const Cdt::Face_handle f = queue.front();
      queue.pop_front();
      if (f->info().nesting != -1) continue;
      f->info().nesting = level;
      for (int i = 0; i < 3; ++i) {
        const Cdt::Face_handle n = f->neighbor(i);
        if (n->info().nesting != -1) continue;
        if (cdt.is_constrained({f, i}))
          borders.push_back({f, i});
        else
          queue.push_back(n);
      }
    }
  };
  flood(cdt.infinite_face(), 0);
  while (!borders.empty()) {
    const Cdt::Edge e = borders.front();
    borders.pop_front();
    const Cdt::Face_handle n = e.first->neighbor(e.second);
    if (n->info().nesting == -1) flood(n, e.first->info().nesting + 1);
  }
}

Result<std::vector<std::array<std::uint32_t, 3>>> CoverTriangles(const std::vector<V>& border,
                                                                 const Plane& plane) {
  Cdt cdt;
  std::vector<Cdt::Vertex_handle> handles;
  double twice_area = 0;
  std::vector<Kernel::Point_2> flat;
  for (const V& p : border)
    flat.emplace_back((p - plane.point).dot(plane.u), (p - plane.point).dot(plane.v));
  for (std::size_t j = 0; j < flat.size(); ++j) {
    handles.push_back(cdt.insert(flat[j]));
    handles.back()->info() = j;
    const auto& a = flat[j];
    const auto& b = flat[(j + 1) % flat.size()];
    twice_area += a.x() * b.y() - b.x() * a.y();
  }
  // Two border points projected onto one (a loop that wraps around the direction) would make a
  // constraint from a vertex to itself, which CGAL does not survive.
  if (cdt.number_of_vertices() != border.size())
    return Status::BadInput(
        "close: the boundary's projection onto the cover's plane touches "
        "itself (" +
        Count(border.size() - cdt.number_of_vertices(), "boundary vertices") +
        " fall on others): the border folds over; name another boundary loop "
        "or close a smaller region");
  for (std::size_t j = 0; j < handles.size(); ++j)
    cdt.insert_constraint(handles[j], handles[(j + 1) % handles.size()]);
  if (cdt.number_of_vertices() != border.size())
    return Status::BadInput(
        "close: the boundary's projection onto the fitted plane P crosses or touches itself (" +
        Count(border.size(), "boundary vertices") + ", " +
        Count(cdt.number_of_vertices(), "after the constrained triangulation") +
        "): the border folds over; name another boundary loop or close a smaller region");
  MarkNesting(cdt);
  std::vector<std::array<std::uint32_t, 3>> cover;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (f->info().nesting % 2 != 1) continue;
    const auto j0 = static_cast<std::uint32_t>(f->vertex(0)->info());
    const auto j1 = static_cast<std::uint32_t>(f->vertex(1)->info());
    const auto j2 = static_cast<std::uint32_t>(f->vertex(2)->info());
    // CGAL's faces are counter-clockwise in (u, v); a counter-clockwise border then runs
    // f_j → f_{j+1} along them, so they are reversed.
    cover.push_back(twice_area > 0 ? std::array{j0, j2, j1} : std::array{j0, j1, j2});
  }
  if (cover.size() + 2 != border.size())
    return Status::BadInput(
        "close: the boundary's projection onto the fitted plane P touches "
        "itself (its cover has " +
        Count(cover.size(), "triangles") + " for " + Count(border.size(), "boundary vertices") +
        ", not n − 2)");
  return cover;
}

}  // namespace

namespace {

// The patch cleaned, its gaps filled, its boundary found (§4.6.1).
Result<PatchAndBorder> RegularPatch(const TriangleMesh& patch, const CloseParams& params,
                                    CloseReport& report) {
  report.patch_triangles = patch.triangles.size();
  report.patch_vertices = patch.vertices.size();
  if (patch.triangles.empty()) return Status::BadInput("close: the patch has no triangles");
  std::vector<Point> points;
  std::vector<Polygon> polygons;
  ASBUILT_RETURN_IF_ERROR(CleanSoup(patch, points, polygons, report));
  ASBUILT_ASSIGN_OR_RETURN(Mesh mesh, RegularSurface(points, polygons, AreaVector(patch), report));
  ASBUILT_ASSIGN_OR_RETURN(const HalfedgeIndex boundary, ExtractBorder(mesh, params, report));
  PatchAndBorder out = ToPatch(mesh, boundary);
  if (out.patch.vertices.size() == out.border.size())
    return Status::BadInput("close: the patch is degenerate: all its " +
                            Count(out.border.size(), "vertices") +
                            " lie on its boundary (one triangle, a strip one triangle wide): it "
                            "has no inside to close");
  return out;
}

// §4.6.2: the cover's border f_j, one per c_j.
std::vector<V> CoverBorder(const std::vector<V>& c, const Plane& plane, int criterion,
                           double offset, double& cover_distance) {
  std::vector<V> f;
  if (criterion == 1) {
    // C_i projected onto P, moved out by d beyond C_i's farthest vertex on the cover's side (the
    // seed's P + d where C_i is planar; so that no strip quad folds back where it is not).
    double beyond = 0;
    for (const V& p : c)
      beyond = std::max(beyond, (p - plane.point).dot(plane.normal));
    cover_distance = offset + beyond;
    for (const V& p : c)
      f.push_back(p - (p - plane.point).dot(plane.normal) * plane.normal +
                  cover_distance * plane.normal);
  } else {
    cover_distance = offset;
    for (const V& p : c)
      f.push_back(p + offset * plane.normal);
  }
  return f;
}

// The patch must lie on the far side of P from the cover; on the cover's side it would meet it.
Status CheckSides(const PatchAndBorder& in, const Plane& plane, RegionSide side, double offset) {
  std::vector<bool> on_border(in.patch.vertices.size(), false);
  for (std::uint32_t i : in.border)
    on_border[i] = true;
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < in.patch.vertices.size(); ++i)
    if (!on_border[i]) {
      sum += (E(in.patch.vertices[i]) - plane.point).dot(plane.normal);
      ++n;
    }
  const double mean = sum / static_cast<double>(n);
  if (mean > 0.1 * offset && mean > plane.rms)
    return Status::BadInput(
        "close: with side '" + std::string(RegionSideName(side)) +
        "' the cover would lie on the patch's own side of its boundary plane (the patch's inside "
        "lies " +
        std::to_string(mean) + " m towards it): the patch is wound towards the " +
        "material (it must face the air, as the sector's mesh does) or the side is the other one");
  return Status::Ok();
}

// §4.6.3: G* = the patch, the strip c_j c_{j+1} f_{j+1} f_j (two triangles a quad, traversing
// c_{j+1} → c_j against the patch and f_j → f_{j+1} against the cover), and the cover.
TriangleMesh Encapsulate(const PatchAndBorder& in, const std::vector<V>& f,
                         const std::vector<std::array<std::uint32_t, 3>>& cover) {
  TriangleMesh g = in.patch;
  const auto base = static_cast<std::uint32_t>(g.vertices.size());
  for (const V& p : f)
    g.vertices.push_back(A(p));
  const auto m = static_cast<std::uint32_t>(in.border.size());
  for (std::uint32_t j = 0; j < m; ++j) {
    const std::uint32_t next = (j + 1) % m;
    g.triangles.push_back({in.border[next], in.border[j], base + j});
    g.triangles.push_back({in.border[next], base + j, base + next});
  }
  for (const auto& t : cover)
    g.triangles.push_back({base + t[0], base + t[1], base + t[2]});
  return g;
}

}  // namespace

namespace {

// G* wound outward, its counts and cover area (the last `cover` triangles), checked valid.
Status Finish(TriangleMesh& g, std::size_t cover, CloseReport& report) {
  if (SignedVolume(g) < 0)
    for (auto& t : g.triangles)
      std::swap(t[1], t[2]);
  report.triangles = g.triangles.size();
  report.vertices = g.vertices.size();
  report.volume = SignedVolume(g);
  report.cover_area = 0;
  for (std::size_t t = g.triangles.size() - cover; t < g.triangles.size(); ++t) {
    const auto& tri = g.triangles[t];
    const V a = E(g.vertices[tri[0]]), b = E(g.vertices[tri[1]]), d = E(g.vertices[tri[2]]);
    report.cover_area += (b - a).cross(d - a).norm() / 2;
  }
  ASBUILT_ASSIGN_OR_RETURN(const MeshValidityReport validity, CheckMeshValidity(g));
  if (!validity.Valid())
    return Status::BadInput(std::string("close: G* (criterion ") +
                            std::to_string(report.criterion) +
                            ", d = " + std::to_string(report.offset) +
                            " m) is not a valid closed mesh: " + validity.Summary() +
                            (validity.Of(MeshPathology::kSelfIntersections).count > 0
                                 ? " (the strip or cover meets the patch: the patch is no height "
                                   "field over its boundary's plane P, as where the border runs "
                                   "over two faces of the model at an edge; give the model so "
                                   "that the cover is extruded, or close the region in parts)"
                                 : ""));
  return Status::Ok();
}

// Given M^S, the seed's cover must lie where it takes effect: outside S for material removed,
// inside for material added. A border that lies off S's surface (a real scan's patch that dips
// inside the model and comes back short of its surface) gets a cover on the patch's side of S, so
// G* would be a void inside S (removed) or wholly outside it (added): S − G* then has an enclosed,
// inward-wound shell (the bunny against a box, issue 22) and S ∪ G* a separate one. A removed
// cover must lie wholly outside S; an added one needs only to meet S somewhere.
Status CheckCoverSide(const std::vector<V>& f, RegionSide side, const DistanceModel* model) {
  if (model == nullptr || !model->is_signed()) return Status::Ok();
  const bool removed = side == RegionSide::kRemoved;
  std::size_t wrong = 0;
  double worst = 0;
  for (const V& p : f) {
    const double k = model->Distance(A(p));
    const double beyond = removed ? -k : k;  // > 0: on the wrong side of S's surface
    if (beyond >= 0) {
      ++wrong;
      worst = std::max(worst, beyond);
    }
  }
  // Material added may stand on what the model lacks (a ramp on the ground): its cover may lie
  // outside S where the addition meets the ground, and S ∪ G* is one solid while any of the cover
  // meets S. Only a cover wholly outside makes G* a separate shell.
  if (wrong == 0 || (!removed && wrong < f.size())) return Status::Ok();
  return Status::BadInput("close: " + Count(wrong, "of the cover's border vertices") + " of " +
                          std::to_string(f.size()) + " lie " + (removed ? "inside" : "outside") +
                          " the model (up to " + std::to_string(worst) +
                          " m): the border does not run on the model's surface, so G* would " +
                          (removed ? "be a void inside the model" : "lie apart from the model"));
}

// The seed's cover (§4.6.2, criterion 1 or 2) and strip (§4.6.3), on the side of M^S it must lie
// when the model is given.
Result<TriangleMesh> PlaneCover(const PatchAndBorder& in, const std::vector<V>& c,
                                const Plane& plane, RegionSide side, const DistanceModel* model,
                                CloseReport& report) {
  ASBUILT_RETURN_IF_ERROR(CheckSides(in, plane, side, report.offset));
  const std::vector<V> f =
      CoverBorder(c, plane, report.criterion, report.offset, report.cover_distance);
  ASBUILT_RETURN_IF_ERROR(CheckCoverSide(f, side, model));
  ASBUILT_ASSIGN_OR_RETURN(const auto cover, CoverTriangles(f, plane));
  TriangleMesh g = Encapsulate(in, f, cover);
  ASBUILT_RETURN_IF_ERROR(Finish(g, cover.size(), report));
  return g;
}

// The extruded cover (region_extrusion.hpp; departs from §4.6.2 where P folds): the candidate
// directions in order, the first whose G* is valid and clear of the model.
// G* by the extruded cover along one direction: the border pushed (ExtrudeBorder), the cap
// triangulated and kept off the model, the strip, checked valid.
Result<TriangleMesh> ExtrudeAlong(const PatchAndBorder& in, const ExtrusionInput& input,
                                  const Vec3& direction, CloseReport& report) {
  ASBUILT_ASSIGN_OR_RETURN(const Extrusion extrusion, ExtrudeBorder(input, direction));
  Plane cap;
  cap.normal = E(direction);
  cap.point = E(extrusion.f.front());
  cap.u = cap.normal.unitOrthogonal();
  cap.v = cap.normal.cross(cap.u);
  std::vector<V> f;
  for (const Vec3& p : extrusion.f)
    f.push_back(E(p));
  ASBUILT_ASSIGN_OR_RETURN(const auto cover, CoverTriangles(f, cap));
  ASBUILT_RETURN_IF_ERROR(CheckCapClear(input.model, extrusion.f, cover));
  TriangleMesh mesh = Encapsulate(in, f, cover);
  report.cover_distance = extrusion.max_length;
  report.extrusion_min_length = extrusion.min_length;
  ASBUILT_RETURN_IF_ERROR(Finish(mesh, cover.size(), report));
  return mesh;
}

// The patch less its triangles at the border (a corner on it or one edge from it) that face
// against `d` by 2° — mixed pixels at the bottom of a V, a fin the strip would cut through —
// or nothing when there are none.
std::optional<TriangleMesh> PeelAgainst(const PatchAndBorder& in, const V& d, double sense,
                                        std::uint64_t& peeled) {
  std::vector<char> near(in.patch.vertices.size(), 0);
  for (std::uint32_t b : in.border)
    near[b] = 2;
  for (const auto& t : in.patch.triangles)
    if (near[t[0]] == 2 || near[t[1]] == 2 || near[t[2]] == 2)
      for (std::uint32_t k : t)
        near[k] = std::max<char>(near[k], 1);
  TriangleMesh out;
  out.vertices = in.patch.vertices;
  peeled = 0;
  const double margin = std::sin(2.0 * std::numbers::pi / 180);
  for (const auto& t : in.patch.triangles) {
    const V a = E(in.patch.vertices[t[0]]);
    const V n = (E(in.patch.vertices[t[1]]) - a).cross(E(in.patch.vertices[t[2]]) - a);
    const bool sliver = near[t[0]] == 2 && near[t[1]] == 2 && near[t[2]] == 2;
    if (sliver ||
        ((near[t[0]] || near[t[1]] || near[t[2]]) && sense * n.dot(d) < margin * n.norm())) {
      ++peeled;
      continue;
    }
    out.triangles.push_back(t);
  }
  if (peeled == 0 || out.triangles.empty()) return std::nullopt;
  return out;
}

// The extruded cover (region_extrusion.hpp; departs from §4.6.2 where P folds): the candidate
// directions in order, the first whose G* is valid and clear of the model — along each, the patch
// as it is, then less its border triangles facing against the direction (counted).
Result<TriangleMesh> ExtrudedCover(const PatchAndBorder& in, const Plane& plane, RegionSide side,
                                   const DistanceModel& model, const CloseParams& params,
                                   CloseReport& report) {
  const ExtrusionInput input{in.patch, in.border, side, model, report.offset};
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<ExtrusionDirection> directions,
                           ExtrusionDirections(input, A(plane.normal), 24, params.station));
  report.criterion = 3;
  std::string first_error;
  const double sense = side == RegionSide::kRemoved ? 1 : -1;
  for (const ExtrusionDirection& candidate : directions) {
    ++report.extrusion_tries;
    Result<TriangleMesh> g = ExtrudeAlong(in, input, candidate.direction, report);
    // Up to three rounds: each drops the border triangles facing against the direction.
    std::uint64_t peeled = 0;
    PatchAndBorder current = in;
    for (int round = 0; round < 3 && !g.ok(); ++round) {
      std::uint64_t dropped = 0;
      const auto less = PeelAgainst(current, E(candidate.direction), sense, dropped);
      if (!less) break;
      CloseParams again = params;
      again.boundary_loop = 0;
      CloseReport scratch;
      Result<PatchAndBorder> repatched = RegularPatch(*less, again, scratch);
      if (!repatched.ok()) break;
      current = std::move(repatched).value();
      peeled += dropped + scratch.triangles_dropped + scratch.degenerate_dropped;
      const ExtrusionInput peeled_input{current.patch, current.border, side, model, report.offset};
      Result<TriangleMesh> retry = ExtrudeAlong(current, peeled_input, candidate.direction, report);
      if (retry.ok()) {
        g = std::move(retry);
        report.triangles_peeled = peeled;
        report.gaps_filled += scratch.gaps_filled;
        report.gap_triangles += scratch.gap_triangles;
      }
    }
    if (g.ok()) {
      report.extrusion_direction = candidate.direction;
      report.extrusion_tilt_deg = candidate.tilt_deg;
      return g;
    }
    if (first_error.empty()) {
      char text[96];
      std::snprintf(text, sizeof text, "the first, (%.3f, %.3f, %.3f): ", candidate.direction[0],
                    candidate.direction[1], candidate.direction[2]);
      first_error = text + g.status().message();
    }
  }
  return Status::BadInput("close: no extrusion direction closes the region (" +
                          std::to_string(report.extrusion_tries) + " tried; " + first_error + ")");
}

}  // namespace

Result<ClosedRegion> CloseRegion(const TriangleMesh& patch, RegionSide side,
                                 const CloseParams& params, const DistanceModel* model) {
  if (!(params.epsilon >= 0) || !std::isfinite(params.offset) || !(params.offset_fraction > 0) ||
      !std::isfinite(params.offset_fraction))
    return Status::InvalidArgument("close: epsilon must be ≥ 0 and the offset fraction > 0");
  ClosedRegion result;
  CloseReport& report = result.report;
  ASBUILT_ASSIGN_OR_RETURN(const PatchAndBorder in, RegularPatch(patch, params, report));
  const V area = AreaVector(in.patch);
  report.patch_area = SurfaceArea(in.patch);
  if (area.norm() < 1e-6 * report.patch_area)
    return Status::BadInput("close: the patch has no prevailing side (its area vector is zero)");
  Plane plane = FitPlane(in.patch, in.border, area);
  // Removed: the patch faces the cavity's air and the cover lies outside the model, towards that
  // air; added: the patch faces the air above the new material and the cover lies inside the model.
  if (side == RegionSide::kAdded) {
    plane.normal = -plane.normal;
    plane.v = -plane.v;
  }
  std::vector<V> c;
  for (std::uint32_t i : in.border)
    c.push_back(E(in.patch.vertices[i]));
  for (std::size_t j = 0; j < c.size(); ++j)
    report.perimeter += (c[(j + 1) % c.size()] - c[j]).norm();
  report.boundary_vertices = c.size();
  report.plane_rms = plane.rms;
  report.plane_normal = A(plane.normal);
  report.plane_point = A(plane.point);
  report.criterion = plane.rms < params.epsilon ? 1 : 2;
  report.offset = params.offset > 0 ? params.offset : params.offset_fraction * report.perimeter;
  // A planar border keeps the seed's criterion 1; a border off its plane, or one whose plane
  // cover fails, is extruded when the model is given (criterion 2 without it).
  if (model == nullptr || report.criterion == 1) {
    Result<TriangleMesh> g = PlaneCover(in, c, plane, side, model, report);
    if (g.ok() || model == nullptr) {
      if (!g.ok()) return g.status();
      result.mesh = std::move(g).value();
      return result;
    }
    report.plane_error = g.status().message();
  }
  Result<TriangleMesh> extruded = ExtrudedCover(in, plane, side, *model, params, report);
  if (extruded.ok()) {
    result.mesh = std::move(extruded).value();
    return result;
  }
  if (report.plane_error.empty()) {
    // Criterion 2 where no extrusion closes the region (a scanned border whose projection folds
    // along every direction tried): the seed's cover, if it closes.
    report.criterion = 2;
    Result<TriangleMesh> g = PlaneCover(in, c, plane, side, model, report);
    if (g.ok()) {
      report.plane_error = extruded.status().message();
      result.mesh = std::move(g).value();
      return result;
    }
    return Status::BadInput(extruded.status().message() + "; criterion 2: " + g.status().message());
  }
  return Status::BadInput(extruded.status().message() + "; criterion 1: " + report.plane_error);
}

}  // namespace asbuilt
