#include "algorithms/jobs/detect_job.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>

#include "algorithms/detect.hpp"
#include "algorithms/jobs/primitive_json.hpp"
#include "algorithms/jobs/snap_report.hpp"
#include "algorithms/labels_layer.hpp"
#include "engine/run/first_error.hpp"
#include "engine/tiles/layer_writer.hpp"
#include "engine/tiles/well_known_layers.hpp"
#include "index/tile_grid.hpp"

namespace asbuilt {
namespace {

constexpr ParameterSpec kDetectParameters[] = {
    {.name = "tolerance",
     .type = ParameterType::kNumber,
     .default_text = "0.004",
     .help = "Smallest distance tolerance, metres",
     .min = 0.0001,
     .max = 1},
    {.name = "angle",
     .type = ParameterType::kNumber,
     .default_text = "15",
     .help = "Normal-angle tolerance, degrees",
     .min = 1,
     .max = 90},
    {.name = "min_points",
     .type = ParameterType::kInteger,
     .default_text = "400",
     .help = "Smallest primitive kept, points",
     .min = 10,
     .max = 1 << 30},
    {.name = "planes_only",
     .type = ParameterType::kFlag,
     .default_text = "false",
     .help = "Skip the curved pass"},
    kStandardParameter,
    kSnapToleranceParameter,
};

Result<DetectOptions> DetectOptionsOf(const ParameterValues& values) {
  DetectOptions detect;
  ASBUILT_ASSIGN_OR_RETURN(detect.snap, SnapOptionsOf(values));
  detect.distance_tolerance = values.Number("tolerance");
  detect.angle_tolerance_degrees = values.Number("angle");
  detect.min_points = static_cast<std::uint64_t>(values.Integer("min_points"));
  detect.curved = !values.Flag("planes_only");
  return detect;
}

// The canonical text of the parameters, recorded with the labels layer's job record.
std::string ParametersText(const DetectOptions& d) {
  return "tolerance=" + std::to_string(d.distance_tolerance) +
         " angle=" + std::to_string(d.angle_tolerance_degrees) +
         " min_points=" + std::to_string(d.min_points) + " curved=" + (d.curved ? "1" : "0") + " " +
         SnapParametersText(d.snap);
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
  if (p.snapped) AddSnapJson(*p.snapped, j);
  if (!p.snap_error.empty()) {
    j["standard"] = nullptr;
    j["no_standard"] = "standard: not snapped, its fit failed: " + p.snap_error;
  }
  nlohmann::json pieces = nlohmann::json::array();
  for (const DetectedPiece& piece : p.pieces)
    pieces.push_back({{"points", piece.points},
                      {"bbox_min", Vec3Json(piece.box_min)},
                      {"bbox_max", Vec3Json(piece.box_max)},
                      {"tiles", piece.tiles.size()}});
  j["pieces"] = std::move(pieces);
  return j;
}

// The scan's entry of the primitives table, and its summary line.
nlohmann::json ScanJson(const ScanInfo& scan, const DetectResult& result, double seconds,
                        std::string& summary) {
  nlohmann::json primitives = nlohmann::json::array();
  std::map<std::string, int> by_type;
  int snapped = 0, unsnapped = 0;
  for (const DetectedPrimitive& p : result.primitives) {
    primitives.push_back(PrimitiveJson(p));
    ++by_type[std::string(PrimitiveTypeName(p.fit.primitive.type))];
    if (p.snapped && p.snapped->snapped) ++snapped;
    if ((p.snapped && !p.snapped->snapped) || !p.snap_error.empty()) ++unsnapped;
  }
  const DetectStats& s = result.stats;
  std::string types;
  for (const auto& [name, count] : by_type)
    types += (types.empty() ? "" : ", ") + std::to_string(count) + " " + name;
  char line[512];
  std::snprintf(line, sizeof line,
                "scan %u: %zu primitives (%s) from %llu regions, %.1f %% of %llu points "
                "labelled, %.1f s\n",
                scan.id, result.primitives.size(), types.c_str(),
                static_cast<unsigned long long>(s.regions),
                s.points ? 100.0 * double(s.points_labelled) / double(s.points) : 0.0,
                static_cast<unsigned long long>(s.points), seconds);
  summary += line;
  if (snapped + unsnapped > 0)
    summary += "scan " + std::to_string(scan.id) + ": " + std::to_string(snapped) +
               " cylinders snapped to a standard size, " + std::to_string(unsnapped) +
               " with none within tolerance (\"no_standard\" in the table)\n";
  return {{"scan", scan.id},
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
            {"edge_on", s.edge_on},
            {"tiles_decoded", s.tiles_decoded},
            {"maps_peak_bytes", s.maps_peak_bytes},
            {"maps_packs", s.maps_packs}}},
          {"primitives", std::move(primitives)}};
}

}  // namespace

