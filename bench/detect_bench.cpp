// asbuilt_bench_detect --pipe ARCHIVE --hall ARCHIVE --truth T.json --labels L.bin [--repeat R]
// [--no-cgal] [--strip-points N] [--strip-halo H] [--threads N]: base-surface fitting and detection
// (issue 11). Prints JSON lines:
//   - seed_cylinder: seed-to-fitted-cylinder latency on the pipe archive (scan 0, a pipe in front
//     of the scanner, bench/detect_pipe.json: about 1 M points on the pipe): a 2° seed disc at
//     azimuth 90°, zenith 90° grown as a cylinder over the lattice with the stored normals
//     (algorithms/lattice_growth.hpp), cold (a fresh SurfaceTiles: the page cache warm, no tile
//     decoded) and warm (the decoded tiles kept, the median of R runs), with the region's points,
//     radius and tiles decoded; the library entry point (algorithms/region_growing.hpp
//     FitSurfaceFromSeed: the layer check, a fresh tile reader and the growth, the median of R
//     runs) with the type given and with `auto`; against the same seed grown over the MeshView
//     with one-ring normals (GrowRegion, the same growth over the mesh), in the same run.
//   - detect_threads: whole-scan detection (algorithms/detect.hpp, the store overload `asbuilt
//     detect` runs, --memory 1G shared out as the job does) on the hall archive at 1 and 2
//     threads: points/s, the label maps' peak and this process's peak RSS after it (detection
//     runs before anything else is loaded); `--strip-points N` sets the strips' size (the
//     default makes the 583 k-point hall one strip), `--strip-halo H` the tile columns each strip
//     grows into its neighbours'; `--threads N` runs (and scores) on N threads only;
//   - detect: for each, found / missed / false primitives against the simulator's truth
//     (tests/tools/detect_truth: truth primitives of at least 800 clean visible points; windows
//     left out, they lie 1 mm in front of their walls);
//   - cgal_efficient_ransac and cgal_region_growing: CGAL Shape_detection on the same points and
//     normals (the `normals` layer), with the same distance (4 mm) and angle (15°) tolerances and
//     minimum size (400 points), scored the same way. RANSAC looks for planes, cylinders, cones,
//     spheres and tori; region growing (12 nearest neighbours) grows planes, then cylinders on
//     the points no plane took. Both run on one thread.
// All figures come from the same run on the same machine; the CGAL templates stay in this file.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Shape_detection/Efficient_RANSAC.h>
#include <CGAL/Shape_detection/Region_growing/Region_growing.h>
#include <CGAL/Shape_detection/Region_growing/Region_growing_on_point_set.h>
#include <CGAL/property_map.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "algorithms/detect.hpp"
#include "algorithms/lattice_growth.hpp"
#include "algorithms/region_growing.hpp"
#include "index/projection.hpp"
#include "storage/archive_meta.hpp"
#include "tests/support/detect_truth.hpp"

