#include "tools/studio/studio_fit_routes.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

#include "algorithms/jobs/fit_job.hpp"
#include "engine/api/render_calls.hpp"
#include "engine/jobs/job.hpp"
#include "index/projection.hpp"
#include "tools/studio/studio_request.hpp"

namespace asbuilt::studio {
namespace {

using nlohmann::json;

// The fit job's parameters of a request: a seed rectangle given as two web-map pixels of `zoom`
// (x0, y0, x1, y1) or as cells (seed_rect); the job's other parameters pass through by name.
struct FitRequest {
  ScanInfo scan;
  ParameterTexts texts;
  std::size_t store = 0;  // of s.archive.stores(): the store holding the scan
};

Result<FitRequest> FitRequestOf(State& s, const ApiRequest& r) {
  ASBUILT_ASSIGN_OR_RETURN(const std::string scan, Param(r, "scan"));
  ASBUILT_ASSIGN_OR_RETURN(const FederatedArchive::Located found, s.archive.FindScan(scan));
  FitRequest fit{found.scan, {}, found.index};
  const ScanInfo& info = fit.scan;
  ParameterTexts& texts = fit.texts;
  for (const auto& [key, value] : r.query)
    if (key != "scan" && key != "zoom" && key != "x0" && key != "y0" && key != "x1" && key != "y1")
      texts.Set(key, value);
  if (r.query.count("zoom")) {
    ASBUILT_ASSIGN_OR_RETURN(const int zoom, Zoom(r));
    double corner[4];
    const char* keys[] = {"x0", "y0", "x1", "y1"};
    for (int i = 0; i < 4; ++i) {
      ASBUILT_ASSIGN_OR_RETURN(corner[i], Number(r, keys[i]));
    }
    ASBUILT_ASSIGN_OR_RETURN(const CellPos a, CellOfPixel(info, zoom, {corner[0], corner[1]}));
    ASBUILT_ASSIGN_OR_RETURN(const CellPos b, CellOfPixel(info, zoom, {corner[2], corner[3]}));
    // The cells whose centres lie inside the rectangle, clamped to the grid.
    const auto lo = [](double v) { return std::max(0.0, std::ceil(v)); };
    const auto hi = [](double v, std::uint32_t n) {
      return std::min<double>(n, std::floor(v) + 1);
    };
    const long u0 = static_cast<long>(lo(std::min(a.column, b.column)));
    const long u1 = static_cast<long>(hi(std::max(a.column, b.column), info.columns));
    const long v0 = static_cast<long>(lo(std::min(a.row, b.row)));
    const long v1 = static_cast<long>(hi(std::max(a.row, b.row), info.rows));
    texts.Set("seed_rect", std::to_string(u0) + "," + std::to_string(v0) + "," +
                               std::to_string(u1) + "," + std::to_string(v1));
  }
  return fit;
}

// The seed_rect of `texts` as numbers (none when the seed was given otherwise).
json SeedRect(const ParameterTexts& texts) {
  json seed = json::array();
  if (auto it = texts.values().find("seed_rect"); it != texts.values().end()) {
    for (std::size_t at = 0; at <= it->second.size();) {
      const std::size_t comma = std::min(it->second.find(',', at), it->second.size());
      seed.push_back(std::stol(it->second.substr(at, comma - at)));
      at = comma + 1;
    }
  }
  return seed;
}

}  // namespace

// GET /api/fit: the fit at once. Answers the cells and the job's JSON, what `asbuilt fit
// --seed-rect ... --json` prints.
ApiAnswer Fit(State& s, const ApiRequest& r) {
  auto fit = FitRequestOf(s, r);
  if (!fit.ok()) return Error(fit.status());
  JobOptions options;
  options.scan = std::to_string(fit->scan.id);
  options.threads = s.options.budget.threads;
  options.memory_bytes = s.options.budget.memory_bytes;
  options.progress = ProgressMode::kNone;
  const JobObserver* no_observer = nullptr;
  // Fit only reads: it runs on the store holding the scan (a shard of an unmerged job too).
  auto result = RunJob(*s.archive.stores()[fit->store], FitJobEntry(), fit->texts, options,
                       nullptr, no_observer);
  if (!result.ok()) return Error(result.status());
  return Json({{"seed_rect", SeedRect(fit->texts)},
               {"fit", json::parse(result->json)},
               {"summary", result->summary}});
}

// POST /api/fit (the same parameters, in the query): the fit job started (StudioJobs), 202 with
// the job and the seed_rect; its region as it grows and its result are GET /api/jobs/ID's.
ApiAnswer StartFit(State& s, const ApiRequest& r) {
  auto fit = FitRequestOf(s, r);
  if (!fit.ok()) return Error(fit.status());
  StudioJobs::Refusal refusal = StudioJobs::Refusal::kNone;
  auto id = s.jobs->Start(std::string(FitJobEntry().name), std::to_string(fit->scan.id), fit->texts,
                          &refusal);
  if (!id.ok()) {
    ApiAnswer answer = Error(id.status());
    if (refusal == StudioJobs::Refusal::kOverloaded) answer.status = 503;
    return answer;
  }
  auto described = s.jobs->Describe(*id);
  if (!described.ok()) return Error(described.status());
  json j = std::move(described).value();
  j["seed_rect"] = SeedRect(fit->texts);
  return Json(j, 202);
}

void AddRegionPixels(State& s, json& job) {
  if (!job.contains("partial") || !job["partial"].is_object()) return;
  const json& partial = job["partial"];
  if (!partial.contains("region") || !partial.contains("scan")) return;
  auto found = s.archive.FindScan(std::to_string(partial["scan"].get<std::uint32_t>()));
  if (!found.ok()) return;
  auto lattice = ScanLattice::FromScan(found->scan);
  if (!lattice.ok()) return;
  const int zoom = web_map::NativeZoom(*lattice);
  const double half = static_cast<double>(web_map::LevelSize(zoom)) / 2;
  const json& region = partial["region"];
  const long block = region.value("block", 1L);
  const long columns = region.value("columns", 0L), rows = region.value("rows", 0L);
  // A cell's centre is its integer position: the block's edges lie half a cell out.
  const auto pixel = [&](long u, long v) {
    return web_map::PixelAt(zoom, lattice->AnglesAt(CellPos{u - 0.5, v - 0.5}));
  };
  json rects = json::array();
  for (const json& run : region["runs"]) {
    const long v = run[0].get<long>();
    const long r0 = v * block, r1 = std::min(rows, (v + 1) * block);
    for (std::size_t k = 1; k + 1 < run.size(); k += 2) {
      const long c0 = run[k].get<long>() * block;
      const long c1 = std::min(columns, run[k + 1].get<long>() * block);
      // A run whose pixels span less than its columns do crosses the map's seam: split it there
      // (found block by block).
      const double per_column = static_cast<double>(web_map::LevelSize(zoom)) *
                                std::abs(found->scan.azimuth_step) / (2 * std::numbers::pi);
      const bool whole =
          std::abs(std::abs(pixel(c1, r0).x - pixel(c0, r0).x) - (c1 - c0) * per_column) < 1;
      const auto add = [&](long from, long to) {
        if (to <= from) return;
        const PixelPos a = pixel(from, r0), b = pixel(to, r1);
        rects.push_back(
            {std::min(a.x, b.x), std::min(a.y, b.y), std::max(a.x, b.x), std::max(a.y, b.y)});
      };
      long from = c0;
      for (long c = c0 + block; !whole && c < c1; c += block) {
        if (std::abs(pixel(c, r0).x - pixel(c - block, r0).x) <= half) continue;
        add(from, c - block);  // the block across the seam is left out
        from = c;
      }
      add(from, c1);
    }
  }
  job["pixels"] = {{"zoom", zoom}, {"rects", std::move(rects)}};
}

}  // namespace asbuilt::studio
