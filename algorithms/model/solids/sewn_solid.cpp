// BRepBuilderAPI_Sewing over one planar face per triangle. The mesh's vertices are shared exactly,
// so the sewing tolerance only has to absorb rounding: 1e-7 of the bounding box's diagonal.
#include "algorithms/model/solids/sewn_solid.hpp"

#include <BRepBuilderAPI_MakeFace.hxx>
#include <BRepBuilderAPI_MakePolygon.hxx>
#include <BRepBuilderAPI_MakeSolid.hxx>
#include <BRepBuilderAPI_Sewing.hxx>
#include <BRepLib.hxx>
#include <BRep_Builder.hxx>
#include <BRep_Tool.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Compound.hxx>
#include <TopoDS_Shell.hxx>
#include <TopoDS_Solid.hxx>
#include <algorithm>
#include <cmath>
#include <string>

#include "algorithms/model/solids/solid_shape.hpp"

namespace asbuilt {
namespace {

double Diagonal(const TriangleMesh& mesh) {
  Vec3 lo = mesh.vertices.front(), hi = lo;
  for (const Vec3& v : mesh.vertices)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], v[k]);
      hi[k] = std::max(hi[k], v[k]);
    }
  return std::hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
}

Result<TopoDS_Shape> Sew(const TriangleMesh& mesh) {
  BRepBuilderAPI_Sewing sewing(1e-7 * Diagonal(mesh));
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    auto P = [&mesh](std::uint32_t v) {
      const Vec3& p = mesh.vertices[v];
      return gp_Pnt(p[0], p[1], p[2]);
    };
    BRepBuilderAPI_MakePolygon polygon(P(tri[0]), P(tri[1]), P(tri[2]), /*Close=*/true);
    if (!polygon.IsDone())
      return Status::Unsupported("triangle " + std::to_string(t) + " has no polygon (degenerate)");
    BRepBuilderAPI_MakeFace face(polygon.Wire(), /*OnlyPlane=*/true);
    if (!face.IsDone())
      return Status::Unsupported("triangle " + std::to_string(t) + " makes no planar face");
    sewing.Add(face.Face());
  }
  sewing.Perform();
  if (sewing.NbFreeEdges() > 0 || sewing.NbMultipleEdges() > 0 || sewing.NbDegeneratedShapes() > 0)
    return Status::Unsupported("sewing left " + std::to_string(sewing.NbFreeEdges()) +
                               " free edges, " + std::to_string(sewing.NbMultipleEdges()) +
                               " multiple edges, " + std::to_string(sewing.NbDegeneratedShapes()) +
                               " degenerate shapes");
  return sewing.SewedShape();
}

}  // namespace

Result<Solid> SewnSolid(const TriangleMesh& mesh, double volume_tolerance) {
  if (mesh.triangles.empty() || mesh.vertices.empty())
    return Status::InvalidArgument("mesh to solid: the mesh has no triangles");
  try {
    ASBUILT_ASSIGN_OR_RETURN(const TopoDS_Shape sewn, Sew(mesh));
    BRep_Builder builder;
    TopoDS_Compound solids;
    builder.MakeCompound(solids);
    int count = 0;
    for (TopExp_Explorer it(sewn, TopAbs_SHELL); it.More(); it.Next()) {
      TopoDS_Shell shell = TopoDS::Shell(it.Current());
      if (!BRep_Tool::IsClosed(shell))
        return Status::Unsupported("mesh to solid: sewn shell " + std::to_string(count) +
                                   " is not closed");
      BRepBuilderAPI_MakeSolid make(shell);
      if (!make.IsDone())
        return Status::Unsupported("mesh to solid: shell " + std::to_string(count) +
                                   " makes no solid");
      TopoDS_Solid solid = make.Solid();
      if (!BRepLib::OrientClosedSolid(solid))
        return Status::Unsupported("mesh to solid: shell " + std::to_string(count) +
                                   " cannot be oriented");
      builder.Add(solids, solid);
      ++count;
    }
    if (count == 0) return Status::Unsupported("mesh to solid: sewing made no shell");
    TopoDS_Shape shape = solids;
    if (count == 1) shape = TopExp_Explorer(solids, TopAbs_SOLID).Current();
    Solid result = SolidOf(shape);
    ASBUILT_RETURN_IF_ERROR(result.Check());
    const double expected = SignedVolume(mesh);
    const double volume = result.Volume();
    if (!(std::abs(volume - expected) <= volume_tolerance * std::abs(expected)))
      return Status::Unsupported("mesh to solid: the solid's volume " + std::to_string(volume) +
                                 " differs from the mesh's signed volume " +
                                 std::to_string(expected));
    return result;
  } catch (const Standard_Failure& failure) {
    return Status::Unsupported("mesh to solid: " + OcctMessage(failure));
  }
}

}  // namespace asbuilt