namespace {

using namespace asbuilt;

constexpr double kDegree = std::numbers::pi / 180;
constexpr std::uint64_t kMinTruthPoints = 800;
constexpr double kTolerance = 0.004, kAngle = 15;
constexpr std::size_t kMinPoints = 400;

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

[[noreturn]] void Fail(const std::string& what) {
  std::fprintf(stderr, "asbuilt_bench_detect: %s\n", what.c_str());
  std::exit(1);
}

template <typename T>
T Check(Result<T> result, const char* what) {
  if (!result.ok()) Fail(std::string(what) + ": " + result.status().ToString());
  return std::move(result).value();
}

std::unique_ptr<TileStore> OpenRead(const std::string& archive) {
  StoreOptions read;
  read.read_only = true;
  return Check(OpenArchive(archive, read), "open");
}

// The cells of a disc of `radius_deg` around a direction, as `asbuilt fit --seed-direction`.
std::vector<CellCoord> SeedDisc(const ScanInfo& scan, double azimuth_deg, double zenith_deg,
                                double radius_deg) {
  const ScanLattice lattice = Check(ScanLattice::FromScan(scan), "lattice");
  const CellPos centre = lattice.CellAt({azimuth_deg * kDegree, zenith_deg * kDegree});
  const double radius =
      radius_deg * kDegree / std::max(std::abs(scan.azimuth_step), std::abs(scan.zenith_step));
  std::vector<CellCoord> cells;
  const auto r = static_cast<long>(std::ceil(radius));
  for (long dc = -r; dc <= r; ++dc)
    for (long dr = -r; dr <= r; ++dr)
      if (double(dc * dc + dr * dr) <= radius * radius)
        if (const auto cell =
                lattice.Cell(std::lround(centre.column) + dc, std::lround(centre.row) + dr))
          cells.push_back(*cell);
  return cells;
}

// Sorted times of `repeat` calls of the library entry point.
std::vector<double> EntryPointSeconds(const TileStore& store, const ScanInfo& scan,
                                      const std::vector<CellCoord>& seed,
                                      const SurfaceFitOptions& options, int repeat) {
  std::vector<double> seconds;
  for (int i = 0; i < repeat; ++i) {
    const auto start = std::chrono::steady_clock::now();
    Check(FitSurfaceFromSeed(store, scan, seed, options), "entry point");
    seconds.push_back(Seconds(start));
  }
  std::sort(seconds.begin(), seconds.end());
  return seconds;
}

void SeedCylinder(const std::string& archive, int repeat) {
  auto store = OpenRead(archive);
  const ScanInfo scan = Check(ReadScans(*store), "scans").at(0);
  const std::vector<CellCoord> seed = SeedDisc(scan, 90, 90, 2);
  LatticeGrowOptions options;
  // Cold: a fresh view (nothing decoded; the archive's pages in the page cache after a first
  // untimed pass).
  {
    auto tiles = Check(SurfaceTiles::Open(*store, scan, 512u << 20), "surface tiles");
    Check(GrowSurfaceFromSeed(*tiles, seed, PrimitiveType::kCylinder, options), "warm-up");
  }
  auto start = std::chrono::steady_clock::now();
  auto tiles = Check(SurfaceTiles::Open(*store, scan, 512u << 20), "surface tiles");
  const LatticeFit cold =
      Check(GrowSurfaceFromSeed(*tiles, seed, PrimitiveType::kCylinder, options), "grow");
  const double cold_s = Seconds(start);
  std::vector<double> warm;
  for (int i = 0; i < repeat; ++i) {
    start = std::chrono::steady_clock::now();
    Check(GrowSurfaceFromSeed(*tiles, seed, PrimitiveType::kCylinder, options), "grow");
    warm.push_back(Seconds(start));
  }
  std::sort(warm.begin(), warm.end());
  // The library entry point, as `asbuilt fit` calls it: it picks the lattice (the archive has
  // normals) and opens its own reader each time.
  SurfaceFitOptions entry;
  entry.type = PrimitiveType::kCylinder;
  entry.cache_bytes = 512u << 20;
  const std::vector<double> entry_s = EntryPointSeconds(*store, scan, seed, entry, repeat);
  entry.type.reset();
  const std::vector<double> auto_s = EntryPointSeconds(*store, scan, seed, entry, repeat);
  const SurfaceFit picked = Check(FitSurfaceFromSeed(*store, scan, seed, entry), "auto");
  // Baseline: the MeshView growth with one-ring normals on the same seed.
  start = std::chrono::steady_clock::now();
  auto view = Check(MeshView::Open(*store, scan, "mesh", 512u << 20), "mesh view");
  GrowOptions grow;
  grow.type = PrimitiveType::kCylinder;
  const GrowResult mesh = Check(GrowRegion(*view, seed, grow), "mesh growth");
  const double mesh_s = Seconds(start);
  const nlohmann::json j{{"bench", "seed_cylinder"},
                         {"seed_cells", seed.size()},
                         {"lattice_cold_ms", 1000 * cold_s},
                         {"lattice_warm_ms", 1000 * warm[warm.size() / 2]},
                         {"repeat", repeat},
                         {"points", cold.points.size()},
                         {"radius", cold.fit.primitive.radius},
                         {"rms_mm", 1000 * cold.fit.rms},
                         {"refits", cold.refits},
                         {"tiles_loaded", cold.tiles.size()},
                         {"points_per_s_cold", double(cold.points.size()) / cold_s},
                         {"entry_ms", 1000 * entry_s[entry_s.size() / 2]},
                         {"entry_auto_ms", 1000 * auto_s[auto_s.size() / 2]},
                         {"entry_auto_over", GrowOverName(picked.over)},
                         {"entry_auto_type", PrimitiveTypeName(picked.fit.primitive.type)},
                         {"entry_auto_points", picked.vertices.size()},
                         {"mesh_ms", 1000 * mesh_s},
                         {"mesh_vertices", mesh.vertices.size()},
                         {"mesh_radius", mesh.fit.primitive.radius},
                         {"mesh_tiles_loaded", mesh.tiles.size()},
                         {"mesh_vertices_per_s", double(mesh.vertices.size()) / mesh_s}};
  std::printf("%s\n", j.dump().c_str());
  std::fflush(stdout);
}

// The scan's points with their normals, in tile order (what CGAL gets).
struct ScanPoints {
  std::vector<testing::LabelledPoint> points;
  std::vector<Vec3> normals;
  std::array<double, 16> pose{};
};

ScanPoints ReadWithNormals(const std::string& archive) {
  auto store = OpenRead(archive);
  const ScanInfo scan = Check(ReadScans(*store), "scans").at(0);
  auto tiles = Check(SurfaceTiles::Open(*store, scan, 256u << 20), "surface tiles");
  ScanPoints out;
  out.pose = scan.pose;
  for (std::uint32_t t = 0; t < tiles->grid().tile_count(); ++t) {
    const auto tile = Check(tiles->Tile(t), "tile");
    if (!tile) continue;
    for (std::size_t i = 0; i < tile->size(); ++i) {
      const CellCoord cell = tiles->grid().CellAt(tile->coord, tile->cells[i]);
      out.points.push_back({cell.column, cell.row, tile->positions[i], 0});
      const auto& n = tile->normals[i];
      out.normals.push_back({n[0], n[1], n[2]});
    }
  }
  return out;
}

nlohmann::json Score(const ScanPoints& scan, const std::string& truth, const std::string& labels,
                     const std::map<std::uint32_t, PrimitiveType>& types) {
  const auto score = Check(testing::ScorePoints(scan.points, scan.pose, truth, labels), "score");
  const auto counts = testing::CountDetection(score, types, kMinTruthPoints, {"window"});
  return {{"truth", counts.truth},
          {"found", counts.found},
          {"missed", counts.truth - counts.found},
          {"detected", counts.detected},
          {"false", counts.false_},
          {"missed_names", counts.missed},
          {"false_names", counts.falses}};
}

// This process's peak resident set so far, MiB.
double PeakRssMiB() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024;  // kilobytes on Linux
}

