// asbuilt_bench_solid_update [--brep] [--boolean --model S.off] [--dir DIR] [--kernel both|epick|
// epeck]: seed 001 stages 7 and 8 (issue 22).
//   --brep: mesh → solid (algorithms/update/mesh_solid.hpp: validity check, then the B-rep built
//     on the mesh's topology, model/solids/mesh_brep.hpp) of UV spheres (nothing coplanar: one
//     face per triangle) and subdivided boxes with a dented patch (five flat sides and a flat top
//     with a hole merged) of about 1 k, 10 k and 100 k triangles: seconds, triangles/s, faces,
//     and the STEP writing time.
//   --boolean: H = S − G* (algorithms/update/solid_boolean.hpp) of the model S (the simulator's
//     `--model-out` of monument-damaged), remeshed isotropically to 0.05 m edges (CGAL
//     PMP::isotropic_remeshing, here only), minus a G* of about 10 k and 100 k triangles (a UV
//     ellipsoid through the model's top corner), with each kernel: seconds of the check, the
//     corefinement and the result's check; then H to STEP (mesh → solid and writing).
// One JSON line per measurement.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/detect_features.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Surface_mesh.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "algorithms/model/solids/mesh_brep.hpp"
#include "algorithms/model/solids/model_export.hpp"
#include "algorithms/update/mesh_input.hpp"
#include "algorithms/update/mesh_measures.hpp"
#include "algorithms/update/mesh_solid.hpp"
#include "algorithms/update/solid_boolean.hpp"
#include "tests/algorithms/update/test_meshes.hpp"

