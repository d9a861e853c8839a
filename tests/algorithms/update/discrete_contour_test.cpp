// The discrete contour (seed 001 §4.5) and the threshold baseline on synthetic sectors: a plane
// grid with dents and bumps of known extent, K their depth; several regions at once; the
// contour against the baseline where K has drop-outs; the region patches and their sides; and
// the bad seeds (empty, on K ≈ 0).
#include "algorithms/update/discrete_contour.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "algorithms/update/region_mesh.hpp"

namespace asbuilt {
namespace {

constexpr double kStep = 0.05;  // grid spacing, m

struct Dent {
  double cx, cy, radius, depth;  // depth < 0: removed, > 0: added
};

// An n × n plane grid at z = 0 with the dents pushed along z; K is the offset from the plane.
// A vertex is "in" a dent when its centre distance is below the radius.
SectorMesh Plane(int n, const std::vector<Dent>& dents) {
  SectorMesh s;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = i * kStep, y = j * kStep;
      double z = 0;
      for (const Dent& d : dents)
        if (std::hypot(x - d.cx, y - d.cy) < d.radius) z = d.depth;
      s.mesh.vertices.push_back({x, y, z});
      s.k.push_back(z);
      s.scan.push_back(0);
      s.cell.push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)});
      s.handle.push_back({});
    }
  auto at = [n](int i, int j) { return static_cast<std::uint32_t>(j * n + i); };
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      s.mesh.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      s.mesh.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  s.normal = VertexNormals(s.mesh);
  return s;
}

std::set<std::uint32_t> Truth(const SectorMesh& s, const Dent& d) {
  std::set<std::uint32_t> out;
  for (std::uint32_t v = 0; v < s.size(); ++v) {
    const auto& p = s.mesh.vertices[v];
    if (std::hypot(p[0] - d.cx, p[1] - d.cy) < d.radius) out.insert(v);
  }
  return out;
}

double IoU(const std::vector<std::uint32_t>& found, const std::set<std::uint32_t>& truth) {
  std::size_t both = 0;
  for (const std::uint32_t v : found)
    both += truth.count(v);
  return static_cast<double>(both) / static_cast<double>(found.size() + truth.size() - both);
}

std::uint32_t Nearest(const SectorMesh& s, double x, double y) {
  std::uint32_t best = 0;
  for (std::uint32_t v = 1; v < s.size(); ++v)
    if (std::hypot(s.mesh.vertices[v][0] - x, s.mesh.vertices[v][1] - y) <
        std::hypot(s.mesh.vertices[best][0] - x, s.mesh.vertices[best][1] - y))
      best = v;
  return best;
}

TEST(DiscreteContour, ExternalForceHasTheSeedsPassBand) {
  const ContourParams p = ResolveParams(Plane(3, {}).mesh, {});
  EXPECT_NEAR(ExternalForce(0.1, p), 0.86, 1e-9);  // §4.5: 0.1 m ↦ 0.86
  EXPECT_NEAR(ExternalForce(-0.1, p), 0.86, 1e-9);
  EXPECT_EQ(ExternalForce(0, p), 0);
  EXPECT_LT(ExternalForce(0.02, p), 0.05);
  EXPECT_NEAR(p.beta, -ContourResolution(Plane(3, {}).mesh), 1e-12);
  EXPECT_LT(p.beta, 0);  // expanding
}

TEST(DiscreteContour, ExpandsFromOnePixelToTheDentItLiesIn) {
  const Dent dent{1.5, 1.4, 0.5, -0.2};
  const SectorMesh s = Plane(60, {dent});
  const auto seg = SegmentByContour(s, {{Nearest(s, 1.5, 1.4)}}, {});
  ASSERT_TRUE(seg.ok()) << seg.status().ToString();
  ASSERT_EQ(seg->regions.size(), 1u);
  const SegmentedRegion& r = seg->regions[0];
  EXPECT_TRUE(r.converged);
  EXPECT_GT(r.iterations, 3u);
  EXPECT_LT(r.iterations, 200u);
  EXPECT_GE(IoU(r.vertices, Truth(s, dent)), 0.95)
      << r.vertices.size() << " vs " << Truth(s, dent).size();
  const auto patches = ExtractRegionMesh(s, seg->region);
  ASSERT_TRUE(patches.ok()) << patches.status().ToString();
  ASSERT_EQ(patches->size(), 1u);
  EXPECT_EQ((*patches)[0].side, RegionSide::kRemoved);
  EXPECT_NEAR((*patches)[0].mean_k, -0.2, 0.02);
  EXPECT_NEAR((*patches)[0].peak_k, -0.2, 1e-12);
  EXPECT_NEAR((*patches)[0].area, M_PI * 0.25, 0.15);
}

