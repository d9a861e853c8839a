// asbuilt_bench_registration [--scene hall|pipe-rack] [--grid COLSxROWS] [--archive DIR]
// [--dir DIR] [--keep] [--memory BYTES] [--threads N] [--perturb-deg D] [--perturb-m M]
// [--no-pcl]: point-to-plane ICP between two simulated stations (issue 21), against PCL's
// IterativeClosestPoint and GeneralizedIterativeClosestPoint on the same points in the same run.
//   - pair: the two stations simulated (the simulator's truth poses), ingested and given normals
//     (tests/support/station_pair.hpp; default 1440 × 720, about 1 M points a station; 4472 ×
//     2236 is the 10 M-point pair), or `--archive DIR` holding such a pair (scans 0 and 1 with
//     their true poses and `normals`);
//   - asbuilt_icp: RegisterScansIcp (algorithms/registration/icp.hpp) from the archive within
//     --memory (default 1G): both scans read tile by tile and voxel-sampled (100 k source
//     samples, the target bounded by the budget), coarse to fine from 2 m to 5 cm;
//   - pcl_icp and pcl_gicp: the same samples (the same SampleScan calls, timed apart as
//     sample_seconds), from the same perturbed start, PCL 1.13 with a 1 m correspondence
//     distance, 100 iterations, ε 1e-10 (GICP: its default 20 covariance neighbours).
// Each method runs in its own child (peak RSS and CPU its own). One JSON line per method: wall
// and CPU seconds, peak RSS, rotation (degrees) and translation (metres) error against the
// truth, iterations, converged; ours adds RMS, overlap, correspondences and warnings.
// PCL's templates stay in this file.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "algorithms/registration/icp.hpp"
#include "bench/child_phase.hpp"
#include "tests/support/station_pair.hpp"

namespace {

using namespace asbuilt;
using nlohmann::json;

struct Args {
  testing::StationPairSpec pair;
  std::string archive, dir;
  bool keep = false, pcl = true;
  std::uint64_t memory = std::uint64_t{1} << 30;
  double perturb_degrees = 5, perturb_metres = 0.3;
};

[[noreturn]] void Fail(const std::string& what) {
  std::fprintf(stderr, "asbuilt_bench_registration: %s\n", what.c_str());
  std::exit(1);
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

std::uint64_t ParseBytes(const std::string& text) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  const std::string unit = end;
  const double scale = unit == "G" ? 1 << 30 : unit == "M" ? 1 << 20 : unit == "K" ? 1 << 10 : 1;
  if (value <= 0 || !(unit.empty() || scale > 1)) Fail("--memory: '" + text + "' (e.g. 1G)");
  return static_cast<std::uint64_t>(value * scale);
}

Args Parse(int argc, char** argv) {
  Args a;
  a.pair.columns = 1440, a.pair.rows = 720;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) Fail(flag + " needs a value");
      return argv[++i];
    };
    if (flag == "--scene")
      a.pair.scene = value();
    else if (flag == "--grid") {
      const std::string g = value();
      if (std::sscanf(g.c_str(), "%ux%u", &a.pair.columns, &a.pair.rows) != 2)
        Fail("--grid: '" + g + "' is not COLSxROWS");
    } else if (flag == "--archive")
      a.archive = value();
    else if (flag == "--dir")
      a.dir = value();
    else if (flag == "--keep")
      a.keep = true;
    else if (flag == "--memory")
      a.memory = ParseBytes(value());
    else if (flag == "--threads")
      a.pair.threads = static_cast<unsigned>(std::stoul(value()));
    else if (flag == "--perturb-deg")
      a.perturb_degrees = std::stod(value());
    else if (flag == "--perturb-m")
      a.perturb_metres = std::stod(value());
    else if (flag == "--no-pcl")
      a.pcl = false;
    else
      Fail("unknown option " + flag +
           " (--scene, --grid, --archive, --dir, --keep, --memory, --threads, --perturb-deg, "
           "--perturb-m, --no-pcl)");
  }
  return a;
}

// The pair's archive, scans and truth (the archive opened read-only).
testing::StationPair OpenPair(const std::string& archive) {
  testing::StationPair pair;
  pair.archive = archive;
  StoreOptions read;
  read.read_only = true;
  auto store = OpenArchive(archive, read);
  if (!store.ok()) Fail(archive + ": " + store.status().ToString());
  pair.store = std::move(store).value();
  const auto scans = ReadScans(*pair.store);
  if (!scans.ok() || scans->size() < 2) Fail(archive + ": needs two scans");
  pair.target = (*scans)[0];
  pair.source = (*scans)[1];
  pair.truth = PoseInitialGuess(pair.source, pair.target).value();
  return pair;
}

// The start: the truth turned by D degrees about a fixed oblique axis and moved by M metres.
RigidTransform Start(const testing::StationPair& pair, const Args& a) {
  const double m = a.perturb_metres / std::sqrt(3.0);
  const RigidTransform turn =
      FromAxisAngle({0.3, -0.5, 1.0}, a.perturb_degrees, {m, -m, m}).value();
  return Compose(turn, pair.truth);
}

void WriteJson(const std::string& path, const json& record) {
  std::ofstream(path) << record.dump();
}

json Errors(const RigidTransform& found, const RigidTransform& truth) {
  return {{"rotation_error_deg", RotationErrorDegrees(found, truth)},
          {"translation_error_m", TranslationError(found, truth)}};
}

