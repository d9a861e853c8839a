#include "tools/simulator/slab_model.hpp"

#include <string>

namespace asbuilt::sim {
namespace {

// Corners counter-clockwise seen from above (+z).
std::array<Vec3, 4> Corners(const Slab& slab, double z) {
  const Vec2 h = 0.5 * slab.size;
  const Vec2& c = slab.center;
  return {Vec3(c.x() - h.x(), c.y() - h.y(), z), Vec3(c.x() + h.x(), c.y() - h.y(), z),
          Vec3(c.x() + h.x(), c.y() + h.y(), z), Vec3(c.x() - h.x(), c.y() + h.y(), z)};
}

}  // namespace

Status ValidateSlabModel(const SlabModel& model) {
  if (model.slabs.empty()) return Status::BadInput("a slab model needs at least one slab");
  for (std::size_t k = 0; k < model.slabs.size(); ++k) {
    const Slab& s = model.slabs[k];
    const std::string who = "slab " + std::to_string(k);
    if (!(s.size.x() > 0 && s.size.y() > 0 && s.z1 > s.z0))
      return Status::BadInput(who + ": needs positive extents");
    if (k == 0) continue;
    const Slab& below = model.slabs[k - 1];
    if (s.z0 != below.z1)
      return Status::BadInput(who + ": does not start where the one below ends");
    const Vec2 lo = s.center - 0.5 * s.size, hi = s.center + 0.5 * s.size;
    const Vec2 blo = below.center - 0.5 * below.size, bhi = below.center + 0.5 * below.size;
    if (!((lo.array() > blo.array()).all() && (hi.array() < bhi.array()).all()))
      return Status::BadInput(who + ": not strictly inside the footprint of the slab below");
  }
  std::size_t previous = 0;
  for (std::size_t end : model.layer_ends) {
    if (end <= previous) return Status::BadInput("layer ends must increase");
    previous = end;
  }
  if (previous != model.slabs.size())
    return Status::BadInput("the last layer must end at the slab count");
  return Status::Ok();
}

double SlabVolume(const SlabModel& model, std::size_t first, std::size_t end) {
  double volume = 0;
  for (std::size_t k = first; k < end; ++k) {
    const Slab& s = model.slabs[k];
    volume += s.size.x() * s.size.y() * (s.z1 - s.z0);
  }
  return volume;
}

ClosedMesh BuildSlabMesh(const SlabModel& model, std::size_t first, std::size_t end) {
  ClosedMesh mesh;
  // Per slab its 4 bottom corners then its 4 top corners.
  auto base = [&](std::size_t k) { return static_cast<std::uint32_t>(8 * (k - first)); };
  for (std::size_t k = first; k < end; ++k) {
    for (const Vec3& v : Corners(model.slabs[k], model.slabs[k].z0))
      mesh.vertices.push_back(v);
    for (const Vec3& v : Corners(model.slabs[k], model.slabs[k].z1))
      mesh.vertices.push_back(v);
  }
  auto quad = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
    mesh.triangles.push_back({a, b, c});
    mesh.triangles.push_back({a, c, d});
  };
  const std::uint32_t b0 = base(first);
  quad(b0 + 0, b0 + 3, b0 + 2, b0 + 1);  // bottom, facing −z
  for (std::size_t k = first; k < end; ++k) {
    const std::uint32_t bottom = base(k), top = bottom + 4;
    for (std::uint32_t i = 0; i < 4; ++i) {
      const std::uint32_t j = (i + 1) % 4;
      quad(bottom + i, bottom + j, top + j, top + i);  // side wall, facing outwards
      // The ring of slab k's top around slab k+1's bottom corners, facing +z.
      if (k + 1 < end) quad(top + i, top + j, base(k + 1) + j, base(k + 1) + i);
    }
  }
  const std::uint32_t t = base(end - 1) + 4;
  quad(t + 0, t + 1, t + 2, t + 3);  // top, facing +z
  return mesh;
}

}  // namespace asbuilt::sim