namespace {

using namespace asbuilt;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

void Emit(const nlohmann::json& line) {
  std::printf("%s\n", line.dump().c_str());
}

int BenchBrep(const std::string& dir, int only) {
  struct Case {
    std::string name;
    TriangleMesh mesh;
  };
  const std::vector<Case> cases = {
      {"sphere", test::SphereMesh(1, 16, 32)},   {"sphere", test::SphereMesh(1, 50, 101)},
      {"sphere", test::SphereMesh(1, 158, 317)}, {"dented box", test::DentedBoxMesh(9)},
      {"dented box", test::DentedBoxMesh(29)},   {"dented box", test::DentedBoxMesh(91)}};
  for (std::size_t k = 0; k < cases.size(); ++k) {
    if (only >= 0 && static_cast<int>(k) != only) continue;
    const Case& c = cases[k];
    const Clock::time_point start = Clock::now();
    const std::clock_t cpu = std::clock();
    Result<MeshSolid> made = MeshToSolid(c.mesh);
    const double seconds = Seconds(start);
    const double cpu_seconds = static_cast<double>(std::clock() - cpu) / CLOCKS_PER_SEC;
    if (!made.ok()) {
      std::fprintf(stderr, "%s: %s\n", c.name.c_str(), made.status().ToString().c_str());
      return 1;
    }
    const std::string path = (std::filesystem::path(dir) / "brep.step").string();
    const Clock::time_point write = Clock::now();
    const std::clock_t write_cpu = std::clock();
    const Status written = WriteStepSolid(made.value().solid, c.name, path);
    const double write_seconds = Seconds(write);
    const double write_cpu_seconds = static_cast<double>(std::clock() - write_cpu) / CLOCKS_PER_SEC;
    std::filesystem::remove(path);
    if (!written.ok()) {
      std::fprintf(stderr, "%s: %s\n", c.name.c_str(), written.ToString().c_str());
      return 1;
    }
    Emit({{"bench", "mesh_to_solid"},
          {"mesh", c.name},
          {"triangles", c.mesh.triangles.size()},
          {"faces", made.value().faces},
          {"merged_faces", made.value().merged_faces},
          {"seconds", seconds},
          {"cpu_seconds", cpu_seconds},
          {"triangles_per_cpu_s", c.mesh.triangles.size() / cpu_seconds},
          {"step_write_seconds", write_seconds},
          {"step_write_cpu_seconds", write_cpu_seconds}});
  }
  return 0;
}

namespace PMP = CGAL::Polygon_mesh_processing;
using Epick = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalMesh = CGAL::Surface_mesh<Epick::Point_3>;

// The model's triangles split isotropically to `edge` metres (CGAL PMP::isotropic_remeshing, 3
// iterations; its flat faces stay flat): M^S at a sector's resolution.
TriangleMesh Remeshed(const TriangleMesh& mesh, double edge) {
  CgalMesh m;
  for (const Vec3& v : mesh.vertices)
    m.add_vertex(Epick::Point_3(v[0], v[1], v[2]));
  for (const auto& t : mesh.triangles)
    m.add_face(CgalMesh::Vertex_index(t[0]), CgalMesh::Vertex_index(t[1]),
               CgalMesh::Vertex_index(t[2]));
  // Sharp edges (the model's corners) kept as constraints so the flat faces stay flat.
  auto constrained = m.add_property_map<CgalMesh::Edge_index, bool>("e:c", false).first;
  PMP::detect_sharp_edges(m, 10.0, constrained);
  PMP::isotropic_remeshing(faces(m), edge, m,
                           CGAL::parameters::number_of_iterations(3)
                               .edge_is_constrained_map(constrained)
                               .protect_constraints(false));
  m.collect_garbage();
  TriangleMesh out;
  for (const auto v : m.vertices()) {
    const auto& p = m.point(v);
    out.vertices.push_back({p.x(), p.y(), p.z()});
  }
  for (const auto f : m.faces()) {
    std::array<std::uint32_t, 3> t{};
    int k = 0;
    for (const auto v : CGAL::vertices_around_face(m.halfedge(f), m))
      t[k++] = static_cast<std::uint32_t>(v);
    out.triangles.push_back(t);
  }
  return out;
}

// A UV ellipsoid of about `triangles` triangles through the façade y = −15 of the monument's
// terrace 1 at the breach (x = 6, z = 1.3), its centre a little off the façade so that no vertex
// lies on it.
TriangleMesh Cutter(std::size_t triangles) {
  const int rings = static_cast<int>(std::sqrt(triangles / 4.0));
  TriangleMesh g = test::SphereMesh(1, rings, 2 * rings);
  for (Vec3& v : g.vertices)
    v = {6 + 1.5 * v[0], -15.0137 + 0.8 * v[1], 1.3 + 0.6 * v[2]};
  return g;
}

int BenchBoolean(const std::string& dir, const std::string& model_path, double edge) {
  Result<SolidMesh> read = ReadSolidMesh(model_path);
  if (!read.ok()) {
    std::fprintf(stderr, "%s\n", read.status().ToString().c_str());
    return 1;
  }
  Clock::time_point start = Clock::now();
  const TriangleMesh s = Remeshed(read.value().mesh, edge);
  Emit({{"bench", "remesh"},
        {"edge", edge},
        {"triangles", s.triangles.size()},
        {"seconds", Seconds(start)}});
  for (const std::size_t size : {std::size_t{10000}, std::size_t{100000}}) {
    const std::vector<UpdateRegion> g = {{Cutter(size), RegionSide::kRemoved, "ellipsoid"}};
    for (const BooleanKernel kernel : {BooleanKernel::kEpick, BooleanKernel::kEpeck}) {
      SolidUpdateOptions options;
      options.kernel = kernel;
      start = Clock::now();
      const std::clock_t cpu = std::clock();
      Result<SolidUpdate> h = UpdateSolid(s, g, options);
      const double seconds = Seconds(start);
      const double cpu_seconds = static_cast<double>(std::clock() - cpu) / CLOCKS_PER_SEC;
      nlohmann::json line = {{"bench", "boolean"},
                             {"kernel", kernel == BooleanKernel::kEpick ? "epick" : "epeck"},
                             {"model_triangles", s.triangles.size()},
                             {"region_triangles", g[0].mesh.triangles.size()},
                             {"seconds", seconds},
                             {"cpu_seconds", cpu_seconds},
                             {"ok", h.ok()}};
      if (!h.ok()) {
        line["error"] = h.status().ToString();
        Emit(line);
        continue;
      }
      line["removed"] = h.value().regions[0].volume;
      line["h_triangles"] = h.value().mesh.triangles.size();
      if (kernel == BooleanKernel::kEpeck) {
        Emit(line);
        continue;
      }
      const std::string path = (std::filesystem::path(dir) / "h.step").string();
      start = Clock::now();
      Result<MeshSolid> solid = MeshToSolid(h.value().mesh);
      line["mesh_to_solid_seconds"] = Seconds(start);
      if (solid.ok()) {
        line["step_faces"] = solid.value().faces;
        start = Clock::now();
        const Status written = WriteStepSolid(solid.value().solid, "H", path);
        line["step_write_seconds"] = Seconds(start);
        line["step_ok"] = written.ok();
        std::filesystem::remove(path);
      } else {
        line["step_error"] = solid.status().ToString();
      }
      Emit(line);
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string dir = std::filesystem::temp_directory_path().string(), model;
  bool brep = false, boolean = false;
  double edge = 0.05;
  int only = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--brep")
      brep = true;
    else if (arg == "--boolean")
      boolean = true;
    else if (arg == "--model" && i + 1 < argc)
      model = argv[++i];
    else if (arg == "--dir" && i + 1 < argc)
      dir = argv[++i];
    else if (arg == "--case" && i + 1 < argc)
      only = std::stoi(argv[++i]);
    else if (arg == "--edge" && i + 1 < argc)
      edge = std::stod(argv[++i]);
    else {
      std::fprintf(
          stderr,
          "usage: %s [--brep [--case K]] [--boolean --model S.off [--edge M]] [--dir DIR]\n",
          argv[0]);
      return 1;
    }
  }
  if (!brep && !boolean) brep = true;
  if (brep && BenchBrep(dir, only) != 0) return 1;
  if (boolean) {
    if (model.empty()) {
      std::fprintf(stderr,
                   "--boolean needs --model S.off (asbuilt simulate --scene "
                   "monument-damaged ... --model-out S.off)\n");
      return 1;
    }
    if (BenchBoolean(dir, model, edge) != 0) return 1;
  }
  return 0;
}
