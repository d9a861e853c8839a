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
#include <Poly_PolygonOnTriangulation.hxx>
#include <Poly_Triangulation.hxx>
#include <TColStd_Array1OfInteger.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Edge.hxx>
#include <TopoDS_Face.hxx>
#include <TopoDS_Vertex.hxx>
#include <sstream>
#include <unordered_map>
#include <vector>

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
  for (TopExp_Explorer it(shape_->shape, TopAbs_SOLID); it.More(); it.Next())
    ++count;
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
          while (!first.empty() && (first.back() == '\n' || first.back() == ' '))
            first.pop_back();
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
    // Parallel (OCCT 7.6's BRepCheck_Analyzer runs its per-sub-shape checks on OSD_Parallel's
    // threads): the check is most of a faceted B-rep's M→S (update-solid's stage 7), and the
    // sub-shapes' checks are independent.
    BRepCheck_Analyzer analyzer(shape, /*GeomControls=*/Standard_True, /*theIsParallel=*/true);
    if (!analyzer.IsValid())
      return Status::Unsupported("invalid B-rep: " + CheckFailures(analyzer, shape));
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

// Joins the faces' triangulations into one mesh. Each face keeps its own copies of the nodes on
// its boundary; the k-th node of an edge's polygon is the same point in every face the edge bounds
// (BRepMesh discretises an edge once), and its ends are the edge's vertices, so nodes are merged
// by topology, not by position: (edge, k) and vertex keys. A degenerated edge (a pole, an apex) is
// all its vertex.
class MeshJoiner {
 public:
  explicit MeshJoiner(const TopoDS_Shape& shape) {
    TopExp::MapShapes(shape, TopAbs_EDGE, edges_);
    TopExp::MapShapes(shape, TopAbs_VERTEX, vertices_);
  }

  // False when the face has no triangulation.
  bool Add(const TopoDS_Face& face) {
    TopLoc_Location location;
    const Handle(Poly_Triangulation) triangulation = BRep_Tool::Triangulation(face, location);
    if (triangulation.IsNull()) return false;
    const gp_Trsf& placement = location.Transformation();
    std::vector<std::int64_t> global(static_cast<std::size_t>(triangulation->NbNodes()) + 1, -1);
    for (TopExp_Explorer it(face, TopAbs_EDGE); it.More(); it.Next()) {
      const TopoDS_Edge& edge = TopoDS::Edge(it.Current());
      const Handle(Poly_PolygonOnTriangulation)& polygon =
          BRep_Tool::PolygonOnTriangulation(edge, triangulation, location);
      if (polygon.IsNull()) continue;
      const TColStd_Array1OfInteger& nodes = polygon->Nodes();
      TopoDS_Vertex first, last;
      TopExp::Vertices(edge, first, last, /*CumOri=*/false);
      const bool degenerated = BRep_Tool::Degenerated(edge);
      for (int k = nodes.Lower(); k <= nodes.Upper(); ++k) {
        std::uint64_t key;
        if (degenerated || k == nodes.Lower())
          key = VertexKey(first);
        else if (k == nodes.Upper())
          key = VertexKey(last);
        else
          key = (std::uint64_t{static_cast<std::uint32_t>(edges_.FindIndex(edge))} << 32) |
                static_cast<std::uint32_t>(k);
        global[static_cast<std::size_t>(nodes(k))] =
            Shared(key, triangulation->Node(nodes(k)).Transformed(placement));
      }
    }
    for (int i = 1; i <= triangulation->NbNodes(); ++i) {
      if (global[static_cast<std::size_t>(i)] >= 0) continue;
      global[static_cast<std::size_t>(i)] =
          NewVertex(triangulation->Node(i).Transformed(placement));
    }
    const bool reversed = face.Orientation() == TopAbs_REVERSED;
    for (int i = 1; i <= triangulation->NbTriangles(); ++i) {
      int a = 0, b = 0, c = 0;
      triangulation->Triangle(i).Get(a, b, c);
      if (reversed) std::swap(b, c);
      const std::array<std::uint32_t, 3> t = {
          static_cast<std::uint32_t>(global[static_cast<std::size_t>(a)]),
          static_cast<std::uint32_t>(global[static_cast<std::size_t>(b)]),
          static_cast<std::uint32_t>(global[static_cast<std::size_t>(c)])};
      // A triangle collapsed onto a pole or an apex encloses nothing.
      if (t[0] != t[1] && t[1] != t[2] && t[2] != t[0]) mesh_.triangles.push_back(t);
    }
    return true;
  }

  TriangleMesh Take() { return std::move(mesh_); }

 private:
  // Vertex keys sit above every (edge, k) key: edge indices stay below 2^31.
  std::uint64_t VertexKey(const TopoDS_Vertex& vertex) const {
    return (std::uint64_t{1} << 63) | static_cast<std::uint64_t>(vertices_.FindIndex(vertex));
  }
  std::int64_t Shared(std::uint64_t key, const gp_Pnt& p) {
    const auto [at, inserted] = shared_.emplace(key, 0);
    if (inserted) at->second = NewVertex(p);
    return at->second;
  }
  std::int64_t NewVertex(const gp_Pnt& p) {
    mesh_.vertices.push_back({p.X(), p.Y(), p.Z()});
    return static_cast<std::int64_t>(mesh_.vertices.size() - 1);
  }

  TopTools_IndexedMapOfShape edges_, vertices_;
  std::unordered_map<std::uint64_t, std::int64_t> shared_;
  TriangleMesh mesh_;
};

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
    MeshJoiner joiner(copy);
    int face_number = 0;
    for (TopExp_Explorer it(copy, TopAbs_FACE); it.More(); it.Next(), ++face_number) {
      if (!joiner.Add(TopoDS::Face(it.Current())))
        return Status::Unsupported("BRepMesh left face " + std::to_string(face_number) +
                                   " without triangles");
    }
    return joiner.Take();
  } catch (const Standard_Failure& failure) {
    return Status::Unsupported("BRepMesh failed: " + OcctMessage(failure));
  }
}

}  // namespace asbuilt
