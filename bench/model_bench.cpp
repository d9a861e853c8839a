// asbuilt_bench_model --archive A --truth T.json --labels L.bin [--min-points N] [--threads N]
//                     [--step OUT.step] [--primitives P.json] [--features F.jsonl]
//                     [--steel-max-gap M]
//
// Automatic modelling (algorithms/model/construct/auto_model.hpp) of every scan of a simulated
// archive against the detection that feeds it, in the same run: detection per scan (the store
// overload, `threads` strips), the primitives moved to the world frame, the model made from all
// of them, its STEP written and read back (the solids checked valid, the volumes compared), and the
// model scored against the simulator's truth (tests/support/model_truth.hpp).
// Prints one JSON object: seconds of detection and of modelling, the counts and the score.
// With --primitives, the world primitives are read from P.json when it exists (no detection:
// detect_seconds is 0) and written there after detection when it does not: the modelling is
// re-measured in seconds on one detection (minutes on the four-station rack). With --features,
// the model's features are written to F.jsonl (one feature's JSON a line) before the export.
// `fittings_by_min_points`: the elbows', tees', reducers' and flanges' score at --min-points and
// at 1000, 500, 300 and 100 visible points (the rack's fittings all show fewer than 1,500).
// --steel-max-gap re-measures the steel search's occlusion gap (SteelSearchOptions::max_gap).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "algorithms/detect.hpp"
#include "algorithms/model/construct/auto_model.hpp"
#include "algorithms/model/construct/ports.hpp"
#include "algorithms/model/construct/world_primitives.hpp"
#include "algorithms/model/feature_json.hpp"
#include "algorithms/model/solids/model_export.hpp"
#include "storage/archive_meta.hpp"
#include "tests/support/model_truth.hpp"

