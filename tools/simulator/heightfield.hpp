// Height-field solid: an irregular surface (damaged masonry, eroded steps, a breach cavity)
// closed into a block so that it can stand in for a wall or a terrace.
//
// Owns: HeightFieldShape — its heights (explicit, or procedural: fractal value noise, elliptic
// dents, edge erosion, all deterministic from the parameters), validation and exact ray
// intersection with the piecewise-linear surface (two triangles per grid cell, diagonal from
// node (i, j) to (i+1, j+1)) and the block's flat side walls and bottom.
// Local frame: u = rotation.col(0), v = rotation.col(1), w = rotation.col(2) (the surface's
// outward direction); `origin` is the corner (u, v, w) = (0, 0, 0). The solid is
// {0 ≤ u ≤ size_u, 0 ≤ v ≤ size_v, -base ≤ w ≤ h(u, v)}.
// Thread-safety: immutable after Prepare(); Intersect()/Bounds() const, callable concurrently.
#pragma once

#include <cstdint>
#include <vector>

#include "tools/simulator/geometry.hpp"

namespace asbuilt::sim {

struct HeightFieldNoise {
  double amplitude = 0;   // m, peak of the first octave
  double wavelength = 1;  // m, lattice spacing of the first octave
  int octaves = 3;        // each next octave: half the wavelength, half the amplitude
  std::uint64_t seed = 1;
};

// An elliptic cavity: depth·sqrt(1 - q) removed where q = ((u-cu)/ru)² + ((v-cv)/rv)² < 1
// (steep rims, like a breach in a wall).
struct HeightFieldDent {
  Vec2 center = Vec2::Zero();
  Vec2 radius = Vec2::Ones();
  double depth = 0;
};

// Worn edges: depth·(1 - s/width)² removed at distance s < width from the footprint's border.
struct HeightFieldErosion {
  double width = 0;
  double depth = 0;
};

struct HeightFieldShape {
  Vec3 origin = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();
  Vec2 size = Vec2::Ones();  // footprint along u and v, m
  double cell = 0.05;        // target grid spacing, m (procedural heights)
  double base = 1.0;         // depth of the block below w = 0, m
  HeightFieldNoise noise;
  std::vector<HeightFieldDent> dents;
  HeightFieldErosion erosion;
  // Optional explicit node heights, (rows = nodes along v) × (nodes along u), row-major; when
  // set, the grid follows its dimensions and `cell`, noise, dents and erosion are not used.
  std::vector<std::vector<double>> explicit_heights;

  // Derived by Prepare().
  int cells_u = 1, cells_v = 1;
  double du = 1, dv = 1;
  double height_min = 0, height_max = 0;
  std::vector<double> heights;   // (cells_v + 1) × (cells_u + 1) nodes
  std::vector<double> cell_min;  // cells_v × cells_u
  std::vector<double> cell_max;

  Status Prepare();
  bool Intersect(const Ray& ray, double tmin, double tmax, Hit& hit) const;
  Aabb Bounds() const;

  // Height of the triangulated surface at (u, v) inside the footprint.
  double SurfaceHeight(double u, double v) const;
  double NodeHeight(int i, int j) const {
    return heights[static_cast<std::size_t>(j) * (cells_u + 1) + i];
  }
  // The procedural height before clamping (noise - dents - erosion); used by Prepare().
  double ProceduralHeight(double u, double v) const;

 private:
  bool IntersectCell(int i, int j, const Vec3& o, const Vec3& d, double t0, double t1,
                     Hit& hit) const;
};

}  // namespace asbuilt::sim
