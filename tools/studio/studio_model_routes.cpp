#include "tools/studio/studio_model_routes.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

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