long long OursChild(const Args& a, const std::string& out) {
  const testing::StationPair pair = OpenPair(a.archive);
  ScanIcpOptions options;
  options.memory_bytes = a.memory;
  options.icp.max_distance_start = 2.0;
  const auto result =
      RegisterScansIcp(*pair.store, pair.source, pair.target, Start(pair, a), options);
  if (!result.ok()) {
    std::fprintf(stderr, "asbuilt_icp: %s\n", result.status().ToString().c_str());
    return -1;
  }
  json record = Errors(result->target_from_source, pair.truth);
  record.update({{"iterations", result->iterations},
                 {"converged", result->converged},
                 {"residual_rms_m", result->residual_rms},
                 {"overlap", result->overlap},
                 {"correspondences", result->correspondences},
                 {"warnings", result->warnings}});
  WriteJson(out, record);
  return static_cast<long long>(result->correspondences);
}

pcl::PointCloud<pcl::PointXYZ>::Ptr ToPcl(const ScanCloud& cloud) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr out(new pcl::PointCloud<pcl::PointXYZ>);
  out->reserve(cloud.points.size());
  for (const Vec3f& p : cloud.points)
    out->push_back(pcl::PointXYZ(p[0], p[1], p[2]));
  return out;
}

template <class Registration>
long long PclChild(const Args& a, const std::string& out) {
  const testing::StationPair pair = OpenPair(a.archive);
  const auto start = std::chrono::steady_clock::now();
  // The samples RegisterScansIcp takes, at the same bounds.
  ScanIcpOptions options;
  options.memory_bytes = a.memory;
  auto samples = SampleScansForIcp(*pair.store, pair.source, pair.target, options);
  if (!samples.ok()) return -1;
  const ScanCloud& source = samples->source;
  const ScanCloud& target = samples->target;
  const double sample_seconds = Seconds(start);

  Registration registration;
  registration.setInputSource(ToPcl(source));
  registration.setInputTarget(ToPcl(target));
  registration.setMaxCorrespondenceDistance(1.0);
  registration.setMaximumIterations(100);
  registration.setTransformationEpsilon(1e-10);
  registration.setEuclideanFitnessEpsilon(1e-10);
  const std::array<double, 16> pose = ToPose(Start(pair, a));
  Eigen::Matrix4f guess;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      guess(r, c) = static_cast<float>(pose[4 * r + c]);
  pcl::PointCloud<pcl::PointXYZ> aligned;
  const auto align_start = std::chrono::steady_clock::now();
  registration.align(aligned, guess);
  const double align_seconds = Seconds(align_start);
  // PCL's float matrix, made the nearest rotation again (it is orthonormal to ~1e-7 only).
  const Eigen::Matrix4d m = registration.getFinalTransformation().template cast<double>();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m.topLeftCorner<3, 3>(),
                                              Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d rotation = svd.matrixU() * svd.matrixV().transpose();
  RigidTransform found;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      found.rotation[3 * r + c] = rotation(r, c);
    found.translation[r] = m(r, 3);
  }
  const Result<RigidTransform> transform = found;
  json record = Errors(*transform, pair.truth);
  record.update({{"converged", registration.hasConverged()},
                 {"fitness", registration.getFitnessScore()},
                 {"sample_seconds", sample_seconds},
                 {"align_seconds", align_seconds},
                 {"source_points", source.points.size()},
                 {"target_points", target.points.size()}});
  WriteJson(out, record);
  return static_cast<long long>(source.points.size());
}

void Report(const char* method, const bench::Phase& phase, const std::string& file, const Args& a) {
  json record = {{"bench", method},
                 {"scene", a.pair.scene},
                 {"grid", std::to_string(a.pair.columns) + "x" + std::to_string(a.pair.rows)},
                 {"memory_bytes", a.memory},
                 {"seconds", phase.seconds},
                 {"cpu_seconds", phase.cpu_seconds},
                 {"peak_rss_kib", phase.peak_rss_kib},
                 {"ok", phase.items >= 0}};
  std::ifstream in(file);
  if (phase.items >= 0 && in) record.update(json::parse(in));
  std::printf("%s\n", record.dump().c_str());
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  Args a = Parse(argc, argv);
  const std::filesystem::path dir =
      a.dir.empty() ? std::filesystem::temp_directory_path() / "asbuilt_bench_registration"
                    : std::filesystem::path(a.dir);
  std::filesystem::create_directories(dir);
  if (a.archive.empty()) {
    a.archive = (dir / "archive").string();
    std::filesystem::remove_all(a.archive);
    const bench::Phase made = bench::RunChild([&]() -> long long {
      auto pair = testing::MakeStationPair(dir.string(), a.pair);
      if (!pair.ok()) {
        std::fprintf(stderr, "pair: %s\n", pair.status().ToString().c_str());
        return -1;
      }
      WriteJson((dir / "pair.json").string(), {{"simulate_seconds", pair->simulate_seconds},
                                               {"ingest_seconds", pair->ingest_seconds},
                                               {"normals_seconds", pair->normals_seconds},
                                               {"source_points", pair->source.stats.points},
                                               {"target_points", pair->target.stats.points}});
      return 1;
    });
    std::filesystem::remove(dir / "pair.ptx");
    if (made.items < 0) Fail("could not make the station pair");
    Report("pair", made, (dir / "pair.json").string(), a);
  }
  const std::string ours = (dir / "ours.json").string();
  Report("asbuilt_icp", bench::RunChild([&] { return OursChild(a, ours); }), ours, a);
  if (a.pcl) {
    const std::string icp = (dir / "pcl_icp.json").string(),
                      gicp = (dir / "pcl_gicp.json").string();
    using Icp = pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ>;
    using Gicp = pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ>;
    Report("pcl_icp", bench::RunChild([&] { return PclChild<Icp>(a, icp); }), icp, a);
    Report("pcl_gicp", bench::RunChild([&] { return PclChild<Gicp>(a, gicp); }), gicp, a);
  }
  if (!a.keep && a.dir.empty()) std::filesystem::remove_all(dir);
  return 0;
}
