// The B-rep of a closed mesh from its own topology: half-edges paired into edges, triangles grown
// into coplanar faces, each face's boundary half-edges chained into loops (the one of positive
// area about the face's normal is the outer wire, the others holes), then TopoDS vertices, edges
// (BRepLib_MakeEdge on shared vertices), wires and planar faces put together by BRep_Builder.
// Sewing (BRepBuilderAPI_Sewing, ~2 ms a triangle) is not needed: the mesh's vertices are shared.
#include "algorithms/model/solids/mesh_brep.hpp"

#include <BRepGProp.hxx>
#include <BRepLib.hxx>
#include <BRepLib_MakeEdge.hxx>
#include <BRep_Builder.hxx>
#include <GProp_GProps.hxx>
#include <Geom_Plane.hxx>
#include <Precision.hxx>
#include <TopTools_ListOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Compound.hxx>
#include <TopoDS_Edge.hxx>
#include <TopoDS_Face.hxx>
#include <TopoDS_Shell.hxx>
#include <TopoDS_Solid.hxx>
#include <TopoDS_Vertex.hxx>
#include <TopoDS_Wire.hxx>
#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>
#include <vector>

#include "algorithms/model/solids/solid_shape.hpp"
#include "algorithms/model/solids/solid_vector.hpp"

namespace asbuilt {
namespace {

constexpr std::uint32_t kNone = 0xffffffffu;

using solid_vector::Cross;
using solid_vector::Dot;
using solid_vector::Sub;

std::uint64_t Key(std::uint32_t a, std::uint32_t b) {
  return (std::uint64_t{a} << 32) | b;
}

// Half-edge h = 3 t + k runs from corner k to corner k + 1 of triangle t; twin[h] is the half-edge
// running back. kInvalidArgument unless every edge has exactly one of each direction.
Result<std::vector<std::uint32_t>> PairHalfEdges(const TriangleMesh& mesh) {
  const std::size_t n = 3 * mesh.triangles.size();
  std::unordered_map<std::uint64_t, std::uint32_t> directed;
  directed.reserve(n);
  for (std::size_t h = 0; h < n; ++h) {
    const auto& t = mesh.triangles[h / 3];
    if (!directed.emplace(Key(t[h % 3], t[(h + 1) % 3]), static_cast<std::uint32_t>(h)).second)
      return Status::InvalidArgument("mesh to solid: edge " + std::to_string(t[h % 3]) + "-" +
                                     std::to_string(t[(h + 1) % 3]) +
                                     " is traversed twice the same way");
  }
  std::vector<std::uint32_t> twin(n);
  for (std::size_t h = 0; h < n; ++h) {
    const auto& t = mesh.triangles[h / 3];
    const auto it = directed.find(Key(t[(h + 1) % 3], t[h % 3]));
    if (it == directed.end())
      return Status::InvalidArgument("mesh to solid: edge " + std::to_string(t[h % 3]) + "-" +
                                     std::to_string(t[(h + 1) % 3]) + " is open (one triangle)");
    twin[h] = it->second;
  }
  return twin;
}

struct Plane {
  Vec3 normal{}, point{};
};

Plane TrianglePlane(const TriangleMesh& mesh, std::uint32_t t) {
  const auto& tri = mesh.triangles[t];
  const Vec3 &a = mesh.vertices[tri[0]], &b = mesh.vertices[tri[1]], &c = mesh.vertices[tri[2]];
  Vec3 n = Cross(Sub(b, a), Sub(c, a));
  const double length = std::sqrt(Dot(n, n));
  for (double& x : n)
    x /= length;
  return {n, a};
}

// Faces: triangles grown from a seed over shared edges while every corner lies within `tolerance`
// of the seed's plane and the normals agree in sign. face_of[t] numbers them.
struct Faces {
  std::vector<std::uint32_t> face_of;
  std::vector<Plane> planes;
};

Faces GrowCoplanarFaces(const TriangleMesh& mesh, const std::vector<std::uint32_t>& twin,
                        double tolerance) {
  Faces faces;
  faces.face_of.assign(mesh.triangles.size(), kNone);
  std::vector<std::uint32_t> stack;
  for (std::uint32_t seed = 0; seed < mesh.triangles.size(); ++seed) {
    if (faces.face_of[seed] != kNone) continue;
    const auto id = static_cast<std::uint32_t>(faces.planes.size());
    const Plane plane = TrianglePlane(mesh, seed);
    faces.planes.push_back(plane);
    faces.face_of[seed] = id;
    if (tolerance <= 0) continue;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const std::uint32_t t = stack.back();
      stack.pop_back();
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t u = twin[3 * t + k] / 3;
        if (faces.face_of[u] != kNone) continue;
        bool on = Dot(TrianglePlane(mesh, u).normal, plane.normal) > 0;
        for (int c = 0; on && c < 3; ++c)
          on = std::abs(Dot(Sub(mesh.vertices[mesh.triangles[u][c]], plane.point), plane.normal)) <=
               tolerance;
        if (!on) continue;
        faces.face_of[u] = id;
        stack.push_back(u);
      }
    }
  }
  return faces;
}

