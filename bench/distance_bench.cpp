// asbuilt_bench_distance [--sector-grid C,R] [--dir DIR] [--keep] [--no-cc] [--threads N]
// [--model FILE --sector FILE]: the distance field K of seed 001 eq 4.11
// (algorithms/update/distance_field.hpp) for a sector mesh of about 215 k triangles against a
// model, and CloudCompare's cloud-to-mesh distance (`CloudCompare -SILENT -O sector -O model
// -C2M_DIST`, Qt's offscreen platform so it runs headless) on the same pair in the same run, when
// `CloudCompare` is on the PATH.
//   - model: a pipe solid (OpenCASCADE, 600 mm across, 4 m long) tessellated at 0.2 mm chordal,
//     closed: a STEP model's M^S as `asbuilt distance` makes it;
//   - sector: a scan-like grid over half of the pipe's surface (default 329 × 330 vertices,
//     215 k triangles) at radial offsets known exactly: 2 mm sinusoidal waviness, a 15 mm dent
//     and every 50th vertex 30 mm inside (points under the surface: negative);
//   - or `--model FILE --sector FILE` (STEP or mesh files, as `asbuilt distance` reads them; no
//     truth then), e.g. a scan's `export-mesh --frame world` and its `export-model` STEP.
// Reports, one JSON line each: ours at 1 and N threads (tree build and query seconds, vertices/s,
// the error against the known offsets, which includes the tessellation's ≤ 0.2 mm sag), and
// CloudCompare (its whole process's wall seconds — load, octree, distances, save — and the
// distance time it prints itself), with the agreement: max and RMS |ours − CloudCompare|, the
// same of the unsigned distances, and the share of equal signs (CloudCompare signs by the
// nearest face's normal, which can be wrong beyond a model's edges and corners), where they
// differ refereed by CGAL's ray casting (Side_of_triangle_mesh). CloudCompare reads
// ASCII coordinates as float32: agreement is limited to about 1e-7 m at these coordinates.
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <oneapi/tbb/task_arena.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "algorithms/model/solids/solid.hpp"
#include "algorithms/update/distance_field.hpp"
#include "algorithms/update/mesh_input.hpp"
#include "algorithms/update/mesh_measures.hpp"