Result<DetectResult> DetectAndLabelScan(const JobContext& context, const DetectOptions& detect,
                                        const ScanInfo& scan, std::size_t index,
                                        std::size_t scans) {
  const std::uint64_t memory = context.options.memory_bytes;
  DetectResult result;
  {
    // Three eighths of the budget cache decoded tiles, a quarter holds the label maps (shared out
    // among the strips running at once); the rest is for what no budget bounds exactly: the
    // readers' recent fronts, the regions' member lists, the pieces, the packed labels, the
    // archive's pages mapped between releases and the heap's slack (at --memory 256M on a
    // 9.3 M-point scan, half the budget for the cache gave a peak RSS of 308 MB).
    ASBUILT_ASSIGN_OR_RETURN(
        const TileGrid grid,
        TileGrid::Create(scan.columns, scan.rows, scan.tile_size, scan.azimuth_wraps));
    ScanProgress progress(context.observer, context.options.progress, "detect", scan, index, scans,
                          (detect.curved ? 2ull : 1ull) * grid.tile_count());
    auto detected = DetectPrimitives(context.store, scan, detect, {memory / 8 * 3, memory / 4},
                                     static_cast<int>(context.options.threads),
                                     &progress.reporter(), context.cancel);
    progress.Finish();
    if (!detected.ok()) return detected.status().WithContext("scan " + std::to_string(scan.id));
    result = std::move(detected).value();
  }  // the tiles' snapshot ends before the layer is written
  // The last point where a cancel leaves the scan's labels as they were.
  if (CancelRequested(context.cancel))
    return Status::Cancelled("scan " + std::to_string(scan.id) + ": detection cancelled");
  ASBUILT_RETURN_IF_ERROR(
      WriteLabelsLayer(context.store, scan, result.labels, ParametersText(detect)));
  return result;
}

Status RequireNormals(const JobContext& context, const std::vector<ScanInfo>& scans) {
  ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, context.store.Snapshot());
  return RequireCompleteLayer(snapshot, scans, layers::kNormals, "normals", "normals");
}

std::string DetectParametersText(const DetectOptions& detect) {
  return ParametersText(detect);
}

Result<std::string> MergePrimitiveTables(const std::vector<std::string>& tables) {
  nlohmann::json merged;
  for (const std::string& text : tables) {
    nlohmann::json table = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (table.is_discarded() || !table.is_object() || !table.contains("scans") ||
        !table["scans"].is_array())
      return Status::BadInput("a primitives table to merge is not one: '" + text.substr(0, 80) +
                              "'");
    if (merged.is_null()) {
      merged = std::move(table);
      continue;
    }
    for (const char* key : {"format", "version", "frame", "parameters"})
      if (table.value(key, nlohmann::json()) != merged.value(key, nlohmann::json()))
        return Status::BadInput(std::string("primitives tables to merge differ in '") + key + "'");
    for (nlohmann::json& scan : table["scans"])
      merged["scans"].push_back(std::move(scan));
  }
  if (merged.is_null()) return Status::BadInput("no primitives table to merge");
  std::stable_sort(merged["scans"].begin(), merged["scans"].end(),
                   [](const nlohmann::json& a, const nlohmann::json& b) {
                     return a.value("scan", 0u) < b.value("scan", 0u);
                   });
  return merged.dump();
}

namespace {

Result<JobResult> RunDetectJob(const JobContext& context) {
  ASBUILT_ASSIGN_OR_RETURN(const DetectOptions detect, DetectOptionsOf(context.parameters));
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<ScanInfo> scans,
                           SelectScans(context.store, context.options.scan));
  ASBUILT_RETURN_IF_ERROR(RequireNormals(context, scans));
  nlohmann::json out{{"format", "asbuilt-primitives"},
                     {"version", 1},
                     {"frame", "scanner"},
                     {"labels_layer", kLabelsLayer},
                     {"parameters", ParametersText(detect)},
                     {"scans", nlohmann::json::array()}};
  JobResult report;
  for (std::size_t index = 0; index < scans.size(); ++index) {
    const auto start = std::chrono::steady_clock::now();
    ASBUILT_ASSIGN_OR_RETURN(
        const DetectResult result,
        DetectAndLabelScan(context, detect, scans[index], index, scans.size()));
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    out["scans"].push_back(ScanJson(scans[index], result, seconds, report.summary));
  }
  report.json = out.dump();
  return report;
}

constexpr JobEntry kDetectJob{
    "detect",
    "detect planes, cylinders, cones, spheres and tori over whole scans (needs the `normals` "
    "layer): writes layer `labels` and returns the primitives table",
    true, kDetectParameters, RunDetectJob};

}  // namespace

const JobEntry& DetectJobEntry() {
  return kDetectJob;
}

}  // namespace asbuilt
