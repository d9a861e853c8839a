// Subtractive objects (constructive solid geometry, difference only): a scene object whose
// `subtract_from` lists other objects is a convex cutter — a box, a sphere or a prism — that
// removes its volume from those closed solids (a breach, a cavity). Added material needs no
// machinery: a solid beside or overlapping others is their union under nearest-hit casting.
//
// Owns: the rules (which shapes may cut, which may be cut), the ray–cutter interval, the point
// membership test of a closed solid, and the scene check ValidateSubtractions. RayCaster
// (bvh.hpp) uses them: a hit on a target inside one of its cutters is skipped, and where the ray
// leaves the union of that target's cutters (overlapping cutters chain) is the surface if that
// point lies inside the target (Roth 1982, "Ray casting for modeling solids": the visible
// surface of A − ∪B is A's entry outside ∪B or ∪B's exit inside A).
// Thread-safety: pure functions of immutable, prepared shapes.
#pragma once

#include <vector>

#include "storage/status.hpp"
#include "tools/simulator/scene.hpp"

namespace asbuilt::sim {

// Box, sphere or prism: convex, so a ray meets it in one interval.
bool IsCutterShape(const Shape& shape);
// Box, sphere, prism, height field, capped cylinder: closed solids with an inside.
bool IsClosedSolid(const Shape& shape);

// The ray's interval in a cutter shape; false when its line misses it. REQUIRES IsCutterShape.
bool CutterInterval(const Shape& shape, const Ray& ray, RayInterval& out);

// p inside (or on) the closed solid. REQUIRES IsClosedSolid.
bool SolidContains(const Shape& shape, const Vec3& p);

// Every subtract_from names another object (by index) that is a closed solid and no cutter, and
// every cutter is a cutter shape; the error names the object and what is wrong.
Status ValidateSubtractions(const std::vector<SceneObject>& objects);

}  // namespace asbuilt::sim
