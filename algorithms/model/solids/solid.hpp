// Solid: the B-rep of one feature (seed 000 §5.3) — a typed, OCCT-free handle over an
// OpenCASCADE shape, as FreeCAD's Part module keeps OCCT behind a typed layer.
//
// Owns: making a feature's solid from its parameters (storage/feature.hpp), and what callers ask of
// a solid: its volume and surface area (BRepGProp), validity (BRepCheck_Analyzer), bounding box and
// a tessellation at a chordal tolerance (BRepMesh_IncrementalMesh). OCCT stays inside the .cpp
// files; nothing here throws: OCCT's Standard_Failure is caught and becomes a Status that names the
// feature (its id, name and type) and what is wrong.
// Thread-safety: a Solid is immutable after it is made (copies share the shape); every const member
// may be called from several threads at once (Tessellate meshes a copy of the topology). Making
// solids of different features in parallel is safe.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>

#include "algorithms/model/solids/triangle_mesh.hpp"
#include "storage/feature.hpp"
#include "storage/status.hpp"

namespace asbuilt {

struct SolidBounds {
  Vec3 min{}, max{};
};

class Solid {
 public:
  struct Shape;  // the OCCT shape; defined in solid_shape.hpp, which only this target's .cpp
                 // include

  explicit Solid(std::shared_ptr<const Shape> shape);

  double Volume() const;
  double SurfaceArea() const;
  // Ok, or kUnsupported saying which check of BRepCheck_Analyzer failed (and on how many
  // sub-shapes): a solid a CAD system would reject.
  Status Check() const;
  // The number of closed solids in it (a union of disjoint parts has several).
  int SolidCount() const;
  // The axis-aligned box of the exact geometry (not enlarged by tolerances).
  SolidBounds Bounds() const;
  // Triangles whose distance to the surface is at most `chordal_tolerance` (metres; > 0) and whose
  // normals turn by at most `angular_tolerance` (radians) between neighbours; vertices shared
  // across faces, triangles wound counter-clockwise seen from outside. kInvalidArgument for a
  // tolerance ≤ 0, kUnsupported where a face would not mesh.
  Result<TriangleMesh> Tessellate(double chordal_tolerance, double angular_tolerance = 0.5) const;

  const Shape& shape() const { return *shape_; }

 private:
  std::shared_ptr<const Shape> shape_;
};

// The solid of a feature that is not a Boolean. kInvalidArgument naming the feature and the
// parameter for degenerate input (a zero or negative diameter or length, a direction that is not a
// unit vector or not perpendicular where it must be, an elbow angle outside (0, π] or a bend radius
// not above the tube's radius, a polygon with fewer than 3 vertices, a repeated vertex, crossing
// edges or no area; a Boolean, whose operands this overload does not have); kUnsupported when OCCT
// fails or the result does not pass its check.
Result<Solid> MakeSolid(const Feature& feature);

// Operands of a Boolean by feature id; nullptr when the model has none with that id.
using FeatureLookup = std::function<const Feature*(std::uint64_t id)>;

// As above, and a Boolean from its operands (found by `lookup`, nested Booleans too): union,
// difference (the first minus the rest) or intersection of all. kInvalidArgument when it has fewer
// than 2 operands, an operand is missing or refers back to the Boolean; kUnsupported when OCCT
// cannot do it or the result is empty or invalid.
Result<Solid> MakeSolid(const Feature& feature, const FeatureLookup& lookup);

// As above, the operands looked up by id in `model`.
Result<Solid> MakeSolid(const Feature& feature, std::span<const Feature> model);

// "feature 17 'line 3 elbow 2' (elbow)": how errors name a feature.
std::string DescribeFeature(const Feature& feature);

}  // namespace asbuilt