namespace asbuilt {
namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

[[noreturn]] void Fail(const std::string& what) {
  std::fprintf(stderr, "asbuilt_bench_model: %s\n", what.c_str());
  std::exit(1);
}

template <typename T>
T Check(Result<T> result, const char* what) {
  if (!result.ok()) Fail(std::string(what) + ": " + result.status().ToString());
  return std::move(result).value();
}

nlohmann::json V3(const Vec3& v) {
  return {v[0], v[1], v[2]};
}
Vec3 V3(const nlohmann::json& j) {
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

void WritePrimitives(const std::string& path, const std::vector<ModelInputPrimitive>& all) {
  nlohmann::json j = nlohmann::json::array();
  for (const ModelInputPrimitive& p : all) {
    const Primitive& s = p.surface;
    j.push_back({{"scan", p.scan_id},
                 {"label", p.label},
                 {"axial", {p.axial_min, p.axial_max}},
                 {"points", p.points},
                 {"type", std::string(PrimitiveTypeName(s.type))},
                 {"normal", V3(s.normal)},
                 {"offset", s.offset},
                 {"axis_point", V3(s.axis_point)},
                 {"axis_dir", V3(s.axis_dir)},
                 {"radius", s.radius},
                 {"half_angle", s.half_angle},
                 {"center", V3(s.center)},
                 {"major_minor", {s.major_radius, s.minor_radius}}});
    for (const ModelInputPiece& piece : p.pieces)
      j.back()["pieces"].push_back({V3(piece.box_min), V3(piece.box_max), piece.points});
  }
  std::ofstream out(path);
  out << j.dump();
  if (!out) Fail(path + ": cannot write");
}

std::vector<ModelInputPrimitive> ReadPrimitives(std::ifstream& in, const std::string& path) {
  std::vector<ModelInputPrimitive> all;
  try {
    for (const auto& j : nlohmann::json::parse(in)) {
      ModelInputPrimitive p;
      p.scan_id = j["scan"];
      p.label = j["label"];
      p.axial_min = j["axial"][0];
      p.axial_max = j["axial"][1];
      p.points = j["points"];
      Primitive& s = p.surface;
      s.type = Check(ParsePrimitiveType(j["type"].get<std::string>()), "primitive type");
      s.normal = V3(j["normal"]);
      s.offset = j["offset"];
      s.axis_point = V3(j["axis_point"]);
      s.axis_dir = V3(j["axis_dir"]);
      s.radius = j["radius"];
      s.half_angle = j["half_angle"];
      s.center = V3(j["center"]);
      s.major_radius = j["major_minor"][0];
      s.minor_radius = j["major_minor"][1];
      for (const auto& piece : j.value("pieces", nlohmann::json::array()))
        p.pieces.push_back({V3(piece[0]), V3(piece[1]), piece[2].get<std::uint64_t>()});
      all.push_back(p);
    }
  } catch (const nlohmann::json::exception& e) {
    Fail(path + ": " + e.what());
  }
  return all;
}

nlohmann::json ScoreJson(const testing::ModelScore& score) {
  nlohmann::json j = {
      {"features", score.features}, {"false", score.false_features}, {"falses", score.falses}};
  for (const auto& [role, r] : score.roles)
    j["roles"][role] = {{"truth", r.truth},
                        {"found", r.found},
                        {"size_right", r.size_right},
                        {"max_centre_line_error_mm", 1000 * r.max_centre_line_error},
                        {"volume_within_1_percent", r.volume_within_1_percent},
                        {"max_volume_error", r.max_volume_error},
                        {"fully_seen", r.fully_seen},
                        {"volume_within_1_percent_of_seen", r.volume_within_1_percent_of_seen},
                        {"max_volume_error_of_seen", r.max_volume_error_of_seen},
                        {"length_within_2_percent", r.length_within_2_percent},
                        {"max_axis_angle_deg", r.max_axis_angle * 180 / 3.141592653589793},
                        {"missed", r.missed}};
  return j;
}

int Run(int argc, char** argv) {
  std::string archive, truth, labels, step, primitives_file, features_file;
  std::uint64_t min_points = 1500;
  int threads = 2;
  AutoModelOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) Fail(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "--archive")
      archive = value();
    else if (arg == "--truth")
      truth = value();
    else if (arg == "--labels")
      labels = value();
    else if (arg == "--min-points")
      min_points = std::stoull(value());
    else if (arg == "--threads")
      threads = std::stoi(value());
    else if (arg == "--step")
      step = value();
    else if (arg == "--primitives")
      primitives_file = value();
    else if (arg == "--features")
      features_file = value();
    else if (arg == "--steel-max-gap")
      options.steel_search.max_gap = std::stod(value());
    else
      Fail("unknown argument " + arg +
           " (--archive A --truth T --labels L [--min-points N] [--threads N] [--step OUT]"
           " [--primitives P] [--features F] [--steel-max-gap M])");
  }
  if (archive.empty() || truth.empty() || labels.empty())
    Fail("--archive, --truth and --labels are required");
  StoreOptions read;
  read.read_only = true;
  const auto store = Check(OpenArchive(archive, read), "open");
  const auto scans = Check(ReadScans(*store), "scans");
  std::vector<ModelInputPrimitive> primitives;
  const auto detect_start = std::chrono::steady_clock::now();
  std::uint64_t points = 0;
  std::ifstream cached;
  if (!primitives_file.empty()) cached.open(primitives_file);
  for (const ScanInfo& scan : scans) {
    points += scan.stats.points;
    if (cached.is_open()) continue;
    const DetectResult result = Check(
        DetectPrimitives(*store, scan, DetectOptions{}, {512ull << 20, 256ull << 20}, threads),
        "detection");
    const auto world = WorldPrimitives(result, scan.id, scan.pose);
    primitives.insert(primitives.end(), world.begin(), world.end());
  }
  if (cached.is_open())
    primitives = ReadPrimitives(cached, primitives_file);
  else if (!primitives_file.empty())
    WritePrimitives(primitives_file, primitives);
  const double detect_seconds = Seconds(detect_start);
  const auto& catalogue = *Check(Standards(), "standards");
  const auto model_start = std::chrono::steady_clock::now();
  std::vector<std::uint32_t> scan_ids;
  for (const ScanInfo& scan : scans)
    scan_ids.push_back(scan.id);
  std::uint64_t point_reads_failed = 0;
  const AutoModel model = ModelPipingAutomatically(
      primitives, catalogue, options,
      ArchivePointsInBox(*store, scan_ids, nullptr, point_reads_failed),
      ArchiveFlaggedPointsInBox(*store, scan_ids, nullptr, point_reads_failed));
  const double model_seconds = Seconds(model_start);
  // The model's STEP: written, then read back and checked, as `export-model --check` does.
  const std::string step_path = step.empty() ? archive + "/../model_bench.step" : step;
  const auto export_start = std::chrono::steady_clock::now();
  if (!features_file.empty()) {  // before the export, so that a solid OCCT refuses is seen
    std::ofstream dump(features_file);
    for (const Feature& f : model.features)
      dump << FeatureJson(f).dump() << "\n";
  }
  const ModelExportReport exported =
      Check(ExportModel(model.features, step_path, ModelFileFormat::kStep), "STEP export");
  const double export_seconds = Seconds(export_start);
  const auto read_start = std::chrono::steady_clock::now();
  const auto solids = Check(ReadStepSolids(step_path), "STEP read-back");
  double read_volume = 0;
  for (const StepSolid& s : solids) {
    if (!s.solid.Check().ok()) Fail("STEP read-back: solid " + s.name + " is not valid");
    read_volume += s.solid.Volume();
  }
  const double read_seconds = Seconds(read_start);
  const auto parts = Check(testing::ReadTruthParts(truth, labels), "truth");
  const auto score = testing::ScoreModel(model.features, parts, min_points);
  nlohmann::json out = {{"scans", scans.size()},
                        {"points", points},
                        {"primitives", primitives.size()},
                        {"detect_seconds", detect_seconds},
                        {"model_seconds", model_seconds},
                        {"step_export_seconds", export_seconds},
                        {"step_read_check_seconds", read_seconds},
                        {"step_bytes", exported.bytes},
                        {"step_solids", solids.size()},
                        {"step_volume_relative_error", std::abs(read_volume - exported.volume) /
                                                           std::max(exported.volume, 1e-30)},
                        {"counts",
                         {{"pipes", model.counts.pipes},
                          {"elbows", model.counts.elbows},
                          {"tees", model.counts.tees},
                          {"reducers", model.counts.reducers},
                          {"flanges", model.counts.flanges},
                          {"steel", model.counts.steel},
                          {"steel_flagged_left_out", model.counts.steel_flagged},
                          {"round_bars", model.counts.round_bars},
                          {"flanges_found_in_points", model.counts.rims_found},
                          {"branches_found_in_points", model.counts.branches_found},
                          {"elbow_legs_found_in_points", model.counts.elbow_legs_found},
                          {"ends_extended_along_points", model.counts.ends_extended},
                          {"hidden_gaps_closed", model.counts.gaps_closed},
                          {"unexplained", model.counts.primitives_unexplained}}},
                        {"min_points", min_points},
                        {"score", ScoreJson(score)}};
  // The fittings' recall where the rack has some: none of its fittings shows 1,500 points (the
  // acceptance's threshold), so that figure is empty; the same score at lower thresholds.
  for (const std::uint64_t at : {min_points, std::uint64_t{1000}, std::uint64_t{500},
                                 std::uint64_t{300}, std::uint64_t{100}}) {
    const auto by = testing::ScoreModel(model.features, parts, at);
    nlohmann::json row = {{"min_points", at}};
    for (const char* role : {"elbow", "tee", "reducer", "flange"}) {
      const auto it = by.roles.find(role);
      if (it == by.roles.end()) continue;
      const testing::RoleScore& r = it->second;
      row[role] = {{"truth", r.truth},
                   {"found", r.found},
                   {"size_right", r.size_right},
                   {"volume_within_1_percent", r.volume_within_1_percent},
                   {"max_centre_line_error_mm", 1000 * r.max_centre_line_error}};
    }
    out["fittings_by_min_points"].push_back(row);
  }
  for (const Feature& f : model.features) {
    nlohmann::json j = {{"name", f.name}, {"connections", f.connections.size()}};
    for (const Port& port : FeaturePorts(f))
      j["ports"].push_back(port.point);
    if (const auto* tee = std::get_if<TeeFeature>(&f.geometry)) {
      j["origin"] = tee->branch_origin;
      for (const auto& t : parts)
        if (t.role == "tee") j["tee_errors"].push_back(testing::MatchError(f, t));
    }
    out["features"].push_back(j);
  }
  // Each counted truth pipe: its length, the extent the stations saw and the matching pipe's
  // (metres along the truth's axis from its start), to tell partial views from misplaced ends.
  for (const auto& t : parts) {
    if (t.role != "pipe" || t.points < min_points) continue;
    const Vec3& a = t.start;
    const double length = std::hypot(t.end[0] - a[0], t.end[1] - a[1], t.end[2] - a[2]);
    nlohmann::json j = {{"name", t.name}, {"length", length}, {"seen", {t.seen_from, t.seen_to}}};
    for (const Feature& f : model.features) {
      if (!std::holds_alternative<PipeFeature>(f.geometry) || testing::MatchError(f, t) < 0)
        continue;
      const auto& p = std::get<PipeFeature>(f.geometry);
      auto along = [&](const Vec3& x) {
        double s = 0;
        for (int i = 0; i < 3; ++i)
          s += (x[i] - a[i]) * (t.end[i] - a[i]) / length;
        return s;
      };
      j["model"].push_back({along(p.start), along(p.end)});
    }
    out["truth_pipes"].push_back(j);
  }
  for (const AmbiguousSize& a : model.ambiguous)
    out["ambiguous"].push_back(std::to_string(a.feature) + " " + a.size + " or " + a.other);
  for (const auto& u : model.unexplained)
    out["unexplained"].push_back(std::to_string(u.scan_id) + "/" + std::to_string(u.label) + " " +
                                 u.why);
  std::cout << out.dump(1) << "\n";
  return 0;
}

}  // namespace
}  // namespace asbuilt

int main(int argc, char** argv) {
  return asbuilt::Run(argc, argv);
}
