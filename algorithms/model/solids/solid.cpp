// Solid's measures: volume, area, validity, bounds and tessellation of the OCCT shape.
#include "algorithms/model/solids/solid.hpp"

#include <BRepBndLib.hxx>
#include <BRepBuilderAPI_Copy.hxx>
#include <BRepCheck.hxx>
#include <BRepCheck_Analyzer.hxx>
#include <BRepCheck_ListOfStatus.hxx>
#include <BRepCheck_Result.hxx>
#include <BRepGProp.hxx>
#include <BRepMesh_IncrementalMesh.hxx>
#include <BRep_Tool.hxx>
#include <Bnd_Box.hxx>
#include <GProp_GProps.hxx>
#include <Poly_Triangulation.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Face.hxx>

#include <sstream>

#include "algorithms/model/solids/solid_shape.hpp"

namespace asbuilt {

Solid::Solid(std::shared_ptr<const Shape> shape) : shape_(std::move(shape)) {}

double Solid::Volume() const {
  try {
    GProp_GProps props;
    BRepGProp::VolumeProperties(shape_->shape, props);
    return props.Mass();
  } catch (const Standard_Failure&) {
    return 0;
  }
}

double Solid::SurfaceArea() const {
  try {
    GProp_GProps props;
    BRepGProp::SurfaceProperties(shape_->shape, props);
    return props.Mass();
  } catch (const Standard_Failure&) {
    return 0;
  }
}

int Solid::SolidCount() const {
  int count = 0;
  for (TopExp_Explorer it(shape_->shape, TopAbs_SOLID); it.More(); it.Next()) ++count;
  return count;
}

namespace {

// "2 faces, 1 edge fail BRepCheck (first: BRepCheck_NotClosed)"; empty when all pass.
std::string CheckFailures(const BRepCheck_Analyzer& analyzer, const TopoDS_Shape& shape) {
  int failing = 0;
  std::string first;
  for (const TopAbs_ShapeEnum type :
       {TopAbs_VERTEX, TopAbs_EDGE, TopAbs_WIRE, TopAbs_FACE, TopAbs_SHELL, TopAbs_SOLID}) {
    for (TopExp_Explorer it(shape, type); it.More(); it.Next()) {
      const Handle(BRepCheck_Result)& result = analyzer.Result(it.Current());
      if (result.IsNull()) continue;
      for (const BRepCheck_Status status : result->Status()) {
        if (status == BRepCheck_NoError) continue;
        ++failing;
        if (first.empty()) {
          std::ostringstream text;
          BRepCheck::Print(status, text);
          first = text.str();
          while (!first.empty() && (first.back() == '\n' || first.back() == ' ')) first.pop_back();
        }
        break;
      }
    }
  }
  return std::to_string(failing) + " sub-shapes fail BRepCheck" +
         (first.empty() ? std::string() : " (first: " + first + ")");
}

}  // namespace

Status Solid::Check() const {
  try {
    const TopoDS_Shape& shape = shape_->shape;
    if (shape.IsNull() || SolidCount() == 0) return Status::Unsupported("the shape has no solid");
    BRepCheck_Analyzer analyzer(shape);
    if (!analyzer.IsValid()) return Status::Unsupported("invalid B-rep: " + CheckFailures(analyzer, shape));
    if (!(Volume() > 0)) return Status::Unsupported("the solid encloses no volume");
    return Status::Ok();
  } catch (const Standard_Failure& failure) {
    return Status::Unsupported("BRepCheck failed: " + OcctMessage(failure));
  }
}

SolidBounds Solid::Bounds() const {
  SolidBounds bounds;
  try {
    Bnd_Box box;
    BRepBndLib::AddOptimal(shape_->shape, box, /*useTriangulation=*/false,
                           /*useShapeTolerance=*/false);
    if (box.IsVoid()) return bounds;
    box.Get(bounds.min[0], bounds.min[1], bounds.min[2], bounds.max[0], bounds.max[1],
            bounds.max[2]);
  } catch (const Standard_Failure&) {
  }
  return bounds;
}

namespace {

// Appends `face`'s triangles (outward, counter-clockwise) to `mesh`; false when it has none.
bool AppendFace(const TopoDS_Face& face, TriangleMesh& mesh) {
  TopLoc_Location location;
  const Handle(Poly_Triangulation) triangulation = BRep_Tool::Triangulation(face, location);
  if (triangulation.IsNull()) return false;
  const gp_Trsf& placement = location.Transformation();
  const auto base = static_cast<std::uint32_t>(mesh.vertices.size());
  for (int i = 1; i <= triangulation->NbNodes(); ++i) {
    const gp_Pnt p = triangulation->Node(i).Transformed(placement);
    mesh.vertices.push_back({p.X(), p.Y(), p.Z()});
  }
  const bool reversed = face.Orientation() == TopAbs_REVERSED;
  for (int i = 1; i <= triangulation->NbTriangles(); ++i) {
    int a = 0, b = 0, c = 0;
    triangulation->Triangle(i).Get(a, b, c);
    if (reversed) std::swap(b, c);
    mesh.triangles.push_back({base + static_cast<std::uint32_t>(a - 1),
                              base + static_cast<std::uint32_t>(b - 1),
                              base + static_cast<std::uint32_t>(c - 1)});
  }
  return true;
}

}  // namespace

Result<TriangleMesh> Solid::Tessellate(double chordal_tolerance, double angular_tolerance) const {
  if (!(chordal_tolerance > 0) || !(angular_tolerance > 0))
    return Status::InvalidArgument("tessellation tolerances must be > 0 (chordal " +
                                   std::to_string(chordal_tolerance) + " m, angular " +
                                   std::to_string(angular_tolerance) + " rad)");
  try {
    // The mesh is stored on the faces: mesh a copy of the topology so that this stays const and
    // concurrent calls do not share faces (the geometry is shared, read only).
    const TopoDS_Shape copy =
        BRepBuilderAPI_Copy(shape_->shape, /*copyGeom=*/false, /*copyMesh=*/false).Shape();
    const BRepMesh_IncrementalMesh mesher(copy, chordal_tolerance, /*isRelative=*/false,
                                          angular_tolerance, /*isInParallel=*/false);
    if (!mesher.IsDone()) return Status::Unsupported("BRepMesh did not mesh the solid");
    TriangleMesh faces;
    int face_number = 0;
    for (TopExp_Explorer it(copy, TopAbs_FACE); it.More(); it.Next(), ++face_number) {
      if (!AppendFace(TopoDS::Face(it.Current()), faces))
        return Status::Unsupported("BRepMesh left face " + std::to_string(face_number) +
                                   " without triangles");
    }
    // Faces carry their own copies of the nodes on shared edges; BRepMesh puts them at the same
    // points, so welding exact duplicates joins the faces. Triangles that collapse (at a pole or
    // apex) enclose nothing and are dropped.
    TriangleMesh mesh = WeldIdentical(faces);
    std::erase_if(mesh.triangles, [](const std::array<std::uint32_t, 3>& t) {
      return t[0] == t[1] || t[1] == t[2] || t[2] == t[0];
    });
    return mesh;
  } catch (const Standard_Failure& failure) {
    return Status::Unsupported("BRepMesh failed: " + OcctMessage(failure));
  }
}

}  // namespace asbuilt
