#include "tools/studio/studio_image_routes.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>

#include "engine/api/render_calls.hpp"
#include "engine/imaging/image_pyramid.hpp"
#include "engine/imaging/pick.hpp"
#include "engine/imaging/pyramid_tile.hpp"
#include "engine/points/point_query.hpp"
#include "engine/tiles/scan_reader.hpp"
#include "index/projection.hpp"
#include "tools/cli/model_outlines.hpp"
#include "tools/cli/pick_json.hpp"
#include "tools/studio/studio_request.hpp"
#include "tools/studio/studio_state.hpp"

namespace asbuilt::studio {
namespace {

using nlohmann::json;
constexpr double kRadian = std::numbers::pi / 180;

// Each scan with what the page needs: its kinds and the pyramid's zoom and extent.
Result<json> ScanJson(const TileStore& store, const ScanInfo& scan) {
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
  ASBUILT_ASSIGN_OR_RETURN(const auto reader, ScanReader::Open(store, scan, {}));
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

}  // namespace

ApiAnswer ServerInfo(State& s, const ApiRequest&) {
  return Json({{"archive", std::filesystem::path(s.options.archive).filename().string()},
               {"version", s.options.version},
               {"writable", s.options.writable},
               {"max_result_bytes", s.options.budget.max_result_bytes}});
}

ApiAnswer Scans(State& s, const ApiRequest&) {
  // Every store's scans (an unmerged --cluster job's shards too), by id.
  std::vector<std::pair<std::uint32_t, json>> listed;
  for (const auto& store : s.archive.stores()) {
    auto scans = ReadScans(*store);
    if (!scans.ok()) return Error(scans.status());
    for (const ScanInfo& scan : *scans) {
      auto j = ScanJson(*store, scan);
      if (!j.ok()) return Error(j.status());
      listed.emplace_back(scan.id, std::move(j).value());
    }
  }
  std::sort(listed.begin(), listed.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  json list = json::array();
  for (auto& [id, j] : listed)
    list.push_back(std::move(j));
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
  auto found = s.archive.FindScan(parts[0]);
  if (!found.ok()) return Error(found.status());
  const ScanInfo* scan = &found->scan;
  const State::TileKey key{scan->id, *kind, static_cast<int>(zxy[0]), zxy[1], zxy[2]};
  const std::uint64_t seen = s.stamp.load();  // before the render's snapshot is taken
  const auto answer = [](const std::string& png) {
    if (png.empty())
      return ApiAnswer{404, "application/json", R"({"error": "no return in this tile"})"};
    return ApiAnswer{200, "image/png", png};
  };
  if (auto cached = s.CachedTile(key)) return answer(*cached);
  auto shading = s.ShadingOf(*found, *kind);
  if (!shading.ok()) return Error(shading.status());
  PyramidTileRequest request;
  request.zoom = static_cast<int>(zxy[0]);
  request.x = zxy[1];
  request.y = zxy[2];
  request.memory_bytes = s.options.budget.memory_bytes;
  request.threads = s.options.budget.threads;
  auto tile = RenderPyramidTile(*found->store, *scan, *shading, request);
  if (!tile.ok()) return Error(tile.status());
  auto png = std::make_shared<const std::string>(
      tile->has_value() ? std::string((*tile)->begin(), (*tile)->end()) : std::string());
  s.CacheTile(key, png, seen);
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
  auto image = api::ImageCall(s.archive, query, s.options.budget, &too_large);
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
  auto info = s.archive.FindScan(*scan);
  if (!info.ok()) return Error(info.status());
  auto shading = s.ShadingOf(*info, query.options.kind);
  if (!shading.ok()) return Error(shading.status());
  query.options.stretch_tiles = kStretchTiles;
  query.options.shading = *shading;
  query.options.cells_cache = s.cells.get();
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
  auto view = api::ViewCall(s.archive, query, s.options.budget, &too_large);
  if (!view.ok()) return Error(view.status(), too_large);
  return {200, "image/png", std::string(view->png.begin(), view->png.end())};
}

// /api/pick: the point `asbuilt pick --json` finds, by a web-map pixel (zoom, x, y) or by
// azimuth and zenith in degrees, and with plane=nx,ny,nz,d or cylinder=px,py,pz,dx,dy,dz,r
// (scanner frame) the ray's intersection with that surface (`pick --plane|--cylinder`).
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
  // The base surface the ray is intersected with, as `pick --plane|--cylinder` takes it.
  using Parser = Result<BaseSurface> (*)(std::string_view);
  const std::pair<const char*, Parser> surfaces[] = {{"plane", ParsePlane},
                                                     {"cylinder", ParseCylinder}};
  for (const auto& [key, parse] : surfaces) {
    if (const auto it = r.query.find(key); it != r.query.end()) {
      if (query.surface) return Error(Status::InvalidArgument("give plane or cylinder, not both"));
      auto surface = parse(it->second);
      if (!surface.ok())
        return Error(surface.status().WithContext(std::string("parameter ") + key));
      query.surface = *surface;
    }
  }
  query.cells_cache = s.cells.get();
  auto pick = api::PickCall(s.archive, query);
  if (!pick.ok()) return Error(pick.status());
  return {200, "application/json", cli::PickJson(*pick, query.surface)};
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
  auto found = QueryPointsInBox(s.archive.StorePointers(), query);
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

}  // namespace asbuilt::studio