// A face's boundary: loops of vertices in the triangles' winding, the outer loop first.
using Loop = std::vector<std::uint32_t>;

// Twice the loop's area about `normal` (Newell), positive for counter-clockwise.
double LoopArea(const TriangleMesh& mesh, const Loop& loop, const Vec3& normal) {
  Vec3 sum{0, 0, 0};
  for (std::size_t i = 0; i < loop.size(); ++i) {
    const Vec3 c = Cross(mesh.vertices[loop[i]], mesh.vertices[loop[(i + 1) % loop.size()]]);
    for (int k = 0; k < 3; ++k)
      sum[k] += c[k];
  }
  return Dot(sum, normal);
}

// The loops of the face made of `triangles`, outer first; empty when the boundary passes a vertex
// twice or does not have exactly one loop of positive area (the face is then split).
std::vector<Loop> FaceLoops(const TriangleMesh& mesh, const std::vector<std::uint32_t>& twin,
                            const Faces& faces, const std::vector<std::uint32_t>& triangles,
                            std::unordered_map<std::uint32_t, std::uint32_t>& next) {
  const std::uint32_t id = faces.face_of[triangles.front()];
  next.clear();
  for (const std::uint32_t t : triangles)
    for (int k = 0; k < 3; ++k) {
      if (faces.face_of[twin[3 * t + k] / 3] == id) continue;
      const auto& tri = mesh.triangles[t];
      if (!next.emplace(tri[k], tri[(k + 1) % 3]).second) return {};  // a pinched boundary
    }
  std::vector<Loop> loops;
  while (!next.empty()) {
    Loop loop;
    std::uint32_t v = next.begin()->first;
    while (true) {
      const auto it = next.find(v);
      if (it == next.end()) break;
      loop.push_back(v);
      v = it->second;
      next.erase(it);
    }
    loops.push_back(std::move(loop));
  }
  std::size_t outer = loops.size();
  for (std::size_t i = 0; i < loops.size(); ++i) {
    if (LoopArea(mesh, loops[i], faces.planes[id].normal) <= 0) continue;
    if (outer != loops.size()) return {};
    outer = i;
  }
  if (outer == loops.size()) return {};
  std::swap(loops[0], loops[outer]);
  return loops;
}

// BRep pieces shared across faces: one vertex per mesh vertex, one edge per mesh edge (running
// from the lower vertex index to the higher).
class Topology {
 public:
  explicit Topology(const TriangleMesh& mesh) : mesh_(mesh), vertices_(mesh.vertices.size()) {}

  // The edge a→b in the direction of travel.
  TopoDS_Edge Edge(std::uint32_t a, std::uint32_t b) {
    const std::uint64_t key = Key(std::min(a, b), std::max(a, b));
    auto it = edges_.find(key);
    if (it == edges_.end()) {
      BRepLib_MakeEdge make(Vertex(std::min(a, b)), Vertex(std::max(a, b)));
      it = edges_.emplace(key, make.Edge()).first;
    }
    return a < b ? it->second : TopoDS::Edge(it->second.Reversed());
  }
  std::size_t EdgeCount() const { return edges_.size(); }

 private:
  const TopoDS_Vertex& Vertex(std::uint32_t v) {
    if (vertices_[v].IsNull()) {
      const Vec3& p = mesh_.vertices[v];
      builder_.MakeVertex(vertices_[v], gp_Pnt(p[0], p[1], p[2]), Precision::Confusion());
    }
    return vertices_[v];
  }

  const TriangleMesh& mesh_;
  BRep_Builder builder_;
  std::vector<TopoDS_Vertex> vertices_;
  std::unordered_map<std::uint64_t, TopoDS_Edge> edges_;
};

TopoDS_Face MakePlanarFace(Topology& topology, const Plane& plane, const std::vector<Loop>& loops) {
  BRep_Builder builder;
  TopoDS_Face face;
  const Handle(Geom_Plane) surface =
      new Geom_Plane(gp_Pnt(plane.point[0], plane.point[1], plane.point[2]),
                     gp_Dir(plane.normal[0], plane.normal[1], plane.normal[2]));
  builder.MakeFace(face, surface, Precision::Confusion());
  TopTools_ListOfShape edges;
  for (const Loop& loop : loops) {
    TopoDS_Wire wire;
    builder.MakeWire(wire);
    for (std::size_t i = 0; i < loop.size(); ++i) {
      const TopoDS_Edge edge = topology.Edge(loop[i], loop[(i + 1) % loop.size()]);
      builder.Add(wire, edge);
      edges.Append(edge);
    }
    wire.Closed(Standard_True);
    builder.Add(face, wire);
  }
  BRepLib::BuildPCurveForEdgesOnPlane(edges, face);
  return face;
}

