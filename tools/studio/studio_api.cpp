#include "tools/studio/studio_api.hpp"

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <list>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <tuple>

#include "algorithms/jobs/fit_job.hpp"
#include "algorithms/model/feature_edit.hpp"
#include "algorithms/model/feature_json.hpp"
#include "algorithms/model/solids/model_export.hpp"
#include "engine/api/model_calls.hpp"
#include "engine/imaging/image_pyramid.hpp"
#include "engine/imaging/pyramid_tile.hpp"
#include "engine/imaging/stored_overview.hpp"
#include "engine/jobs/job.hpp"
#include "engine/points/point_query.hpp"
#include "engine/tiles/scan_reader.hpp"
#include "index/projection.hpp"
#include "tools/cli/model_make.hpp"
#include "tools/cli/model_outlines.hpp"
#include "tools/cli/pick_json.hpp"
#include "tools/studio/studio_mesh.hpp"

namespace asbuilt::studio {
namespace {

using nlohmann::json;
constexpr double kRadian = std::numbers::pi / 180;
// The studio's stretch: percentiles from this many tiles spread over the scan (ComputeShading's
// sample_tiles), so the first image costs those tiles rather than a pass over the whole scan.
// Its tiles and views are `asbuilt tiles|view --stretch-tiles 256`'s.
constexpr std::uint32_t kStretchTiles = 256;

ApiAnswer Json(const json& j, int status = 200) {
  return {status, "application/json", j.dump()};
}

ApiAnswer Error(const Status& status, bool too_large = false) {
  int code = 500;
  switch (status.code()) {
    case StatusCode::kInvalidArgument:
    case StatusCode::kBadInput:
      code = 400;
      break;
    case StatusCode::kNotFound:
      code = 404;
      break;
    case StatusCode::kUnsupported:
      code = 422;
      break;
    default:
      break;
  }
  if (too_large) code = 413;
  return Json(
      {{"error", "[" + std::string(StatusCodeName(status.code())) + "] " + status.message()}},
      code);
}

// The query parameter `key`; kInvalidArgument naming it when absent.
Result<std::string> Param(const ApiRequest& r, const std::string& key) {
  const auto it = r.query.find(key);
  if (it == r.query.end() || it->second.empty())
    return Status::InvalidArgument("parameter " + key + " is missing");
  return it->second;
}

Result<double> Number(const ApiRequest& r, const std::string& key) {
  ASBUILT_ASSIGN_OR_RETURN(const std::string text, Param(r, key));
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (*end != '\0' || !std::isfinite(v))
    return Status::InvalidArgument("parameter " + key + ": '" + text + "' is not a number");
  return v;
}

Result<json> Body(const ApiRequest& r) {
  json j = json::parse(r.body, nullptr, false);
  if (j.is_discarded())
    return Status::BadInput("the request body is not valid JSON (" + std::to_string(r.body.size()) +
                            " bytes)");
  if (!j.is_object()) return Status::BadInput("the request body is not a JSON object");
  return j;
}

// The ids of body field `key`: an array of unsigned integers.
Result<std::vector<std::uint64_t>> Ids(const json& body, const char* key) {
  if (!body.contains(key) || !body[key].is_array())
    return Status::BadInput(std::string(key) + ": not an array of feature ids");
  std::vector<std::uint64_t> ids;
  for (const json& id : body[key]) {
    if (!id.is_number_unsigned())
      return Status::BadInput(std::string(key) + ": not an array of feature ids");
    ids.push_back(id.get<std::uint64_t>());
  }
  return ids;
}

// The cell of a web-map pixel of zoom `zoom` on `scan`'s lattice.
Result<CellPos> CellOfPixel(const ScanInfo& scan, int zoom, PixelPos pixel) {
  ASBUILT_ASSIGN_OR_RETURN(const ScanLattice lattice, ScanLattice::FromScan(scan));
  return lattice.CellAt(web_map::AnglesAt(zoom, pixel));
}

Result<int> Zoom(const ApiRequest& r) {
  ASBUILT_ASSIGN_OR_RETURN(const double z, Number(r, "zoom"));
  if (z < 0 || z > web_map::kMaxZoom || z != std::floor(z))
    return Status::InvalidArgument("parameter zoom: " + std::to_string(z) + " is not 0..16");
  return static_cast<int>(z);
}

}  // namespace

struct StudioApi::State {
  TileStore& store;
  StudioApiOptions options;
  api::ModelFunctions model;
  // One shading per scan and kind (kStretchTiles), computed once: the first request computes it
  // while the others for the same key wait (a page asks for a dozen tiles at once).
  struct ShadingEntry {
    std::mutex mutex;
    std::optional<Shading> shading;
  };
  std::mutex shading_mutex;
  std::map<std::pair<std::uint32_t, ImageKind>, std::shared_ptr<ShadingEntry>> shadings;

