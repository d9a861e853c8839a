#include "tools/simulator/scene_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace asbuilt::sim {
namespace {

// Appends to one mesh; indices are the mesh's.
class MeshBuilder {
 public:
  explicit MeshBuilder(ClosedMesh& mesh) : mesh_(mesh) {}

  std::uint32_t Vertex(const Vec3& v) {
    mesh_.vertices.push_back(v);
    return static_cast<std::uint32_t>(mesh_.vertices.size() - 1);
  }
  // Facets of no area (a sphere's quads at its poles) are left out.
  void Triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    const Vec3& p = mesh_.vertices[a];
    if ((mesh_.vertices[b] - p).cross(mesh_.vertices[c] - p).squaredNorm() <= 1e-24) return;
    mesh_.triangles.push_back({a, b, c});
  }
  // a, b, c, d counter-clockwise seen from the side the face looks to.
  void Quad(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
    Triangle(a, b, c);
    Triangle(a, c, d);
  }
  // A grid of (nu + 1) × (nv + 1) vertices at(i, j), i along u, j along v, faces looking to
  // du × dv. `closed_u`: the last column is the first (a full turn).
  template <typename At>
  void Grid(std::uint32_t nu, std::uint32_t nv, bool closed_u, At at) {
    const std::uint32_t columns = closed_u ? nu : nu + 1;
    const std::uint32_t first = static_cast<std::uint32_t>(mesh_.vertices.size());
    for (std::uint32_t j = 0; j <= nv; ++j)
      for (std::uint32_t i = 0; i < columns; ++i)
        Vertex(at(i, j));
    auto index = [&](std::uint32_t i, std::uint32_t j) {
      return first + j * columns + (i % columns);
    };
    for (std::uint32_t j = 0; j < nv; ++j)
      for (std::uint32_t i = 0; i < nu; ++i)
        Quad(index(i, j), index(i + 1, j), index(i + 1, j + 1), index(i, j + 1));
  }
  // A disk of `n` segments about `centre` in the plane of unit e1, e2, facing e1 × e2.
  void Disk(const Vec3& centre, const Vec3& e1, const Vec3& e2, double radius, std::uint32_t n) {
    const std::uint32_t c = Vertex(centre);
    const std::uint32_t first = static_cast<std::uint32_t>(mesh_.vertices.size());
    for (std::uint32_t i = 0; i < n; ++i) {
      const double a = 2 * kPi * i / n;
      Vertex(centre + radius * (std::cos(a) * e1 + std::sin(a) * e2));
    }
    for (std::uint32_t i = 0; i < n; ++i)
      Triangle(c, first + i, first + (i + 1) % n);
  }

 private:
  ClosedMesh& mesh_;
};

void MeshRectangle(const RectangleShape& s, MeshBuilder& b) {
  b.Quad(b.Vertex(s.corner), b.Vertex(s.corner + s.u), b.Vertex(s.corner + s.u + s.v),
         b.Vertex(s.corner + s.v));
}

void MeshBox(const BoxShape& s, MeshBuilder& b) {
  std::uint32_t v[8];
  for (int k = 0; k < 8; ++k) {
    const Vec3 sign((k & 1) ? 1 : -1, (k & 2) ? 1 : -1, (k & 4) ? 1 : -1);
    v[k] = b.Vertex(s.center + s.rotation * sign.cwiseProduct(s.half));
  }
  // Faces −x, +x, −y, +y, −z, +z, each counter-clockwise seen from outside.
  b.Quad(v[0], v[4], v[6], v[2]);
  b.Quad(v[1], v[3], v[7], v[5]);
  b.Quad(v[0], v[1], v[5], v[4]);
  b.Quad(v[2], v[6], v[7], v[3]);
  b.Quad(v[0], v[2], v[3], v[1]);
  b.Quad(v[4], v[5], v[7], v[6]);
}

// A surface of revolution about unit `axis` through `start`: radius r(t) at axial distance t
// ∈ [0, length]; the outer wall, with the end disks where `caps`.
void MeshRevolution(const Vec3& start, const Vec3& axis, double length, double r0, double r1,
                    bool caps, const SceneMeshOptions& o, MeshBuilder& b) {
  const Vec3 e1 = AnyPerpendicular(axis), e2 = axis.cross(e1);
  const std::uint32_t n = CircleSegments(std::max(r0, r1), o);
  b.Grid(n, 1, true, [&](std::uint32_t i, std::uint32_t j) {
    const double a = 2 * kPi * i / n, r = j == 0 ? r0 : r1;
    return Vec3(start + j * length * axis + r * (std::cos(a) * e1 + std::sin(a) * e2));
  });
  if (!caps) return;
  if (r0 > 0) b.Disk(start, e2, e1, r0, n);  // faces −axis
  if (r1 > 0) b.Disk(start + length * axis, e1, e2, r1, n);
}