// Whole-scan detection as `asbuilt detect` runs it (the store overload: strips on `threads` TBB
// threads, --memory 1G shared out as the job does), timed; the peak RSS after it.
DetectResult Detect(const std::string& archive, const DetectOptions& options, int threads) {
  auto store = OpenRead(archive);
  const ScanInfo info = Check(ReadScans(*store), "scans").at(0);
  const auto start = std::chrono::steady_clock::now();
  DetectResult result = Check(
      DetectPrimitives(*store, info, options, {512ull << 20, 256ull << 20}, threads), "detection");
  const double seconds = Seconds(start);
  const nlohmann::json j{{"bench", "detect_threads"},
                         {"threads", threads},
                         {"points", info.stats.points},
                         {"strip_points", options.strip_points},
                         {"seconds", seconds},
                         {"points_per_s", double(info.stats.points) / seconds},
                         {"primitives", result.primitives.size()},
                         {"labelled", result.stats.points_labelled},
                         {"maps_peak_mib", double(result.stats.maps_peak_bytes) / (1 << 20)},
                         {"peak_rss_mib", PeakRssMiB()}};
  std::printf("%s\n", j.dump().c_str());
  std::fflush(stdout);
  return result;
}

// The detection's score against the truth (labels in the order ReadWithNormals reads the points:
// tile by tile, point by point).
void ScoreDetect(const DetectResult& result, int threads, const std::string& truth,
                 const std::string& labels, ScanPoints& scan) {
  std::size_t k = 0;
  for (std::uint32_t t = 0; t < result.labels.tile_count(); ++t)
    for (std::uint32_t id : Check(result.labels.Tile(t), "labels"))
      scan.points.at(k++).id = id;
  std::map<std::uint32_t, PrimitiveType> types;
  for (const DetectedPrimitive& p : result.primitives)
    types[p.id] = p.fit.primitive.type;
  nlohmann::json j{{"bench", "detect"},
                   {"threads", threads},
                   {"points", scan.points.size()},
                   {"primitives", result.primitives.size()},
                   {"labelled", result.stats.points_labelled}};
  j.update(Score(scan, truth, labels, types));
  std::printf("%s\n", j.dump().c_str());
  std::fflush(stdout);
  for (auto& p : scan.points)
    p.id = 0;
}

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using PointWithNormal = std::pair<Kernel::Point_3, Kernel::Vector_3>;
using Pwn = std::vector<PointWithNormal>;
using PointMap = CGAL::First_of_pair_property_map<PointWithNormal>;
using NormalMap = CGAL::Second_of_pair_property_map<PointWithNormal>;

