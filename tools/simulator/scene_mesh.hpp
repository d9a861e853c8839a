// The surfaces of a scene's objects as one triangle mesh: the design model of a scene without an
// undamaged solid (the hall, the pipe rack), which `simulate --model-out` writes and
// `register --to-model` registers a scan to (issue 21).
//
// Owns: the triangulation of every bounded shape the built-in scenes build from — rectangles and
// boxes exactly, spheres, cylinders, cones and torus parts as facets within a chord error of the
// true surface (vertices on it; a chord at most `chord_error_m` inside along each curvature, so a
// facet of a doubly curved sphere or torus up to twice that at its middle). Facets wind
// counter-clockwise seen from outside (a rectangle: from the side u × v points to); open tubes
// (a pipe, an elbow) are their outer wall only, caps where the shape has them. Not a solid: the
// objects overlap and touch as in the scene (a column stands on its plinth), so the mesh is a
// surface model, not one closed shell. Shapes it cannot make a bounded mesh of — the infinite
// plane, height fields, prisms, polygons — and cutters (csg.hpp) are an error naming the object.
// Thread-safety: pure functions.
#pragma once

#include <cstdint>

#include "storage/status.hpp"
#include "tools/simulator/scene.hpp"

namespace asbuilt::sim {

struct SceneMeshOptions {
  double chord_error_m = 0.0005;  // a chord's largest distance from the curved surface
  std::uint32_t min_segments = 8, max_segments = 512;  // around a circle
};

// Segments around a circle of `radius` so that a chord lies within `chord_error_m` of the arc:
// r (1 − cos(π/n)) ≤ e, clamped to the options' range.
std::uint32_t CircleSegments(double radius, const SceneMeshOptions& options);

// Every object of `scene` (its shapes prepared, as BuiltinScene and LoadSceneFile leave them);
// kInvalidArgument naming the first object whose shape has no bounded mesh or that cuts others.
Result<ClosedMesh> MeshSceneSurfaces(const Scene& scene, const SceneMeshOptions& options = {});

}  // namespace asbuilt::sim
