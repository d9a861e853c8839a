// asbuilt_bench_closing [--model FILE] [--edge M] [--box x0,y0,z0,x1,y1,z1] [--repeat R]:
// stages 2 and 6 of issue 22 (seed 001 §4.4 and §4.6).
//   - CloseRegion (algorithms/update/region_closing.hpp) of spherical dent patches of about 10 k
//     and 100 k triangles (tests/algorithms/update/patch_meshes.hpp), criterion 1, with the
//     validity check of G* it ends with, against CheckMeshValidity of G* alone (the baseline: the
//     closing's own work is the difference); the volume's error against the analytic cap + prism;
//   - with --model: RemeshModel (model_remesh.hpp) of the model to --edge (default 0.05 m), all of
//     it or the triangles meeting --box, e.g. the simulator's `--model-out` monument.
// One JSON line per measurement; each the best of R rounds (default 3; 1 for the remeshing).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "algorithms/update/mesh_input.hpp"
#include "algorithms/update/mesh_validity.hpp"
#include "algorithms/update/model_remesh.hpp"
#include "algorithms/update/region_closing.hpp"
#include "tests/algorithms/update/patch_meshes.hpp"

namespace {

using namespace asbuilt;
using Clock = std::chrono::steady_clock;

double Since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

int CloseOne(int rings, int segments, int repeat) {
  const double a = 1.0, h = 0.3;
  const TriangleMesh patch = testing::CapPatch(a, h, rings, segments);
  double best = 1e300, check = 1e300;
  CloseReport report;
  for (int r = 0; r < repeat; ++r) {
    const auto start = Clock::now();
    auto closed = CloseRegion(patch, RegionSide::kRemoved);
    best = std::min(best, Since(start));
    if (!closed.ok()) {
      std::fprintf(stderr, "close: %s\n", closed.status().ToString().c_str());
      return 1;
    }
    report = closed->report;
    const auto check_start = Clock::now();
    if (!CheckMeshValidity(closed->mesh).ok()) return 1;
    check = std::min(check, Since(check_start));
  }
  const double expected = testing::CapVolume(a, h) + std::numbers::pi * a * a * report.offset;
  const nlohmann::json line = {{"bench", "close_region"},
                               {"patch_triangles", patch.triangles.size()},
                               {"g_triangles", report.triangles},
                               {"criterion", report.criterion},
                               {"seconds", best},
                               {"validity_check_seconds", check},
                               {"volume", report.volume},
                               {"volume_relative_error", (report.volume - expected) / expected}};
  std::printf("%s\n", line.dump().c_str());
  return 0;
}

int RemeshOne(const std::string& path, double edge, const std::string& box) {
  auto model = ReadSolidMesh(path);
  if (!model.ok()) {
    std::fprintf(stderr, "%s\n", model.status().ToString().c_str());
    return 1;
  }
  RemeshParams params;
  params.target_edge = edge;
  if (!box.empty()) {
    MeshBox b;
    if (std::sscanf(box.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf", &b.min[0], &b.min[1], &b.min[2],
                    &b.max[0], &b.max[1], &b.max[2]) != 6)
      return 1;
    params.box = b;
  }
  const auto start = Clock::now();
  auto remeshed = RemeshModel(model->mesh, params);
  const double total = Since(start);
  if (!remeshed.ok()) {
    std::fprintf(stderr, "remesh: %s\n", remeshed.status().ToString().c_str());
    return 1;
  }
  const RemeshReport& r = remeshed->report;
  const nlohmann::json line = {
      {"bench", "remesh_model"},
      {"model", path},
      {"box", box},
      {"target_edge", edge},
      {"triangles_in", r.triangles_in},
      {"triangles_selected", r.triangles_selected},
      {"coarse_edge", r.coarse_edge},
      {"triangles_out", r.triangles_out},
      {"mean_edge_out", r.mean_edge_out},
      {"remesh_seconds", r.seconds},
      {"seconds_with_checks", total},
      {"volume_in", r.volume_in},
      {"volume_relative_change", (r.volume_out - r.volume_in) / r.volume_in}};
  std::printf("%s\n", line.dump().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string model, box;
  double edge = 0.05;
  int repeat = 3;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--model") == 0)
      model = argv[i + 1];
    else if (std::strcmp(argv[i], "--edge") == 0)
      edge = std::stod(argv[i + 1]);
    else if (std::strcmp(argv[i], "--box") == 0)
      box = argv[i + 1];
    else if (std::strcmp(argv[i], "--repeat") == 0)
      repeat = std::stoi(argv[i + 1]);
    else {
      std::fprintf(stderr, "unknown option %s\n", argv[i]);
      return 2;
    }
  }
  // 128 · 79 = 10 112 and 400 · 249 = 99 600 triangles.
  if (CloseOne(40, 128, repeat) != 0 || CloseOne(125, 400, repeat) != 0) return 1;
  if (!model.empty()) return RemeshOne(model, edge, box);
  return 0;
}
