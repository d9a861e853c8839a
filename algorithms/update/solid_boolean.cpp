// Seed 001 §4.8 with CGAL PMP corefinement (Loriot, Tournois, Yaz, "Polygon Mesh Processing",
// CGAL 5.5: corefine_and_compute_difference / _union, exact predicates; intersection points exact
// inside the corefinement and rounded on output with EPICK, kept exact with EPECK).
#include "algorithms/update/solid_boolean.hpp"

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/intersection.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <string>
#include <unordered_map>

namespace asbuilt {
namespace {

namespace PMP = CGAL::Polygon_mesh_processing;

template <class Kernel>
using SurfaceMesh = CGAL::Surface_mesh<typename Kernel::Point_3>;

template <class Kernel>
SurfaceMesh<Kernel> ToSurfaceMesh(const TriangleMesh& mesh) {
  SurfaceMesh<Kernel> out;
  out.reserve(mesh.vertices.size(), 3 * mesh.triangles.size() / 2, mesh.triangles.size());
  for (const Vec3& v : mesh.vertices)
    out.add_vertex(typename Kernel::Point_3(v[0], v[1], v[2]));
  using Vertex = typename SurfaceMesh<Kernel>::Vertex_index;
  for (const auto& t : mesh.triangles)
    out.add_face(Vertex(t[0]), Vertex(t[1]), Vertex(t[2]));  // valid input: never null
  return out;
}

template <class Kernel>
TriangleMesh ToTriangleMesh(const SurfaceMesh<Kernel>& mesh) {
  TriangleMesh out;
  std::unordered_map<std::uint32_t, std::uint32_t> index;
  index.reserve(mesh.number_of_vertices());
  for (const auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    index.emplace(static_cast<std::uint32_t>(v), static_cast<std::uint32_t>(out.vertices.size()));
    out.vertices.push_back(
        {CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())});
  }
  out.triangles.reserve(mesh.number_of_faces());
  for (const auto f : mesh.faces()) {
    std::array<std::uint32_t, 3> t{};
    int k = 0;
    for (const auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh))
      if (k < 3) t[k++] = index.at(static_cast<std::uint32_t>(v));
    out.triangles.push_back(t);
  }
  return out;
}

// Σ a·(b×c)/6 over the faces, in doubles (the coordinates rounded): the divergence theorem.
template <class Kernel>
double Volume(const SurfaceMesh<Kernel>& mesh) {
  double sum = 0;
  for (const auto f : mesh.faces()) {
    std::array<std::array<double, 3>, 3> p{};
    int k = 0;
    for (const auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
      const auto& q = mesh.point(v);
      if (k < 3) p[k++] = {CGAL::to_double(q.x()), CGAL::to_double(q.y()), CGAL::to_double(q.z())};
    }
    sum += p[0][0] * (p[1][1] * p[2][2] - p[1][2] * p[2][1]) -
           p[0][1] * (p[1][0] * p[2][2] - p[1][2] * p[2][0]) +
           p[0][2] * (p[1][0] * p[2][1] - p[1][1] * p[2][0]);
  }
  return sum / 6;
}

struct Box {
  Vec3 lo{}, hi{};
};
Box BoundsOf(const TriangleMesh& mesh) {
  Box b{mesh.vertices.front(), mesh.vertices.front()};
  for (const Vec3& v : mesh.vertices)
    for (int k = 0; k < 3; ++k) {
      b.lo[k] = std::min(b.lo[k], v[k]);
      b.hi[k] = std::max(b.hi[k], v[k]);
    }
  return b;
}
bool Overlap(const Box& a, const Box& b) {
  for (int k = 0; k < 3; ++k)
    if (a.hi[k] < b.lo[k] || b.hi[k] < a.lo[k]) return false;
  return true;
}

std::string RegionLabel(const UpdateRegion& region, std::size_t i) {
  const std::string number = "region " + std::to_string(i + 1);
  return region.name.empty() ? number : number + " '" + region.name + "'";
}

Status CheckInput(const TriangleMesh& mesh, const std::string& label) {
  Result<MeshValidityReport> report = CheckMeshValidity(mesh);
  if (!report.ok()) return Status(report.status().code(), label + ": " + report.status().message());
  if (!report.value().Valid())
    return Status::BadInput(
        label + " is not a valid solid mesh (seed 001 3.2.2.2): " + report.value().Summary());
  return Status::Ok();
}

// One region applied to `h` in place. `change.touched` false when it does not reach the model or
// changes no volume (an error unless options.skip_untouched; the caller then restores `h`). An
// error status when the Boolean fails on it (`h` then undefined: the caller restores it).
template <class Kernel>
Status ApplyRegion(SurfaceMesh<Kernel>& h, double& volume, const UpdateRegion& region,
                   const std::string& label, const SolidUpdateOptions& options,
                   RegionChange& change) {
  const bool removed = region.side == RegionSide::kRemoved;
  SurfaceMesh<Kernel> g = ToSurfaceMesh<Kernel>(region.mesh);
  const auto untouched = [&](const std::string& why) -> Status {
    change.touched = false;
    if (options.skip_untouched) return Status::Ok();
    return Status::BadInput(label + " " + why);
  };
  if (!PMP::do_intersect(h, g)) {
    // The surfaces do not meet: apart, or one inside the other (CGAL's bounded-sides test).
    const bool nested =
        PMP::do_intersect(h, g, CGAL::parameters::do_overlap_test_of_bounded_sides(true),
                          CGAL::parameters::do_overlap_test_of_bounded_sides(true));
    if (!nested) return untouched("does not touch the model");
    // A removed G* inside S would leave an enclosed void, wound inward in H: its cover never
    // reached S's surface, and a scanner cannot have seen into a closed void.
    if (removed && change.region_volume < std::abs(volume))
      return Status::BadInput(label +
                              " lies wholly inside the model: S - G* would be an enclosed void "
                              "(the region's cover does not reach the model's surface)");
  }
  const bool done = removed ? PMP::corefine_and_compute_difference(h, g, h)
                            : PMP::corefine_and_compute_union(h, g, h);
  if (!done)
    return Status::Unsupported(label + ": CGAL's corefinement cannot make a manifold result (" +
                               std::string(removed ? "S - G*" : "S + G*") +
                               " would touch itself at an edge or a vertex: near-degenerate "
                               "contact between the model and the region)");
  if (removed && h.number_of_faces() == 0)
    return Status::BadInput(label + " removes the whole model (it contains it)");
  const double after = Volume<Kernel>(h);
  change.volume = removed ? volume - after : after - volume;
  const double scale = std::max(std::abs(volume), change.region_volume);
  if (!(change.volume > 1e-12 * scale))
    return untouched(removed ? "removes no material (it only touches the model's surface)"
                             : "adds no material (it lies inside the model)");
  volume = after;
  return Status::Ok();
}