namespace {

using namespace asbuilt;
using Clock = std::chrono::steady_clock;
constexpr double kRadius = 0.3;

double Seconds(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

struct Sector {
  TriangleMesh mesh;
  std::vector<double> offset;  // the radial offset each vertex was placed at; empty: unknown
};

Sector MakeSector(std::uint32_t columns, std::uint32_t rows) {
  Sector s;
  for (std::uint32_t r = 0; r < rows; ++r)
    for (std::uint32_t c = 0; c < columns; ++c) {
      const double a = std::numbers::pi * (0.05 + 0.9 * c / (columns - 1));
      const double z = 0.3 + 3.4 * r / (rows - 1);
      double h = 0.002 * std::sin(9 * a) * std::cos(4 * z);
      const double dz = z - 2, da = a - std::numbers::pi / 2;
      h -= 0.015 * std::exp(-(dz * dz + da * da * kRadius * kRadius) / (2 * 0.1 * 0.1));
      if ((r * columns + c) % 50 == 0) h -= 0.03;
      s.mesh.vertices.push_back({(kRadius + h) * std::cos(a), (kRadius + h) * std::sin(a), z});
      s.offset.push_back(h);
    }
  for (std::uint32_t r = 0; r + 1 < rows; ++r)
    for (std::uint32_t c = 0; c + 1 < columns; ++c) {
      const std::uint32_t v = r * columns + c;
      s.mesh.triangles.push_back({v, v + 1, v + columns + 1});
      s.mesh.triangles.push_back({v, v + columns + 1, v + columns});
    }
  return s;
}

void WriteOff(const TriangleMesh& m, const std::string& path) {
  std::ofstream out(path);
  out << "OFF\n" << m.vertices.size() << " " << m.triangles.size() << " 0\n";
  char line[128];
  for (const auto& v : m.vertices) {
    std::snprintf(line, sizeof line, "%.9f %.9f %.9f\n", v[0], v[1], v[2]);
    out << line;
  }
  for (const auto& t : m.triangles)
    out << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
}

void WriteXyz(const TriangleMesh& m, const std::string& path) {
  std::ofstream out(path);
  char line[128];
  for (const auto& v : m.vertices) {
    std::snprintf(line, sizeof line, "%.9f %.9f %.9f\n", v[0], v[1], v[2]);
    out << line;
  }
}

nlohmann::json Ours(const TriangleMesh& model, const Sector& sector, int threads,
                    std::vector<double>& values) {
  nlohmann::json row = {{"method", "asbuilt"}, {"threads", threads}};
  oneapi::tbb::task_arena arena(threads);
  arena.execute([&] {
    const auto start = Clock::now();
    auto built = DistanceModel::Build(model);
    if (!built.ok()) {
      row["error"] = built.status().ToString();
      return;
    }
    row["build_seconds"] = Seconds(start);
    const auto query = Clock::now();
    auto field = ComputeDistanceField(**built, sector.mesh);
    const double seconds = Seconds(query);
    row["query_seconds"] = seconds;
    row["vertices_per_second"] = sector.mesh.vertices.size() / seconds;
    values = std::move(field->values);
    double max_error = 0, sum = 0;
    for (std::size_t i = 0; i < sector.offset.size(); ++i) {
      const double e = std::abs(values[i] - sector.offset[i]);
      max_error = std::max(max_error, e);
      sum += e * e;
    }
    if (!sector.offset.empty()) {
      row["max_error_vs_truth_m"] = max_error;
      row["rms_error_vs_truth_m"] = std::sqrt(sum / values.size());
    }
    row["min"] = field->stats.min;
    row["max"] = field->stats.max;
    row["mean"] = field->stats.mean;
  });
  return row;
}

// Whether each point lies inside `model` by CGAL's ray casting (Side_of_triangle_mesh): the
// referee where our sign and CloudCompare's differ.
std::vector<bool> RayCastInside(const TriangleMesh& model,
                                const std::vector<std::array<double, 3>>& points) {
  using Kernel = CGAL::Simple_cartesian<double>;
  using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
  Mesh mesh;
  std::vector<Mesh::Vertex_index> v;
  for (const auto& p : model.vertices)
    v.push_back(mesh.add_vertex({p[0], p[1], p[2]}));
  for (const auto& t : model.triangles)
    mesh.add_face(v[t[0]], v[t[1]], v[t[2]]);
  const CGAL::Side_of_triangle_mesh<Mesh, Kernel> side(mesh);
  std::vector<bool> inside;
  for (const auto& p : points)
    inside.push_back(side({p[0], p[1], p[2]}) == CGAL::ON_BOUNDED_SIDE);
  return inside;
}

nlohmann::json CloudCompare(const std::string& dir, const TriangleMesh& model,
                            const TriangleMesh& sector, const std::vector<double>& ours) {
  nlohmann::json row = {{"method", "cloudcompare_c2m"}};
  const std::string log = dir + "/cc.log";
  const std::string command =
      "cd '" + dir +
      "' && QT_QPA_PLATFORM=offscreen CloudCompare -SILENT -NO_TIMESTAMP "
      "-C_EXPORT_FMT ASC -O sector.xyz -O model.off -C2M_DIST > cc.log 2>&1";
  const auto start = Clock::now();
  const int rc = std::system(command.c_str());
  row["wall_seconds"] = Seconds(start);
  std::ifstream in_log(log);
  std::stringstream text;
  text << in_log.rdbuf();
  std::smatch match;
  const std::string t = text.str();
  if (std::regex_search(t, match, std::regex(R"(\[ComputeDistances\] Time: ([0-9.]+) s)")))
    row["distance_seconds"] = std::stod(match[1]);
  if (std::regex_search(t, match, std::regex(R"(\[computeApproxDistances\] Time: ([0-9.]+) s)")))
    row["approx_seconds"] = std::stod(match[1]);
  std::ifstream in(dir + "/sector_C2M_DIST.asc");
  if (rc != 0 || !in) {
    row["error"] = "CloudCompare exit " + std::to_string(rc) + "; see " + log;
    return row;
  }
  double x, y, z, d, max_diff = 0, sum = 0, max_unsigned = 0, sum_unsigned = 0;
  std::size_t i = 0, same_sign = 0, ours_outside = 0;
  std::vector<std::array<double, 3>> differing;
  std::vector<bool> ours_inside;
  while (in >> x >> y >> z >> d && i < ours.size()) {
    const double diff = std::abs(d - ours[i]);
    max_diff = std::max(max_diff, diff);
    sum += diff * diff;
    const double unsigned_diff = std::abs(std::abs(d) - std::abs(ours[i]));
    max_unsigned = std::max(max_unsigned, unsigned_diff);
    sum_unsigned += unsigned_diff * unsigned_diff;
    same_sign += (d < 0) == (ours[i] < 0);
    ours_outside += (d < 0) != (ours[i] < 0) && ours[i] > 0;
    if ((d < 0) != (ours[i] < 0)) {
      differing.push_back(sector.vertices[i]);
      ours_inside.push_back(ours[i] < 0);
    }
    ++i;
  }
  row["max_abs_diff_unsigned_m"] = max_unsigned;
  row["rms_diff_unsigned_m"] = i ? std::sqrt(sum_unsigned / i) : 0;
  row["values"] = i;
  row["max_abs_diff_m"] = max_diff;
  row["rms_diff_m"] = i ? std::sqrt(sum / i) : 0;
  row["same_sign_fraction"] = i ? static_cast<double>(same_sign) / i : 0;
  row["sign_differs_ours_outside"] = ours_outside;
  row["sign_differs_ours_inside"] = i - same_sign - ours_outside;
  const std::vector<bool> referee = RayCastInside(model, differing);
  std::size_t ours_right = 0;
  for (std::size_t k = 0; k < referee.size(); ++k)
    ours_right += referee[k] == ours_inside[k];
  row["sign_differs_ray_casting_agrees_with_ours"] = ours_right;
  if (i != ours.size()) row["error"] = "CloudCompare wrote " + std::to_string(i) + " values";
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  std::uint32_t columns = 329, rows = 330;
  std::string dir = (std::filesystem::temp_directory_path() / "asbuilt_bench_distance").string();
  bool keep = false, cc = true;
  std::string model_path, sector_path;
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--sector-grid" && i + 1 < argc) {
      std::sscanf(argv[++i], "%u,%u", &columns, &rows);
    } else if (a == "--dir" && i + 1 < argc) {
      dir = argv[++i];
    } else if (a == "--threads" && i + 1 < argc) {
      threads = std::atoi(argv[++i]);
    } else if (a == "--model" && i + 1 < argc) {
      model_path = argv[++i];
    } else if (a == "--sector" && i + 1 < argc) {
      sector_path = argv[++i];
    } else if (a == "--keep") {
      keep = true;
    } else if (a == "--no-cc") {
      cc = false;
    } else {
      std::fprintf(stderr,
                   "usage: asbuilt_bench_distance [--sector-grid C,R] [--dir DIR] [--keep] "
                   "[--no-cc] [--threads N] [--model FILE --sector FILE]\n");
      return 1;
    }
  }
  std::filesystem::create_directories(dir);
  TriangleMesh model;
  Sector sector;
  if (!model_path.empty() || !sector_path.empty()) {
    auto m = ReadSolidMesh(model_path);
    auto t = ReadSolidMesh(sector_path);
    if (!m.ok() || !t.ok())
      return std::fprintf(stderr, "%s\n", (m.ok() ? t.status() : m.status()).ToString().c_str()), 1;
    model = std::move(m->mesh);
    sector.mesh = std::move(t->mesh);
  } else {
    Feature pipe;
    pipe.id = 1;
    pipe.geometry = PipeFeature{{0, 0, 0}, {0, 0, 4}, 2 * kRadius, 0};
    auto solid = MakeSolid(pipe);
    if (!solid.ok()) return std::fprintf(stderr, "%s\n", solid.status().ToString().c_str()), 1;
    auto tessellated = solid->Tessellate(0.0002);
    if (!tessellated.ok())
      return std::fprintf(stderr, "%s\n", tessellated.status().ToString().c_str()), 1;
    model = {tessellated->vertices, tessellated->triangles};
    sector = MakeSector(columns, rows);
  }
  std::printf("%s\n", nlohmann::json({{"model_triangles", model.triangles.size()},
                                      {"model_unpaired_edges", CountUnpairedEdges(model)},
                                      {"sector_vertices", sector.mesh.vertices.size()},
                                      {"sector_triangles", sector.mesh.triangles.size()}})
                          .dump()
                          .c_str());
  std::vector<double> values;
  std::printf("%s\n", Ours(model, sector, 1, values).dump().c_str());
  if (threads > 1) std::printf("%s\n", Ours(model, sector, threads, values).dump().c_str());
  std::fflush(stdout);
  if (cc) {
    if (std::system("command -v CloudCompare > /dev/null 2>&1") != 0) {
      std::printf("%s\n", nlohmann::json({{"method", "cloudcompare_c2m"},
                                          {"error",
                                           "CloudCompare is not on the PATH (apt-get "
                                           "install cloudcompare)"}})
                              .dump()
                              .c_str());
    } else {
      WriteOff(model, dir + "/model.off");
      WriteXyz(sector.mesh, dir + "/sector.xyz");
      std::printf("%s\n", CloudCompare(dir, model, sector.mesh, values).dump().c_str());
    }
  }
  if (!keep) std::filesystem::remove_all(dir);
  return 0;
}