TEST(DiscreteContour, SeveralRegionsAtOnceFromThresholdComponents) {
  const Dent removed{0.8, 0.8, 0.35, -0.15}, added{2.1, 1.9, 0.45, 0.3};
  const SectorMesh s = Plane(60, {removed, added});
  std::uint64_t dropped = 0;
  const auto seeds = ThresholdComponents(s, 0.05, 10, &dropped);
  ASSERT_EQ(seeds.size(), 2u);
  EXPECT_EQ(dropped, 0u);
  const auto seg = SegmentByContour(s, seeds, {});
  ASSERT_TRUE(seg.ok()) << seg.status().ToString();
  ASSERT_EQ(seg->regions.size(), 2u);
  // Largest first: the added bump is region 1.
  EXPECT_GE(IoU(seg->regions[0].vertices, Truth(s, added)), 0.95);
  EXPECT_GE(IoU(seg->regions[1].vertices, Truth(s, removed)), 0.95);
  EXPECT_EQ(seg->overlapping, 0u);
  const auto patches = ExtractRegionMesh(s, seg->region).value();
  ASSERT_EQ(patches.size(), 2u);
  EXPECT_EQ(patches[0].side, RegionSide::kAdded);
  EXPECT_EQ(patches[1].side, RegionSide::kRemoved);
  const auto baseline = SegmentByThreshold(s, 0.05, 10);
  ASSERT_TRUE(baseline.ok());
  EXPECT_DOUBLE_EQ(IoU(baseline->regions[0].vertices, Truth(s, added)), 1.0);
}

// Drop-outs inside the dent (K ≈ 0 at one vertex in 25, as a scan's noisy cells give) and a thin
// line of high K leaving it: the threshold leaves a hole at every drop-out and keeps the line's
// first cells with the dent; the contour closes over the drop-outs inside and does not follow the
// line (its curvature force holds it back).
TEST(DiscreteContour, ClosesOverDropOutsTheThresholdLeaves) {
  const Dent dent{1.5, 1.5, 0.6, -0.25};
  SectorMesh s = Plane(60, {dent});
  const auto truth = Truth(s, dent);
  std::vector<std::uint32_t> inner_dropouts;  // two cells or more inside the rim
  for (const std::uint32_t v : truth)
    if ((v * 2654435761u) % 25 == 0) {
      s.k[v] = 0.001;
      const auto& p = s.mesh.vertices[v];
      if (std::hypot(p[0] - dent.cx, p[1] - dent.cy) < dent.radius - 2 * kStep)
        inner_dropouts.push_back(v);
    }
  ASSERT_GT(inner_dropouts.size(), 10u);
  std::vector<std::uint32_t> line;
  for (int i = 0; i < 12; ++i) {  // a one-vertex line 12 cells long out of the dent's right side
    line.push_back(Nearest(s, 2.1 + i * kStep, 1.5));
    s.k[line.back()] = -0.25;
  }
  const auto contour = SegmentByContour(s, {{Nearest(s, 1.5, 1.5)}}, {});
  ASSERT_TRUE(contour.ok()) << contour.status().ToString();
  const auto baseline = SegmentByThreshold(s, 0.05, 10);
  ASSERT_TRUE(baseline.ok()) << baseline.status().ToString();
  const auto in = [](const SegmentedRegion& r, std::uint32_t v) {
    return std::binary_search(r.vertices.begin(), r.vertices.end(), v);
  };
  std::size_t contour_holes = 0, baseline_holes = 0;
  for (const std::uint32_t v : inner_dropouts) {
    contour_holes += in(contour->regions[0], v) ? 0 : 1;
    baseline_holes += in(baseline->regions[0], v) ? 0 : 1;
  }
  // The contour closes over all but a few (a drop-out on its way stops a point).
  EXPECT_LE(contour_holes * 5, inner_dropouts.size())
      << contour_holes << " of " << inner_dropouts.size();
  EXPECT_EQ(baseline_holes, inner_dropouts.size());
  std::size_t contour_line = 0, baseline_line = 0;
  for (const std::uint32_t v : line) {
    contour_line += in(contour->regions[0], v) ? 1 : 0;
    baseline_line += in(baseline->regions[0], v) ? 1 : 0;
  }
  EXPECT_LE(contour_line, 2u);
  EXPECT_EQ(baseline_line, line.size());
  // Overall the two score alike (the contour, held at K ≈ 0, also stops at drop-outs on the
  // rim): its gain is where the errors are, not the IoU.
  EXPECT_GE(IoU(contour->regions[0].vertices, truth), 0.95);
}

TEST(DiscreteContour, SeedOnFlatGroundOrEmptyIsAClearError) {
  const SectorMesh s = Plane(40, {{1.0, 1.0, 0.3, -0.2}});
  const auto flat = SegmentByContour(s, {{Nearest(s, 0.2, 0.2)}}, {});
  EXPECT_EQ(flat.status().code(), StatusCode::kBadInput);
  EXPECT_NE(flat.status().ToString().find("K ≈ 0"), std::string::npos) << flat.status().ToString();
  const auto empty = SegmentByContour(s, {{}}, {});
  EXPECT_EQ(empty.status().code(), StatusCode::kBadInput);
  EXPECT_NE(empty.status().ToString().find("holds no mesh vertex"), std::string::npos);
  EXPECT_EQ(SegmentByContour(s, {}, {}).status().code(), StatusCode::kBadInput);
  EXPECT_EQ(SegmentByThreshold(s, 0.5, 10).status().code(), StatusCode::kBadInput);
  EXPECT_EQ(ExtractRegionMesh(s, std::vector<std::uint32_t>(s.size(), 0)).status().code(),
            StatusCode::kBadInput);
  // A region of one vertex spans no triangle.
  std::vector<std::uint32_t> lone(s.size(), 0);
  lone[Nearest(s, 1.0, 1.0)] = 1;
  const auto patch = ExtractRegionMesh(s, lone);
  EXPECT_EQ(patch.status().code(), StatusCode::kBadInput);
  EXPECT_NE(patch.status().ToString().find("spans no triangle"), std::string::npos);
}

}  // namespace
}  // namespace asbuilt