  // The tiles answered, least recently used first out past kTileCacheBytes: a coarse tile reads
  // every tile row of the scan its pixels cross (a zoom-2 tile a twelfth of the scan), so panning
  // back or switching kinds back answers from here. Kept as long as the shading is (the studio's
  // own edits write no points); an empty entry is a tile with no return (404).
  static constexpr std::size_t kTileCacheBytes = 64u << 20;
  using TileKey = std::tuple<std::uint32_t, ImageKind, int, std::uint32_t, std::uint32_t>;
  std::mutex tile_mutex;
  std::list<std::pair<TileKey, std::shared_ptr<const std::string>>> tile_lru;  // newest first
  std::map<TileKey, decltype(tile_lru)::iterator> tile_index;
  std::size_t tile_bytes = 0;

  std::shared_ptr<const std::string> CachedTile(const TileKey& key) {
    std::lock_guard lock(tile_mutex);
    const auto it = tile_index.find(key);
    if (it == tile_index.end()) return nullptr;
    tile_lru.splice(tile_lru.begin(), tile_lru, it->second);
    return it->second->second;
  }
  void CacheTile(const TileKey& key, std::shared_ptr<const std::string> png) {
    std::lock_guard lock(tile_mutex);
    if (tile_index.count(key)) return;
    tile_bytes += png->size();
    tile_lru.emplace_front(key, std::move(png));
    tile_index[key] = tile_lru.begin();
    while (tile_bytes > kTileCacheBytes && tile_lru.size() > 1) {
      tile_bytes -= tile_lru.back().second->size();
      tile_index.erase(tile_lru.back().first);
      tile_lru.pop_back();
    }
  }

  using Route = std::function<ApiAnswer(State&, const ApiRequest&)>;

  Result<Shading> ShadingOf(const ScanInfo& scan, ImageKind kind) {
    std::shared_ptr<ShadingEntry> entry;
    {
      std::lock_guard lock(shading_mutex);
      auto& slot = shadings[{scan.id, kind}];
      if (!slot) slot = std::make_shared<ShadingEntry>();
      entry = slot;
    }
    std::lock_guard lock(entry->mutex);
    if (!entry->shading && kStretchTiles == kOverviewStretchTiles) {
      // The stored overview's (stored_overview.hpp): the same shading, read.
      ASBUILT_ASSIGN_OR_RETURN(entry->shading, StoredOverviewShading(store, scan, kind));
    }
    if (!entry->shading) {
      ASBUILT_ASSIGN_OR_RETURN(
          entry->shading,
          ComputeShading(store, scan, kind, std::nullopt, options.budget.threads, kStretchTiles));
    }
    return *entry->shading;
  }