void MeshSphere(const SphereShape& s, const SceneMeshOptions& o, MeshBuilder& b) {
  const std::uint32_t n = CircleSegments(s.radius, o), rings = std::max<std::uint32_t>(4, n / 2);
  // Longitude i, latitude j from the south pole: du × dv points outwards.
  b.Grid(n, rings, true, [&](std::uint32_t i, std::uint32_t j) {
    const double lon = 2 * kPi * i / n, lat = -0.5 * kPi + kPi * j / rings;
    return Vec3(s.center + s.radius * Vec3(std::cos(lat) * std::cos(lon),
                                           std::cos(lat) * std::sin(lon), std::sin(lat)));
  });
}

void MeshTorus(const TorusShape& s, const SceneMeshOptions& o, MeshBuilder& b) {
  const bool full = s.sweep >= 2 * kPi - 1e-9;
  const std::uint32_t around = CircleSegments(s.minor_radius, o);
  const std::uint32_t along = std::max<std::uint32_t>(
      1, static_cast<std::uint32_t>(
             std::ceil(CircleSegments(s.major_radius + s.minor_radius, o) * s.sweep / (2 * kPi))));
  const Vec3 e1 = s.frame.col(0), e2 = s.frame.col(1), e3 = s.frame.col(2);
  // i along the arc (φ), j round the tube (θ, from the arc's outside towards +axis): outward is
  // ∂φ × ∂θ (at φ = θ = 0: e2 × e3 = e1).
  const std::uint32_t columns = full ? along : along + 1;
  std::vector<std::uint32_t> index;
  index.reserve(std::size_t(columns) * around);
  for (std::uint32_t i = 0; i < columns; ++i) {
    const double phi = s.sweep * i / along;
    const Vec3 radial = std::cos(phi) * e1 + std::sin(phi) * e2;
    for (std::uint32_t j = 0; j < around; ++j) {
      const double theta = 2 * kPi * j / around;
      index.push_back(b.Vertex(s.center + s.major_radius * radial +
                               s.minor_radius * (std::cos(theta) * radial + std::sin(theta) * e3)));
    }
  }
  auto at = [&](std::uint32_t i, std::uint32_t j) {
    return index[std::size_t(i % columns) * around + j % around];
  };
  for (std::uint32_t i = 0; i < along; ++i)
    for (std::uint32_t j = 0; j < around; ++j)
      b.Quad(at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
}

// The object's mesh, or why it has none.
Status MeshObject(const SceneObject& object, const SceneMeshOptions& o, MeshBuilder& b) {
  const Shape& shape = object.shape;
  if (const auto* rectangle = std::get_if<RectangleShape>(&shape)) {
    MeshRectangle(*rectangle, b);
  } else if (const auto* box = std::get_if<BoxShape>(&shape)) {
    MeshBox(*box, b);
  } else if (const auto* sphere = std::get_if<SphereShape>(&shape)) {
    MeshSphere(*sphere, o, b);
  } else if (const auto* c = std::get_if<CylinderShape>(&shape)) {
    MeshRevolution(c->start, c->axis, c->length, c->radius, c->radius, c->caps, o, b);
  } else if (const auto* cone = std::get_if<ConeShape>(&shape)) {
    MeshRevolution(cone->start, cone->axis, cone->length, cone->start_radius, cone->end_radius,
                   cone->caps, o, b);
  } else if (const auto* torus = std::get_if<TorusShape>(&shape)) {
    MeshTorus(*torus, o, b);
  } else {
    return Status::InvalidArgument(std::string("a ") + ShapeTypeName(shape) +
                                   ", which has no bounded surface mesh here");
  }
  return Status::Ok();
}

}  // namespace

std::uint32_t CircleSegments(double radius, const SceneMeshOptions& options) {
  double n = options.max_segments;
  if (radius > options.chord_error_m)
    n = std::ceil(kPi / std::acos(1.0 - options.chord_error_m / radius));
  return static_cast<std::uint32_t>(
      std::clamp<double>(n, options.min_segments, options.max_segments));
}

Result<ClosedMesh> MeshSceneSurfaces(const Scene& scene, const SceneMeshOptions& options) {
  if (!(options.chord_error_m > 0) || options.min_segments < 3 ||
      options.max_segments < options.min_segments)
    return Status::InvalidArgument(
        "scene mesh: the chord error must be positive and the segments "
        "at least 3, min ≤ max");
  ClosedMesh mesh;
  MeshBuilder builder(mesh);
  for (std::size_t k = 0; k < scene.objects.size(); ++k) {
    const SceneObject& object = scene.objects[k];
    Status status = object.subtract_from.empty()
                        ? MeshObject(object, options, builder)
                        : Status::InvalidArgument("a cutter of other objects (csg)");
    if (!status.ok())
      return Status::InvalidArgument("scene '" + scene.name + "': object " + std::to_string(k) +
                                     " (" + object.name + ") is " + status.message());
  }
  return mesh;
}

}  // namespace asbuilt::sim
