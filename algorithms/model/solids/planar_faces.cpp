#include "algorithms/model/solids/planar_faces.hpp"

#include <BRepAdaptor_Surface.hxx>
#include <BRepBuilderAPI_Copy.hxx>
#include <BRepGProp.hxx>
#include <BRepMesh_IncrementalMesh.hxx>
#include <BRep_Tool.hxx>
#include <GProp_GProps.hxx>
#include <Poly_Triangulation.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Face.hxx>
#include <gp_Pln.hxx>

#include "algorithms/model/solids/solid_shape.hpp"

namespace asbuilt {
namespace {

// The face's triangles in the solid's frame, wound counter-clockwise seen from outside.
Status FaceMesh(const TopoDS_Face& face, std::uint32_t number, TriangleMesh& mesh) {
  TopLoc_Location location;
  const Handle(Poly_Triangulation) triangulation = BRep_Tool::Triangulation(face, location);
  if (triangulation.IsNull())
    return Status::Unsupported("BRepMesh left planar face " + std::to_string(number) +
                               " without triangles");
  const gp_Trsf& placement = location.Transformation();
  for (int i = 1; i <= triangulation->NbNodes(); ++i) {
    const gp_Pnt p = triangulation->Node(i).Transformed(placement);
    mesh.vertices.push_back({p.X(), p.Y(), p.Z()});
  }
  const bool reversed = face.Orientation() == TopAbs_REVERSED;
  for (int i = 1; i <= triangulation->NbTriangles(); ++i) {
    int a = 0, b = 0, c = 0;
    triangulation->Triangle(i).Get(a, b, c);
    if (reversed) std::swap(b, c);
    mesh.triangles.push_back({static_cast<std::uint32_t>(a - 1), static_cast<std::uint32_t>(b - 1),
                              static_cast<std::uint32_t>(c - 1)});
  }
  return Status::Ok();
}

}  // namespace

Result<std::vector<PlanarFace>> PlanarFaces(const Solid& solid, double chordal_tolerance) {
  if (!(chordal_tolerance > 0)) return Status::InvalidArgument("the chordal tolerance must be > 0");
  std::vector<PlanarFace> faces;
  try {
    const TopoDS_Shape copy =
        BRepBuilderAPI_Copy(solid.shape().shape, /*copyGeom=*/false, /*copyMesh=*/false).Shape();
    const BRepMesh_IncrementalMesh mesher(copy, chordal_tolerance, /*isRelative=*/false, 0.5,
                                          /*isInParallel=*/false);
    if (!mesher.IsDone()) return Status::Unsupported("BRepMesh did not mesh the solid");
    std::uint32_t number = 0;
    for (TopExp_Explorer it(copy, TopAbs_FACE); it.More(); it.Next(), ++number) {
      const TopoDS_Face& face = TopoDS::Face(it.Current());
      const BRepAdaptor_Surface surface(face);
      if (surface.GetType() != GeomAbs_Plane) continue;
      PlanarFace planar;
      planar.face = number;
      // The surface's own normal (∂u × ∂v), turned where the face is reversed: outward.
      gp_Pnt p;
      gp_Vec du, dv;
      surface.D1(0.5 * (surface.FirstUParameter() + surface.LastUParameter()),
                 0.5 * (surface.FirstVParameter() + surface.LastVParameter()), p, du, dv);
      gp_Vec n = du.Crossed(dv);
      if (n.Magnitude() < 1e-15) continue;
      n.Normalize();
      if (face.Orientation() == TopAbs_REVERSED) n.Reverse();
      planar.normal = {n.X(), n.Y(), n.Z()};
      planar.point = {p.X(), p.Y(), p.Z()};
      GProp_GProps props;
      BRepGProp::SurfaceProperties(face, props);
      planar.area = props.Mass();
      ASBUILT_RETURN_IF_ERROR(FaceMesh(face, number, planar.mesh));
      faces.push_back(std::move(planar));
    }
  } catch (const Standard_Failure& failure) {
    return Status::Unsupported("reading the solid's faces failed: " + OcctMessage(failure));
  }
  return faces;
}

}  // namespace asbuilt