  // An edit through ApplyEdit, answered as `asbuilt model ... --json` prints it, and the head.
  ApiAnswer Edit(const api::EditMaker& make) {
    auto applied = api::ApplyEdit(store, options.archive, make);
    if (!applied.ok()) return Error(applied.status());
    json features = json::array();
    for (const auto* list : {&applied->edit.added, &applied->edit.replaced})
      for (const Feature& f : *list)
        features.push_back(FeatureJson(f));
    return Json({{"version", VersionJson(applied->version)},
                 {"head", applied->version.id},
                 {"features", std::move(features)}});
  }
};

namespace {

using State = StudioApi::State;

ApiAnswer ServerInfo(State& s, const ApiRequest&) {
  return Json({{"archive", std::filesystem::path(s.options.archive).filename().string()},
               {"version", s.options.version},
               {"writable", s.options.writable},
               {"max_result_bytes", s.options.budget.max_result_bytes}});
}

// Each scan with what the page needs: its kinds and the pyramid's zoom and extent.
Result<json> ScanJson(State& s, const ScanInfo& scan) {
  json j{{"id", scan.id},
         {"name", scan.name},
         {"columns", scan.columns},
         {"rows", scan.rows},
         {"structured", scan.structured},
         {"points", scan.stats.points},
         {"tile_size", scan.tile_size},
         {"azimuth_wraps", scan.azimuth_wraps},
         // θ0, Δθ, φ0, Δφ (radians): the 3D view finds the cells it looks at (mesh3d.js)
         {"lattice", {scan.azimuth_start, scan.azimuth_step, scan.zenith_start, scan.zenith_step}},
         {"pose", scan.pose},  // world ← scanner, row-major (the spherical view turns by it)
         {"origin_world", {scan.pose[3], scan.pose[7], scan.pose[11]}}};
  if (scan.stats.has_bbox) j["bbox_world"] = scan.stats.bbox_world;
  json kinds = json::array({"reflectance", "range"});
  if (scan.has_colour) kinds.push_back("colour");
  ASBUILT_ASSIGN_OR_RETURN(const auto reader, ScanReader::Open(s.store, scan, {}));
  for (const auto& [layer, kind] : {std::pair{"normals", "normals"}, {"labels", "labels"}}) {
    ASBUILT_ASSIGN_OR_RETURN(const auto found, reader->FindLayer(layer));
    if (found) kinds.push_back(kind);
  }
  j["kinds"] = std::move(kinds);
  PyramidOptions pyramid;
  pyramid.memory_bytes = ~0ull;  // the plan only: no bands are allocated here
  if (auto plan = PlanImagePyramid(scan, pyramid); plan.ok()) {
    const PyramidLevel& level = plan->levels.back();
    const std::uint64_t n = web_map::LevelSize(plan->max_zoom);
    std::uint64_t x0 = std::uint64_t{level.x0} * web_map::kTileSize;
    std::uint64_t x1 = x0 + std::uint64_t{level.columns} * web_map::kTileSize;
    if (x1 > n) x0 = 0, x1 = n;  // across the seam: the whole width
    j["pyramid"] = {{"max_zoom", plan->max_zoom},
                    {"extent",
                     {x0, std::uint64_t{level.y0} * web_map::kTileSize, x1,
                      std::uint64_t{level.y0 + level.rows} * web_map::kTileSize}}};
  } else {
    j["pyramid"] = nullptr;  // a camera's picture: no web map
  }
  return j;
}

ApiAnswer Scans(State& s, const ApiRequest&) {
  auto scans = ReadScans(s.store);
  if (!scans.ok()) return Error(scans.status());
  json list = json::array();
  for (const ScanInfo& scan : *scans) {
    auto j = ScanJson(s, scan);
    if (!j.ok()) return Error(j.status());
    list.push_back(std::move(j).value());
  }
  return Json({{"scans", std::move(list)}});
}

// /api/tiles/SCAN/KIND/Z/X/Y.png: one tile of the pyramid, rendered now (404: no return in it).
ApiAnswer Tile(State& s, const ApiRequest& r) {
  std::vector<std::string> parts;
  for (std::size_t at = std::string("/api/tiles/").size(); at <= r.path.size();) {
    const std::size_t slash = std::min(r.path.find('/', at), r.path.size());
    parts.push_back(r.path.substr(at, slash - at));
    at = slash + 1;
  }
  if (parts.size() != 5 || parts[4].size() < 5 || !parts[4].ends_with(".png"))
    return Error(Status::InvalidArgument("a tile is /api/tiles/SCAN/KIND/Z/X/Y.png"));
  parts[4].resize(parts[4].size() - 4);
  std::uint32_t zxy[3];
  for (int i = 0; i < 3; ++i) {
    char* end = nullptr;
    const unsigned long v = std::strtoul(parts[2 + i].c_str(), &end, 10);
    if (parts[2 + i].empty() || *end != '\0' || v > (1u << 16))
      return Error(
          Status::InvalidArgument("tile coordinate '" + parts[2 + i] + "' is not a whole number"));
    zxy[i] = static_cast<std::uint32_t>(v);
  }
  auto kind = ParseImageKind(parts[1]);
  if (!kind.ok()) return Error(kind.status());
  auto scan = api::LookUpScan(s.store, parts[0]);
  if (!scan.ok()) return Error(scan.status());
  const State::TileKey key{scan->id, *kind, static_cast<int>(zxy[0]), zxy[1], zxy[2]};
  const auto answer = [](const std::string& png) {
    if (png.empty())
      return ApiAnswer{404, "application/json", R"({"error": "no return in this tile"})"};
    return ApiAnswer{200, "image/png", png};
  };
  if (auto cached = s.CachedTile(key)) return answer(*cached);
  auto shading = s.ShadingOf(*scan, *kind);
  if (!shading.ok()) return Error(shading.status());
  PyramidTileRequest request;
  request.zoom = static_cast<int>(zxy[0]);
  request.x = zxy[1];
  request.y = zxy[2];
  request.memory_bytes = s.options.budget.memory_bytes;
  request.threads = s.options.budget.threads;
  auto tile = RenderPyramidTile(s.store, *scan, *shading, request);
  if (!tile.ok()) return Error(tile.status());
  auto png = std::make_shared<const std::string>(
      tile->has_value() ? std::string((*tile)->begin(), (*tile)->end()) : std::string());
  s.CacheTile(key, png);
  return answer(*png);
}

// /api/image: what `asbuilt image` writes, with its options as parameters.
ApiAnswer Image(State& s, const ApiRequest& r) {
  api::ImageQuery query;
  auto scan = Param(r, "scan");
  if (!scan.ok()) return Error(scan.status());
  query.scan = *scan;
  const auto option = [&](const char* key) -> const std::string* {
    const auto it = r.query.find(key);
    return it == r.query.end() ? nullptr : &it->second;
  };
  Status parsed = Status::Ok();
  const auto parse = [&](const char* key, auto parser, auto& out) {
    if (const std::string* text = option(key); text && parsed.ok()) {
      auto value = parser(*text);
      if (value.ok())
        out = *value;
      else
        parsed = value.status().WithContext(std::string("parameter ") + key);
    }
  };
  parse("kind", ParseImageKind, query.options.kind);
  parse("projection", ParseImageProjection, query.options.projection);
  parse("size", ParseImageSize, query.options.size);
  parse("sampling", ParseSampling, query.options.sampling);
  std::optional<Percentiles> percentiles;
  parse("percentile", ParsePercentiles, percentiles);
  if (!parsed.ok()) return Error(parsed);
  query.options.percentiles = percentiles;
  bool too_large = false;
  auto image = api::ImageCall(s.store, query, s.options.budget, &too_large);
  if (!image.ok()) return Error(image.status(), too_large);
  return {200, "image/png", std::string(image->png.begin(), image->png.end())};
}

// /api/view?scan&yaw&pitch&fov&size=WxH[&kind][&model=1]: the perspective view from the scanner
// (seed 000 §3.2, Fig 6) that `asbuilt view --yaw --pitch --fov --size --stretch-tiles 256
// [--model]` writes.
ApiAnswer View(State& s, const ApiRequest& r) {
  api::ViewQuery query;
  auto scan = Param(r, "scan");
  if (!scan.ok()) return Error(scan.status());
  query.scan = *scan;
  auto yaw = Number(r, "yaw");
  auto pitch = Number(r, "pitch");
  auto fov = Number(r, "fov");
  auto size = Param(r, "size");
  for (const Status& st : {yaw.status(), pitch.status(), fov.status(), size.status()})
    if (!st.ok()) return Error(st);
  auto parsed = ParseImageSize(*size);
  if (!parsed.ok()) return Error(parsed.status().WithContext("parameter size"));
  if (auto kind = r.query.find("kind"); kind != r.query.end()) {
    auto k = ParseImageKind(kind->second);
    if (!k.ok()) return Error(k.status().WithContext("parameter kind"));
    query.options.kind = *k;
  }
  // The studio's stretch, from its cache (the pass is then not repeated per view).
  auto info = api::LookUpScan(s.store, *scan);
  if (!info.ok()) return Error(info.status());
  auto shading = s.ShadingOf(*info, query.options.kind);
  if (!shading.ok()) return Error(shading.status());
  query.options.stretch_tiles = kStretchTiles;
  query.options.shading = *shading;
  if (auto model = r.query.find("model"); model != r.query.end() && model->second == "1") {
    std::size_t features = 0;  // `view --model`: the model's outlines drawn over the view
    auto outlines = cli::ModelOutlines(s.store, features);
    if (!outlines.ok()) return Error(outlines.status());
    query.options.overlay = std::move(outlines).value();
  }
  query.by_angles = true;
  query.yaw_deg = *yaw;
  query.pitch_deg = *pitch;
  query.fov_deg = *fov;
  query.width = parsed->width;
  query.height = parsed->height;
  bool too_large = false;
  auto view = api::ViewCall(s.store, query, s.options.budget, &too_large);
  if (!view.ok()) return Error(view.status(), too_large);
  return {200, "image/png", std::string(view->png.begin(), view->png.end())};
}

// /api/pick: the point `asbuilt pick --json` finds, by a web-map pixel (zoom, x, y) or by
// azimuth and zenith in degrees.
ApiAnswer PickPoint(State& s, const ApiRequest& r) {
  api::PickQuery query;
  auto scan = Param(r, "scan");
  if (!scan.ok()) return Error(scan.status());
  query.scan = *scan;
  if (r.query.count("window")) {
    auto window = Number(r, "window");
    if (!window.ok() || *window < 0 || *window > 64)
      return Error(Status::InvalidArgument("parameter window: cells 0..64"));
    query.window = static_cast<int>(*window);
  }
  if (r.query.count("zoom")) {
    auto zoom = Zoom(r);
    auto x = Number(r, "x");
    auto y = Number(r, "y");
    for (const Status& st : {zoom.status(), x.status(), y.status()})
      if (!st.ok()) return Error(st);
    query.direction = web_map::AnglesAt(*zoom, {*x, *y});
  } else {
    auto azimuth = Number(r, "azimuth");
    auto zenith = Number(r, "zenith");
    for (const Status& st : {azimuth.status(), zenith.status()})
      if (!st.ok()) return Error(st);
    query.direction = {*azimuth * kRadian, *zenith * kRadian};
  }
  auto pick = api::PickCall(s.store, query);
  if (!pick.ok()) return Error(pick.status());
  return {200, "application/json", cli::PickJson(*pick, std::nullopt)};
}

// /api/fit: the fit job on a seed rectangle given as two web-map pixels of `zoom` (x0, y0, x1,
// y1) or as cells (seed_rect); the job's other parameters pass through by name. Answers the cells
// and the job's JSON, what `asbuilt fit --seed-rect ... --json` prints.
ApiAnswer Fit(State& s, const ApiRequest& r) {
  auto scan = Param(r, "scan");
  if (!scan.ok()) return Error(scan.status());
  auto info = api::LookUpScan(s.store, *scan);
  if (!info.ok()) return Error(info.status());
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
  auto result = RunJob(s.store, FitJobEntry(), texts, options, nullptr, no_observer);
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

// "a,b,c,..." → exactly `n` finite numbers; kInvalidArgument naming the parameter otherwise.
Result<std::vector<double>> NumberList(const ApiRequest& r, const std::string& key, std::size_t n) {
  ASBUILT_ASSIGN_OR_RETURN(const std::string text, Param(r, key));
  std::vector<double> values;
  for (std::size_t at = 0; at <= text.size();) {
    const std::size_t comma = std::min(text.find(',', at), text.size());
    const std::string part = text.substr(at, comma - at);
    char* end = nullptr;
    const double v = std::strtod(part.c_str(), &end);
    if (part.empty() || *end != '\0' || !std::isfinite(v))
      return Status::InvalidArgument("parameter " + key + ": '" + part + "' is not a number");
    values.push_back(v);
    at = comma + 1;
  }
  if (values.size() != n)
    return Status::InvalidArgument("parameter " + key + ": " + std::to_string(values.size()) +
                                   " numbers, not " + std::to_string(n));
  return values;
}

// /api/points?scan&box=xmin,ymin,zmin,xmax,ymax,zmax[&step&limit]: the points QueryPointsInBox
// finds (what the query API's `points` call and `asbuilt query ADDRESS points` answer) for the 3D
// view, which asks for blocks of the scan with a step by their distance (level of detail).
// Binary, little-endian: "ASPT", uint32 count, uint32 truncated (0/1), uint32 0, float64 origin
// x y z (the box's centre), then count × float32 x y z relative to the origin (world frame: a
// float32 of a site's coordinates would lose millimetres), then count × uint8 intensity 0..255.
ApiAnswer Points(State& s, const ApiRequest& r) {
  PointQuery query;
  auto scan = Param(r, "scan");
  if (!scan.ok()) return Error(scan.status());
  query.scans = {*scan};
  auto box = NumberList(r, "box", 6);
  if (!box.ok()) return Error(box.status());
  query.box.min = {(*box)[0], (*box)[1], (*box)[2]};
  query.box.max = {(*box)[3], (*box)[4], (*box)[5]};
  for (const char* key : {"step", "limit"}) {
    if (!r.query.count(key)) continue;
    auto v = Number(r, key);
    const double most = key == std::string("step") ? 4e9 : 1e12;
    if (!v.ok() || *v < 1 || *v != std::floor(*v) || *v > most)
      return Error(Status::InvalidArgument(std::string("parameter ") + key +
                                           ": a whole number of at least 1"));
    if (key == std::string("step"))
      query.step = static_cast<std::uint32_t>(*v);
    else
      query.limit = static_cast<std::uint64_t>(*v);
  }
  constexpr std::uint64_t kHeader = 40, kPoint = 13;
  if (kHeader + query.limit * kPoint > s.options.budget.max_result_bytes)
    return Error(Status::InvalidArgument(std::to_string(query.limit) +
                                         " points may be over the per-call limit; ask for fewer"),
                 true);
  auto found = QueryPointsInBox(s.store, query);
  if (!found.ok()) return Error(found.status());
  const std::uint64_t n = found->points();
  std::string bytes(kHeader + n * kPoint, '\0');
  const Vec3 origin{(query.box.min[0] + query.box.max[0]) / 2,
                    (query.box.min[1] + query.box.max[1]) / 2,
                    (query.box.min[2] + query.box.max[2]) / 2};
  const std::uint32_t head[4] = {0x54505341u /* "ASPT" */, static_cast<std::uint32_t>(n),
                                 found->truncated ? 1u : 0u, 0u};
  std::memcpy(bytes.data(), head, sizeof head);
  std::memcpy(bytes.data() + 16, origin.data(), 24);
  std::size_t at = 0;
  for (const ScanPointSet& set : found->scans)
    for (std::size_t i = 0; i < set.size(); ++i, ++at) {
      const float xyz[3] = {static_cast<float>(set.x[i] - origin[0]),
                            static_cast<float>(set.y[i] - origin[1]),
                            static_cast<float>(set.z[i] - origin[2])};
      std::memcpy(bytes.data() + kHeader + at * 12, xyz, 12);
      bytes[kHeader + n * 12 + at] = static_cast<char>(
          static_cast<std::uint8_t>(std::lround(255 * std::clamp(set.intensity[i], 0.0f, 1.0f))));
    }
  return {200, "application/octet-stream", std::move(bytes)};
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
  auto info = api::LookUpScan(s.store, *scan);
  if (!info.ok()) return Error(info.status());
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

// POST /api/model/from-fit {"surface": a fit's or detection's JSON, "as", "primitive", "scan",
// "name", ...}: what `asbuilt model from-fit --surface FILE ... --json` makes.
ApiAnswer FromFit(State& s, const ApiRequest& r) {
  auto body = Body(r);
  if (!body.ok()) return Error(body.status());
  if (!body->contains("surface") || !(*body)["surface"].is_object())
    return Error(Status::BadInput("surface: not a JSON object (a fit's or a detection's JSON)"));
  cli::FromFitRequest request;
  try {
    request.as = body->value("as", std::string("pipe"));
    request.name = body->value("name", std::string());
    request.kind = body->value("kind", std::string("slip-on"));
    if (body->contains("primitive")) request.primitive = (*body)["primitive"].get<std::uint32_t>();
    if (body->contains("scan")) request.scan = (*body)["scan"].get<std::uint32_t>();
    request.rim = body->value("rim", std::vector<std::string>());
    request.trace = body->value("trace", std::vector<std::string>());
    request.thickness = body->value("thickness", 0.0);
    request.snap_degrees = body->value("snap_degrees", 5.0);
    request.sweep_degrees = body->value("sweep_degrees", 180.0);
    request.hub_diameter = body->value("hub_diameter", 0.0);
    request.hub_length = body->value("hub_length", 0.0);
  } catch (const json::exception& e) {
    return Error(
        Status::BadInput(std::string("a field of the request has the wrong type: ") + e.what()));
  }
  const std::string source = "the request's surface";
  auto surface = cli::ReadFitSurface((*body)["surface"].dump(), source, request);
  if (!surface.ok()) return Error(surface.status());
  auto scans = ReadScans(s.store);
  if (!scans.ok()) return Error(scans.status());
  return s.Edit([&](const FeatureModel& model, const ModelHead& head) {
    return cli::FromFitEdit(model, head, *scans, *surface, request, source);
  });
}

ApiAnswer Connect(State& s, const ApiRequest& r) {
  auto body = Body(r);
  if (!body.ok()) return Error(body.status());
  auto ids = Ids(*body, "ids");
  if (!ids.ok()) return Error(ids.status());
  if (ids->size() != 2) return Error(Status::BadInput("ids: connect joins two pipes"));
  const bool short_radius = body->value("short_radius", false);
  return s.Edit([&](const FeatureModel& model, const ModelHead& head) {
    return cli::ConnectEdit(model, head, (*ids)[0], (*ids)[1], short_radius);
  });
}

ApiAnswer Copy(State& s, const ApiRequest& r) {
  auto body = Body(r);
  if (!body.ok()) return Error(body.status());
  auto ids = Ids(*body, "ids");
  if (!ids.ok()) return Error(ids.status());
  const int count = body->value("count", 1);
  if (count < 1 || count > 100000) return Error(Status::BadInput("count: 1..100000"));
  Vec3 step{0, 0, 0};
  if (body->contains("step")) {
    const json& v = (*body)["step"];
    if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() ||
        !v[2].is_number())
      return Error(Status::BadInput("step: not [x, y, z]"));
    step = {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
  }
  return s.Edit([&](const FeatureModel& model, const ModelHead& head) {
    return CopyEdit(model, *ids, head.next_feature_id, count, step);
  });
}

ApiAnswer UndoRedo(State& s, bool undo) {
  auto answer = api::UndoRedoModel(s.store, s.options.archive, s.model, undo);
  if (!answer.ok()) return Error(answer.status());
  return {200, "application/json", *answer};
}

struct RouteEntry {
  const char* method;
  const char* path;  // exact, or a prefix when it ends in '/'
  State::Route run;
};

const std::vector<RouteEntry>& Routes() {
  static const std::vector<RouteEntry> routes = {
      {"GET", "/api/server", ServerInfo},
      {"GET", "/api/scans", Scans},
      {"GET", "/api/tiles/", Tile},
      {"GET", "/api/image", Image},
      {"GET", "/api/view", View},
      {"GET", "/api/pick", PickPoint},
      {"GET", "/api/points", Points},
      {"GET", "/api/mesh",
       [](State& s, const ApiRequest& r) {
         bool too_large = false;
         auto answer = MeshCall(s.store, s.options, r, too_large);
         return answer.ok() ? *answer : Error(answer.status(), too_large);
       }},
      {"GET", "/api/fit", Fit},
      {"GET", "/api/model", Model},
      {"GET", "/api/model/history", History},
      {"GET", "/api/model/outlines", Outlines},
      {"GET", "/api/model/lines", Lines},
      {"GET", "/api/model/export.step", ExportStep},
      {"POST", "/api/model/from-fit", FromFit},
      {"POST", "/api/model/connect", Connect},
      {"POST", "/api/model/copy", Copy},
      {"POST", "/api/model/undo", [](State& s, const ApiRequest&) { return UndoRedo(s, true); }},
      {"POST", "/api/model/redo", [](State& s, const ApiRequest&) { return UndoRedo(s, false); }},
  };
  return routes;
}

}  // namespace

StudioApi::StudioApi(TileStore& store, StudioApiOptions options, api::ModelFunctions model)
    : state_(new State{store, std::move(options), std::move(model), {}, {}, {}, {}, {}, 0}) {}

StudioApi::~StudioApi() = default;

ApiAnswer StudioApi::Handle(const ApiRequest& request) {
  bool path_known = false;
  for (const RouteEntry& route : Routes()) {
    const std::string_view path = route.path;
    const bool match = path.ends_with('/') ? request.path.starts_with(path) : request.path == path;
    if (!match) continue;
    path_known = true;
    if (request.method != route.method) continue;
    try {
      return route.run(*state_, request);
    } catch (const std::exception& e) {  // the API edge: a bug answers 500, the server lives on
      return Error(Status::Internal(e.what()));
    }
  }
  if (path_known)
    return Json(
        {{"error", "[invalidArgument] " + request.method + " is not a method of " + request.path}},
        405);
  return Json({{"error", "[notFound] no API call " + request.path}}, 404);
}

}  // namespace asbuilt::studio
