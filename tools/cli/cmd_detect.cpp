// `asbuilt detect ARCHIVE [--scan ID] -o primitives.json`: automatic detection of base surfaces
// over whole scans (algorithms/detect.hpp), the `labels` layer (algorithms/labels_layer.hpp) and
// the primitives table as JSON.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "algorithms/detect.hpp"
#include "algorithms/labels_layer.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/primitive_json.hpp"

namespace asbuilt::cli {
namespace {

struct DetectCliOptions {
  std::string archive, scan, output;
  double tolerance = 0.004, angle = 15;
  std::uint64_t min_points = 400;
  bool planes_only = false;
};

// The archive's visitor lock (the file engine/visitor_job.cpp locks): detection writes a layer,
// so it excludes visitor jobs and other detections.
class ArchiveLock {
 public:
  ~ArchiveLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  Status Acquire(const std::string& archive) {
    const std::string path = archive + "/visitors.lock";
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) return Status::IoError(path + ": " + std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0)
      return Status::InvalidArgument(archive + ": another visitor job is writing to this archive");
    return Status::Ok();
  }

 private:
  int fd_ = -1;
};

std::string Parameters(const DetectOptions& d) {
  return "tolerance=" + std::to_string(d.distance_tolerance) +
         " angle=" + std::to_string(d.angle_tolerance_degrees) +
         " min_points=" + std::to_string(d.min_points) + " curved=" + (d.curved ? "1" : "0");
}

nlohmann::json PrimitiveJson(const DetectedPrimitive& p) {
  nlohmann::json j = FitJson(p.fit);
  j["id"] = p.id;
  j["points"] = p.points;
  j["distance_tolerance"] = p.distance_tolerance;
  j["bbox_min"] = Vec3Json(p.box_min);
  j["bbox_max"] = Vec3Json(p.box_max);
  const PrimitiveType type = p.fit.primitive.type;
  if (type == PrimitiveType::kCylinder || type == PrimitiveType::kCone)
    j["axial_extent"] = nlohmann::json::array({p.axial_min, p.axial_max});
  nlohmann::json pieces = nlohmann::json::array();
  for (const DetectedPiece& piece : p.pieces)
    pieces.push_back({{"points", piece.points},
                      {"bbox_min", Vec3Json(piece.box_min)},
                      {"bbox_max", Vec3Json(piece.box_max)},
                      {"tiles", piece.tiles.size()}});
  j["pieces"] = std::move(pieces);
  return j;
}

Status RunDetect(const DetectCliOptions& o, const CommonOptions& common) {
  DetectOptions detect;
  detect.distance_tolerance = o.tolerance;
  detect.angle_tolerance_degrees = o.angle;
  detect.min_points = o.min_points;
  detect.curved = !o.planes_only;
  ASBUILT_ASSIGN_OR_RETURN(auto store, OpenArchive(o.archive, StoreOptions{}));
  ArchiveLock lock;
  ASBUILT_RETURN_IF_ERROR(lock.Acquire(o.archive));
  ASBUILT_ASSIGN_OR_RETURN(std::vector<ScanInfo> scans, ReadScans(*store));
  if (!o.scan.empty()) {
    ASBUILT_ASSIGN_OR_RETURN(ScanInfo chosen, FindScan(scans, o.scan));
    scans = {chosen};
  }
  if (scans.empty()) return Status::NotFound(o.archive + ": holds no scan");
  nlohmann::json out{{"format", "asbuilt-primitives"},
                     {"version", 1},
                     {"frame", "scanner"},
                     {"labels_layer", kLabelsLayer},
                     {"parameters", Parameters(detect)},
                     {"scans", nlohmann::json::array()}};
  for (const ScanInfo& scan : scans) {
    const auto start = std::chrono::steady_clock::now();
    DetectResult result;
    {
      // Half the budget caches decoded tiles, a quarter holds the label maps.
      ASBUILT_ASSIGN_OR_RETURN(auto tiles,
                               SurfaceTiles::Open(*store, scan, common.memory_bytes / 2));
      ProgressReporter progress("detect scan " + std::to_string(scan.id),
                                (detect.curved ? 2ull : 1ull) * tiles->grid().tile_count(), "tiles",
                                common.progress);
      auto detected = DetectPrimitives(*tiles, detect, common.memory_bytes / 4, &progress);
      progress.Finish();
      if (!detected.ok()) return detected.status().WithContext("scan " + std::to_string(scan.id));
      result = std::move(detected).value();
    }  // the tiles' snapshot ends before the layer is written
    ASBUILT_RETURN_IF_ERROR(WriteLabelsLayer(*store, scan, result.labels, Parameters(detect)));
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    nlohmann::json primitives = nlohmann::json::array();
    std::map<std::string, int> by_type;
    for (const DetectedPrimitive& p : result.primitives) {
      primitives.push_back(PrimitiveJson(p));
      ++by_type[std::string(PrimitiveTypeName(p.fit.primitive.type))];
    }
    const DetectStats& s = result.stats;
    out["scans"].push_back({{"scan", scan.id},
                            {"name", scan.name},
                            {"pose", scan.pose},
                            {"points", s.points},
                            {"points_labelled", s.points_labelled},
                            {"seconds", seconds},
                            {"stats",
                             {{"plane_seeds", s.plane_seeds},
                              {"curved_seeds", s.curved_seeds},
                              {"regions", s.regions},
                              {"undone_planes", s.undone_planes},
                              {"tiles_decoded", s.tiles_decoded}}},
                            {"primitives", std::move(primitives)}});
    if (!common.quiet) {
      std::string types;
      for (const auto& [name, count] : by_type)
        types += (types.empty() ? "" : ", ") + std::to_string(count) + " " + name;
      std::fprintf(stderr,
                   "scan %u: %zu primitives (%s) from %llu regions, %.1f %% of %llu points "
                   "labelled, %.1f s\n",
                   scan.id, result.primitives.size(), types.c_str(),
                   static_cast<unsigned long long>(s.regions),
                   s.points ? 100.0 * double(s.points_labelled) / double(s.points) : 0.0,
                   static_cast<unsigned long long>(s.points), seconds);
    }
  }
  const std::string text = out.dump(1) + "\n";
  if (o.output == "-") {
    std::fwrite(text.data(), 1, text.size(), stdout);
    return Status::Ok();
  }
  std::ofstream file(o.output, std::ios::binary | std::ios::trunc);
  file << text;
  file.close();
  if (!file) return Status::IoError(o.output + ": cannot write");
  return Status::Ok();
}

}  // namespace

void AddDetectCommand(CLI::App& app, Invocation& invocation) {
  auto options = std::make_shared<DetectCliOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "detect",
      "Detect planes, cylinders, cones, spheres and tori over whole scans (needs 'asbuilt "
      "normals'): layer 'labels' and a primitives table",
      [options, &invocation]() -> Status { return RunDetect(*options, invocation.common); });
  command->add_option("archive", options->archive, "Archive directory")->required();
  command->add_option("--scan", options->scan, "Scan id or name (default: every scan)");
  command->add_option("-o,--output", options->output, "primitives.json, or - for stdout")
      ->required();
  command->add_option("--tolerance", options->tolerance, "Smallest distance tolerance, metres")
      ->capture_default_str()
      ->check(CLI::Range(0.0001, 1.0));
  command->add_option("--angle", options->angle, "Normal-angle tolerance, degrees")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 90.0));
  command->add_option("--min-points", options->min_points, "Smallest primitive kept, points")
      ->capture_default_str()
      ->check(CLI::Range(10, 1 << 30));
  command->add_flag("--planes-only", options->planes_only, "Skip the curved pass");
}

}  // namespace asbuilt::cli