// H as doubles and its validity report.
template <class Kernel>
Status Round(const SurfaceMesh<Kernel>& h, SolidUpdate& update) {
  update.mesh = ToTriangleMesh<Kernel>(h);
  update.volume_after = SignedVolume(update.mesh);
  ASBUILT_ASSIGN_OR_RETURN(update.report, CheckMeshValidity(update.mesh));
  return Status::Ok();
}

// Every region applied in order; H rounded and checked at the end (or, with `check_each`, after
// each region, so that the region after which H is not valid is found and left out).
template <class Kernel>
Result<SolidUpdate> ApplyAll(const TriangleMesh& model, std::span<const UpdateRegion> regions,
                             const SolidUpdateOptions& options, bool check_each) {
  SolidUpdate update;
  update.volume_before = SignedVolume(model);
  SurfaceMesh<Kernel> h = ToSurfaceMesh<Kernel>(model);
  const Box model_box = BoundsOf(model);
  const bool keep = options.skip_untouched || options.skip_failed;
  double volume = update.volume_before;
  for (std::size_t i = 0; i < regions.size(); ++i) {
    const UpdateRegion& region = regions[i];
    const std::string label = RegionLabel(region, i);
    RegionChange& change = update.regions.emplace_back();
    change.name = region.name.empty() ? "region " + std::to_string(i + 1) : region.name;
    change.side = region.side;
    change.triangles = region.mesh.triangles.size();
    change.region_volume = SignedVolume(region.mesh);
    if (!Overlap(model_box, BoundsOf(region.mesh))) {
      change.touched = false;
      if (!options.skip_untouched) return Status::BadInput(label + " does not touch the model");
      continue;
    }
    SurfaceMesh<Kernel> before;
    if (keep) before = h;
    const double volume_before = volume;
    Status applied = [&]() -> Status {
      try {
        return ApplyRegion<Kernel>(h, volume, region, label, options, change);
      } catch (const std::exception& e) {
        return Status::Unsupported(label + ": CGAL's corefinement failed on near-degenerate " +
                                   "input: " + std::string(e.what()));
      }
    }();
    if (applied.ok() && change.touched && check_each) {
      ASBUILT_RETURN_IF_ERROR(Round<Kernel>(h, update));
      if (!update.report.Valid())
        applied = Status::Unsupported(label + ": H after it is not valid (its intersection " +
                                      "points rounded to doubles): " + update.report.Summary());
    }
    if (!applied.ok() && !options.skip_failed) return applied;
    if (!applied.ok()) {
      change.touched = false;
      change.error = applied.message();
    }
    if (!change.touched && keep) {
      h = std::move(before);
      volume = volume_before;
      change.volume = 0;
    }
  }
  ASBUILT_RETURN_IF_ERROR(Round<Kernel>(h, update));
  return update;
}

template <class Kernel>
Result<SolidUpdate> Update(const TriangleMesh& model, std::span<const UpdateRegion> regions,
                           const SolidUpdateOptions& options) {
  ASBUILT_ASSIGN_OR_RETURN(SolidUpdate update, ApplyAll<Kernel>(model, regions, options, false));
  // Only when H comes out invalid is each region's H checked (one check more per region).
  if (!update.report.Valid() && options.skip_failed) {
    ASBUILT_ASSIGN_OR_RETURN(update, ApplyAll<Kernel>(model, regions, options, true));
  }
  if (!update.report.Valid())
    return Status::Unsupported(
        "the updated solid H is not valid after the Boolean (its "
        "intersection points rounded to doubles): " +
        update.report.Summary());
  return update;
}

}  // namespace

Result<SolidUpdate> UpdateSolid(const TriangleMesh& model, std::span<const UpdateRegion> regions,
                                const SolidUpdateOptions& options) {
  if (regions.empty()) return Status::InvalidArgument("solid update: no regions given");
  ASBUILT_RETURN_IF_ERROR(CheckInput(model, "the model"));
  for (std::size_t i = 0; i < regions.size(); ++i)
    ASBUILT_RETURN_IF_ERROR(CheckInput(regions[i].mesh, RegionLabel(regions[i], i)));
  if (options.kernel == BooleanKernel::kEpeck)
    return Update<CGAL::Exact_predicates_exact_constructions_kernel>(model, regions, options);
  return Update<CGAL::Exact_predicates_inexact_constructions_kernel>(model, regions, options);
}

}  // namespace asbuilt