// Edge-connected components of the triangles: one shell each.
std::vector<std::uint32_t> Components(const std::vector<std::uint32_t>& twin, std::size_t triangles,
                                      std::uint32_t& count) {
  std::vector<std::uint32_t> component(triangles, kNone);
  std::vector<std::uint32_t> stack;
  count = 0;
  for (std::uint32_t seed = 0; seed < triangles; ++seed) {
    if (component[seed] != kNone) continue;
    component[seed] = count;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const std::uint32_t t = stack.back();
      stack.pop_back();
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t u = twin[3 * t + k] / 3;
        if (component[u] == kNone) {
          component[u] = count;
          stack.push_back(u);
        }
      }
    }
    ++count;
  }
  return component;
}

double Diagonal(const TriangleMesh& mesh) {
  Vec3 lo = mesh.vertices.front(), hi = lo;
  for (const Vec3& v : mesh.vertices)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], v[k]);
      hi[k] = std::max(hi[k], v[k]);
    }
  return std::hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
}

// Triangles by face, split faces (a pinched or unclassifiable boundary) renumbered as one face per
// triangle; each face's loops.
struct FaceSet {
  std::vector<Plane> planes;
  std::vector<std::vector<Loop>> loops;
  std::vector<std::uint32_t> shell;  // component of each face
  std::uint64_t merged = 0, split = 0;
};

FaceSet BuildFaceSet(const TriangleMesh& mesh, const std::vector<std::uint32_t>& twin, Faces faces,
                     const std::vector<std::uint32_t>& component) {
  std::vector<std::vector<std::uint32_t>> members(faces.planes.size());
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t)
    members[faces.face_of[t]].push_back(t);
  FaceSet set;
  std::unordered_map<std::uint32_t, std::uint32_t> next;
  const auto add = [&set](const Plane& plane, std::vector<Loop> loops, std::uint32_t shell) {
    set.planes.push_back(plane);
    set.loops.push_back(std::move(loops));
    set.shell.push_back(shell);
  };
  for (std::uint32_t f = 0; f < members.size(); ++f) {
    const std::vector<std::uint32_t>& triangles = members[f];
    const std::uint32_t shell = component[triangles.front()];
    if (triangles.size() == 1) {
      const auto& t = mesh.triangles[triangles[0]];
      add(faces.planes[f], {Loop{t[0], t[1], t[2]}}, shell);
      continue;
    }
    std::vector<Loop> loops = FaceLoops(mesh, twin, faces, triangles, next);
    if (!loops.empty()) {
      add(faces.planes[f], std::move(loops), shell);
      ++set.merged;
      continue;
    }
    ++set.split;
    for (const std::uint32_t t : triangles) {
      const auto& tri = mesh.triangles[t];
      add(TrianglePlane(mesh, t), {Loop{tri[0], tri[1], tri[2]}}, shell);
    }
  }
  return set;
}

}  // namespace

Result<MeshBrepSolid> MeshBrep(const TriangleMesh& mesh, const MeshBrepOptions& options) {
  if (mesh.triangles.empty() || mesh.vertices.empty())
    return Status::InvalidArgument("mesh to solid: the mesh has no triangles");
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<std::uint32_t> twin, PairHalfEdges(mesh));
  const double tolerance =
      options.coplanar_tolerance < 0 ? 1e-10 * Diagonal(mesh) : options.coplanar_tolerance;
  std::uint32_t shells = 0;
  const std::vector<std::uint32_t> component = Components(twin, mesh.triangles.size(), shells);
  const FaceSet set = BuildFaceSet(mesh, twin, GrowCoplanarFaces(mesh, twin, tolerance), component);
  try {
    BRep_Builder builder;
    std::vector<TopoDS_Shell> shell(shells);
    for (TopoDS_Shell& s : shell)
      builder.MakeShell(s);
    Topology topology(mesh);
    for (std::size_t f = 0; f < set.planes.size(); ++f)
      builder.Add(shell[set.shell[f]], MakePlanarFace(topology, set.planes[f], set.loops[f]));
    TopoDS_Compound compound;
    builder.MakeCompound(compound);
    TopoDS_Shape shape;
    for (TopoDS_Shell& s : shell) {
      s.Closed(Standard_True);
      TopoDS_Solid solid;
      builder.MakeSolid(solid);
      builder.Add(solid, s);
      builder.Add(compound, solid);
      shape = solid;
    }
    if (shells > 1) shape = compound;
    MeshBrepSolid result{SolidOf(shape), set.planes.size(), set.merged, topology.EdgeCount(),
                         set.split};
    ASBUILT_RETURN_IF_ERROR(result.solid.Check());
    const double expected = SignedVolume(mesh);
    const double volume = result.solid.Volume();
    if (!(std::abs(volume - expected) <= options.volume_tolerance * std::abs(expected)))
      return Status::Unsupported("mesh to solid: the solid's volume " + std::to_string(volume) +
                                 " differs from the mesh's signed volume " +
                                 std::to_string(expected));
    return result;
  } catch (const Standard_Failure& failure) {
    return Status::Unsupported("mesh to solid: " + OcctMessage(failure));
  }
}

}  // namespace asbuilt