Pwn ToCgal(const ScanPoints& scan) {
  Pwn pwn;
  pwn.reserve(scan.points.size());
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const Vec3& p = scan.points[i].position;
    const Vec3& n = scan.normals[i];
    pwn.emplace_back(Kernel::Point_3(p[0], p[1], p[2]), Kernel::Vector_3(n[0], n[1], n[2]));
  }
  return pwn;
}

// Efficient RANSAC reorders its input (its octree sorts the range in place): each point carries
// its index in the scan so that the shapes' points map back.
using IndexedPwn = std::tuple<Kernel::Point_3, Kernel::Vector_3, std::size_t>;

void CgalRansac(ScanPoints& scan, const std::string& truth, const std::string& labels) {
  using Input = std::vector<IndexedPwn>;
  using Traits = CGAL::Shape_detection::Efficient_RANSAC_traits<
      Kernel, Input, CGAL::Nth_of_tuple_property_map<0, IndexedPwn>,
      CGAL::Nth_of_tuple_property_map<1, IndexedPwn>>;
  using Ransac = CGAL::Shape_detection::Efficient_RANSAC<Traits>;
  Input pwn;
  pwn.reserve(scan.points.size());
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const Vec3& p = scan.points[i].position;
    const Vec3& n = scan.normals[i];
    pwn.emplace_back(Kernel::Point_3(p[0], p[1], p[2]), Kernel::Vector_3(n[0], n[1], n[2]), i);
  }
  const auto start = std::chrono::steady_clock::now();
  Ransac ransac;
  ransac.set_input(pwn);
  ransac.add_shape_factory<CGAL::Shape_detection::Plane<Traits>>();
  ransac.add_shape_factory<CGAL::Shape_detection::Cylinder<Traits>>();
  ransac.add_shape_factory<CGAL::Shape_detection::Cone<Traits>>();
  ransac.add_shape_factory<CGAL::Shape_detection::Sphere<Traits>>();
  ransac.add_shape_factory<CGAL::Shape_detection::Torus<Traits>>();
  Ransac::Parameters parameters;
  parameters.probability = 0.05;
  parameters.min_points = kMinPoints;
  parameters.epsilon = kTolerance;
  parameters.cluster_epsilon = 0.1;  // metres: a few cell spacings at the hall's ranges
  parameters.normal_threshold = std::cos(kAngle * kDegree);
  ransac.detect(parameters);
  const double seconds = Seconds(start);
  std::map<std::uint32_t, PrimitiveType> types;
  std::uint32_t id = 0;
  for (const auto& shape : ransac.shapes()) {
    ++id;
    PrimitiveType type = PrimitiveType::kPlane;
    if (dynamic_cast<CGAL::Shape_detection::Cylinder<Traits>*>(shape.get()))
      type = PrimitiveType::kCylinder;
    else if (dynamic_cast<CGAL::Shape_detection::Cone<Traits>*>(shape.get()))
      type = PrimitiveType::kCone;
    else if (dynamic_cast<CGAL::Shape_detection::Sphere<Traits>*>(shape.get()))
      type = PrimitiveType::kSphere;
    else if (dynamic_cast<CGAL::Shape_detection::Torus<Traits>*>(shape.get()))
      type = PrimitiveType::kTorus;
    types[id] = type;
    for (std::size_t index : shape->indices_of_assigned_points())
      scan.points[std::get<2>(pwn[index])].id = id;
  }
  nlohmann::json j{{"bench", "cgal_efficient_ransac"},
                   {"cgal", CGAL_VERSION_STR},
                   {"points", scan.points.size()},
                   {"seconds", seconds},
                   {"points_per_s", double(scan.points.size()) / seconds},
                   {"primitives", types.size()}};
  j.update(Score(scan, truth, labels, types));
  std::printf("%s\n", j.dump().c_str());
  std::fflush(stdout);
  for (auto& p : scan.points)
    p.id = 0;
}

