#include "tools/studio/studio_model_routes.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "algorithms/jobs/fit_job.hpp"
#include "algorithms/model/feature_json.hpp"
#include "algorithms/model/solids/model_export.hpp"
#include "engine/api/model_calls.hpp"
#include "engine/api/render_calls.hpp"
#include "engine/jobs/job.hpp"
#include "index/projection.hpp"
#include "tools/cli/model_outlines.hpp"
#include "tools/studio/studio_request.hpp"
#include "tools/studio/studio_state.hpp"

namespace asbuilt::studio {

using nlohmann::json;

// /api/fit: the fit job on a seed rectangle given as two web-map pixels of `zoom` (x0, y0, x1,
// y1) or as cells (seed_rect); the job's other parameters pass through by name. Answers the cells
// and the job's JSON, what `asbuilt fit --seed-rect ... --json` prints.
ApiAnswer Fit(State& s, const ApiRequest& r) {
  auto scan = Param(r, "scan");
  if (!scan.ok()) return Error(scan.status());
  auto found = s.archive.FindScan(*scan);
  if (!found.ok()) return Error(found.status());
  const ScanInfo* info = &found->scan;
  ParameterTexts texts;
  for (const auto& [key, value] : r.query)
    if (key != "scan" && key != "zoom" && key != "x0" && key != "y0" && key != "x1" && key != "y1")
      texts.Set(key, value);
  if (r.query.count("zoom")) {
    auto zoom = Zoom(r);
    if (!zoom.ok()) return Error(zoom.status());
    double corner[4];
    const char* keys[] = {"x0", "y0", "x1", "y1"};
    for (int i = 0; i < 4; ++i) {
      auto v = Number(r, keys[i]);
      if (!v.ok()) return Error(v.status());
      corner[i] = *v;
    }
    auto a = CellOfPixel(*info, *zoom, {corner[0], corner[1]});
    auto b = CellOfPixel(*info, *zoom, {corner[2], corner[3]});
    if (!a.ok()) return Error(a.status());
    if (!b.ok()) return Error(b.status());
    // The cells whose centres lie inside the rectangle, clamped to the grid.
    const auto lo = [](double v) { return std::max(0.0, std::ceil(v)); };
    const auto hi = [](double v, std::uint32_t n) {
      return std::min<double>(n, std::floor(v) + 1);
    };
    const long u0 = static_cast<long>(lo(std::min(a->column, b->column)));
    const long u1 = static_cast<long>(hi(std::max(a->column, b->column), info->columns));
    const long v0 = static_cast<long>(lo(std::min(a->row, b->row)));
    const long v1 = static_cast<long>(hi(std::max(a->row, b->row), info->rows));
    texts.Set("seed_rect", std::to_string(u0) + "," + std::to_string(v0) + "," +
                               std::to_string(u1) + "," + std::to_string(v1));
  }
  JobOptions options;
  options.scan = std::to_string(info->id);
  options.threads = s.options.budget.threads;
  options.memory_bytes = s.options.budget.memory_bytes;
  options.progress = ProgressMode::kNone;
  const JobObserver* no_observer = nullptr;
  // Fit only reads: it runs on the store holding the scan (a shard of an unmerged job too).
  auto result = RunJob(*s.archive.stores()[found->index], FitJobEntry(), texts, options, nullptr,
                       no_observer);
  if (!result.ok()) return Error(result.status());
  json seed = json::array();
  if (auto it = texts.values().find("seed_rect"); it != texts.values().end()) {
    for (std::size_t at = 0; at <= it->second.size();) {
      const std::size_t comma = std::min(it->second.find(',', at), it->second.size());
      seed.push_back(std::stol(it->second.substr(at, comma - at)));
      at = comma + 1;
    }
  }
  return Json({{"seed_rect", std::move(seed)},
               {"fit", json::parse(result->json)},
               {"summary", result->summary}});
}

ApiAnswer Model(State& s, const ApiRequest&) {
  auto document = api::ModelDocument(s.store, s.model, std::nullopt);
  if (!document.ok()) return Error(document.status());
  return {200, "application/json", *document};
}

ApiAnswer History(State& s, const ApiRequest&) {
  auto document = api::HistoryDocument(s.store, s.model);
  if (!document.ok()) return Error(document.status());
  return {200, "application/json", *document};
}

// /api/model/outlines?scan=S: the model's outlines (what `image --model` draws) as polylines of
// web-map pixels at the scan's pyramid zoom, split where they cross the seam or pass behind.
ApiAnswer Outlines(State& s, const ApiRequest& r) {
  auto scan = Param(r, "scan");
  if (!scan.ok()) return Error(scan.status());
  auto found = s.archive.FindScan(*scan);
  if (!found.ok()) return Error(found.status());
  const ScanInfo* info = &found->scan;
  auto lattice = ScanLattice::FromScan(*info);
  if (!lattice.ok()) return Error(lattice.status());
  const int zoom = web_map::NativeZoom(*lattice);
  std::size_t features = 0;
  auto outlines = cli::ModelOutlines(s.store, features);
  if (!outlines.ok()) return Error(outlines.status());
  const auto& m = info->pose;  // world ← scanner, row-major: scanner = Rᵀ (world − t)
  const double half = static_cast<double>(web_map::LevelSize(zoom)) / 2;
  json lines = json::array();
  for (const std::vector<Vec3>& polyline : *outlines) {
    json line = json::array();
    double last_x = 0;
    for (const Vec3& w : polyline) {
      const Vec3 d{w[0] - m[3], w[1] - m[7], w[2] - m[11]};
      const Vec3 p{m[0] * d[0] + m[4] * d[1] + m[8] * d[2], m[1] * d[0] + m[5] * d[1] + m[9] * d[2],
                   m[2] * d[0] + m[6] * d[1] + m[10] * d[2]};
      const PixelPos px = web_map::PixelAt(zoom, AnglesOf(p));
      if (!line.empty() && std::abs(px.x - last_x) > half) {
        if (line.size() > 1) lines.push_back(std::move(line));
        line = json::array();
      }
      line.push_back({px.x, px.y});
      last_x = px.x;
    }
    if (line.size() > 1) lines.push_back(std::move(line));
  }
  return Json({{"zoom", zoom}, {"features", features}, {"polylines", std::move(lines)}});
}

// /api/model/lines: the model's outlines as world polylines (what `image --model` and
// `view --model` project), for the 3D view.
ApiAnswer Lines(State& s, const ApiRequest&) {
  std::size_t features = 0;
  auto outlines = cli::ModelOutlines(s.store, features);
  if (!outlines.ok()) return Error(outlines.status());
  json lines = json::array();
  for (const std::vector<Vec3>& polyline : *outlines) {
    json line = json::array();
    for (const Vec3& w : polyline)
      line.push_back({w[0], w[1], w[2]});
    lines.push_back(std::move(line));
  }
  return Json({{"features", features}, {"polylines", std::move(lines)}});
}

// /api/model/export.step: the bytes `asbuilt export-model ARCHIVE -o F.step` writes.
ApiAnswer ExportStep(State& s, const ApiRequest&) {
  FeatureModel model;
  {
    auto snapshot = s.store.Snapshot();
    if (!snapshot.ok()) return Error(snapshot.status());
    auto read = ReadModel(*snapshot, std::nullopt);
    if (!read.ok()) return Error(read.status());
    model = std::move(read).value();
  }
  std::string dir = (std::filesystem::temp_directory_path() / "asbuilt-studio-XXXXXX").string();
  if (::mkdtemp(dir.data()) == nullptr)
    return Error(Status::IoError("cannot create a directory for the STEP export"));
  const std::string path = dir + "/model.step";
  ModelExportOptions options;
  options.model_name = s.options.archive;
  auto report = ExportModel(model.features, path, ModelFileFormat::kStep, options);
  std::string bytes;
  if (report.ok()) {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  std::error_code ignored;
  std::filesystem::remove_all(dir, ignored);
  if (!report.ok()) return Error(report.status());
  if (bytes.size() > s.options.budget.max_result_bytes)
    return Error(Status::InvalidArgument("the STEP export is over the per-call limit"), true);
  return {200, "application/step", std::move(bytes)};
}

}  // namespace asbuilt::studio
