// The sign of K against an independent inside test: CGAL's Side_of_triangle_mesh (ray casting)
// around tessellated OCCT solids with convex and concave edges — a reducing tee, where the
// branch meets the run in a concave saddle, and a slip-on flange, a ring with a bore.
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <gtest/gtest.h>

#include <random>

#include "algorithms/model/solids/solid.hpp"
#include "algorithms/update/distance_field.hpp"
#include "algorithms/update/mesh_measures.hpp"

namespace asbuilt {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;

TriangleMesh Tessellated(FeatureGeometry geometry) {
  Feature feature;
  feature.id = 1;
  feature.geometry = std::move(geometry);
  const auto solid = MakeSolid(feature);
  EXPECT_TRUE(solid.ok()) << solid.status().ToString();
  const auto mesh = solid->Tessellate(0.001);
  EXPECT_TRUE(mesh.ok()) << mesh.status().ToString();
  return {mesh->vertices, mesh->triangles};
}

// Points in the box enlarged by `margin`; how many our sign and ray casting disagree on.
std::size_t Disagreements(const TriangleMesh& closed, double margin, std::size_t* inside) {
  Mesh mesh;
  std::vector<Mesh::Vertex_index> v;
  for (const auto& p : closed.vertices)
    v.push_back(mesh.add_vertex({p[0], p[1], p[2]}));
  for (const auto& t : closed.triangles)
    mesh.add_face(v[t[0]], v[t[1]], v[t[2]]);
  const CGAL::Side_of_triangle_mesh<Mesh, Kernel> side(mesh);
  const auto model = DistanceModel::Build(closed).value();
  EXPECT_TRUE(model->is_signed());
  const MeshBox box = BoundingBox(closed);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  std::size_t differ = 0;
  *inside = 0;
  for (int i = 0; i < 20000; ++i) {
    std::array<double, 3> p;
    for (int k = 0; k < 3; ++k)
      p[k] = box.min[k] - margin + u(rng) * (box.max[k] - box.min[k] + 2 * margin);
    const auto where = side({p[0], p[1], p[2]});
    if (where == CGAL::ON_BOUNDARY) continue;
    const double d = model->Distance(p);
    if (std::abs(d) < 1e-9) continue;
    *inside += where == CGAL::ON_BOUNDED_SIDE ? 1 : 0;
    differ += (d < 0) != (where == CGAL::ON_BOUNDED_SIDE);
  }
  return differ;
}

TEST(DistanceSign, AgreesWithRayCastingAroundAReducingTee) {
  const TriangleMesh tee =
      Tessellated(TeeFeature{{0, 0, 0}, {1, 0, 0}, {0.5, 0, 0}, {0.5, 0.5, 0}, 0.2191, 0.1683});
  ASSERT_EQ(CountUnpairedEdges(tee), 0u);
  std::size_t inside = 0;
  EXPECT_EQ(Disagreements(tee, 0.05, &inside), 0u);
  EXPECT_GT(inside, 400u);  // the test sees both sides
}

TEST(DistanceSign, AgreesWithRayCastingAroundAFlangeRing) {
  const TriangleMesh flange =
      Tessellated(FlangeFeature{{0, 0, 0}, {0, 0, 1}, FlangeKind::kSlipOn, 0.4, 0.05, 0.2, 0, 0});
  ASSERT_EQ(CountUnpairedEdges(flange), 0u);
  std::size_t inside = 0;
  EXPECT_EQ(Disagreements(flange, 0.03, &inside), 0u);
  EXPECT_GT(inside, 400u);
}

}  // namespace
}  // namespace asbuilt