void CgalRegionGrowing(ScanPoints& scan, const std::string& truth, const std::string& labels) {
  namespace sd = CGAL::Shape_detection::Point_set;
  using Neighbours = sd::K_neighbor_query<Kernel, Pwn, PointMap>;
  using PlaneRegion = sd::Least_squares_plane_fit_region<Kernel, Pwn, PointMap, NormalMap>;
  using PlaneSorting = sd::Least_squares_plane_fit_sorting<Kernel, Pwn, Neighbours, PointMap>;
  using CylinderRegion = sd::Least_squares_cylinder_fit_region<Kernel, Pwn, PointMap, NormalMap>;
  using CylinderSorting =
      sd::Least_squares_cylinder_fit_sorting<Kernel, Pwn, Neighbours, PointMap, NormalMap>;
  const Pwn pwn = ToCgal(scan);
  // CGAL 5.5's cylinder fit prints "wrong value: -nan" to std::cout for each degenerate
  // candidate; the benchmark's standard output is its JSON lines.
  std::ostringstream cgal_chatter;
  std::streambuf* const cout_buffer = std::cout.rdbuf(cgal_chatter.rdbuf());
  const auto start = std::chrono::steady_clock::now();
  std::map<std::uint32_t, PrimitiveType> types;
  std::uint32_t id = 0;
  std::vector<bool> taken(pwn.size(), false);
  {
    Neighbours neighbours(pwn, 12);
    PlaneRegion region(pwn, kTolerance, kAngle, kMinPoints);
    PlaneSorting sorting(pwn, neighbours);
    sorting.sort();
    CGAL::Shape_detection::Region_growing<Pwn, Neighbours, PlaneRegion,
                                          typename PlaneSorting::Seed_map>
        growing(pwn, neighbours, region, sorting.seed_map());
    std::vector<std::vector<std::size_t>> regions;
    growing.detect(std::back_inserter(regions));
    for (const auto& r : regions) {
      types[++id] = PrimitiveType::kPlane;
      for (std::size_t i : r) {
        scan.points[i].id = id;
        taken[i] = true;
      }
    }
  }
  // Cylinders on what no plane took.
  Pwn rest;
  std::vector<std::size_t> rest_index;
  for (std::size_t i = 0; i < pwn.size(); ++i)
    if (!taken[i]) {
      rest.push_back(pwn[i]);
      rest_index.push_back(i);
    }
  if (!rest.empty()) {
    Neighbours neighbours(rest, 12);
    CylinderRegion region(rest, kTolerance, kAngle, kMinPoints, 0.02, 10.0);
    CylinderSorting sorting(rest, neighbours);
    sorting.sort();
    CGAL::Shape_detection::Region_growing<Pwn, Neighbours, CylinderRegion,
                                          typename CylinderSorting::Seed_map>
        growing(rest, neighbours, region, sorting.seed_map());
    std::vector<std::vector<std::size_t>> regions;
    growing.detect(std::back_inserter(regions));
    for (const auto& r : regions) {
      types[++id] = PrimitiveType::kCylinder;
      for (std::size_t i : r)
        scan.points[rest_index[i]].id = id;
    }
  }
  const double seconds = Seconds(start);
  std::cout.rdbuf(cout_buffer);
  nlohmann::json j{{"bench", "cgal_region_growing"},
                   {"cgal", CGAL_VERSION_STR},
                   {"points", scan.points.size()},
                   {"seconds", seconds},
                   {"points_per_s", double(scan.points.size()) / seconds},
                   {"primitives", types.size()}};
  j.update(Score(scan, truth, labels, types));
  std::printf("%s\n", j.dump().c_str());
  std::fflush(stdout);
  for (auto& p : scan.points)
    p.id = 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string pipe, hall, truth, labels;
  int repeat = 5;
  bool cgal = true;
  std::uint64_t strip_points = 0;
  int strip_halo = -1;
  int only_threads = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) Fail(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "--pipe")
      pipe = value();
    else if (arg == "--hall")
      hall = value();
    else if (arg == "--truth")
      truth = value();
    else if (arg == "--labels")
      labels = value();
    else if (arg == "--repeat")
      repeat = std::max(1, std::atoi(value().c_str()));
    else if (arg == "--no-cgal")
      cgal = false;
    else if (arg == "--strip-points")
      strip_points = std::strtoull(value().c_str(), nullptr, 10);
    else if (arg == "--strip-halo")
      strip_halo = std::atoi(value().c_str());
    else if (arg == "--threads")
      only_threads = std::max(1, std::atoi(value().c_str()));
    else
      Fail("unknown option " + arg +
           " (--pipe ARCHIVE --hall ARCHIVE --truth T.json --labels L.bin [--repeat R] "
           "[--no-cgal] [--strip-points N] [--strip-halo H] [--threads N])");
  }
  if (!pipe.empty()) SeedCylinder(pipe, repeat);
  if (!hall.empty()) {
    if (truth.empty() || labels.empty()) Fail("--hall needs --truth and --labels");
    // Detection first, so that the peak RSS it reports is its own (not CGAL's input).
    DetectOptions options;
    if (strip_points > 0) options.strip_points = strip_points;
    if (strip_halo >= 0) options.strip_halo = static_cast<std::uint32_t>(strip_halo);
    const int first = only_threads > 0 ? only_threads : 1;
    const DetectResult one = Detect(hall, options, first);
    const DetectResult two = only_threads > 0 ? DetectResult{} : Detect(hall, options, 2);
    ScanPoints scan = ReadWithNormals(hall);
    ScoreDetect(one, first, truth, labels, scan);
    if (only_threads == 0) ScoreDetect(two, 2, truth, labels, scan);
    if (cgal) {
      CgalRansac(scan, truth, labels);
      CgalRegionGrowing(scan, truth, labels);
    }
  }
  return 0;
}
