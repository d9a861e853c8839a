#include "engine/imaging/stored_overview.hpp"

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <sstream>

#include "engine/imaging/image_pyramid.hpp"
#include "engine/imaging/image_render.hpp"
#include "engine/imaging/pyramid_tile.hpp"
#include "engine/tiles/layer_job_record.hpp"
#include "engine/tiles/well_known_layers.hpp"
#include "index/projection.hpp"
#include "storage/overview_blob.hpp"

namespace asbuilt {
namespace {

std::string HexDouble(double v) {
  char text[64];
  std::snprintf(text, sizeof text, "%a", v);
  return text;
}

// The derived layer a kind shows, or empty for the kinds of the points themselves.
std::string_view LayerOf(ImageKind kind) {
  switch (kind) {
    case ImageKind::kNormals:
    case ImageKind::kConfidence:
      return layers::kNormals;
    case ImageKind::kLabels:
      return layers::kLabels;
    case ImageKind::kDistance:
      return layers::kDistance;
    case ImageKind::kRegions:
      return layers::kRegions;
    default:
      return {};
  }
}

// What the image of `kind` shows, as it is now (the header's stamp).
Result<std::string> CurrentStamp(const ReadSnapshot& snapshot, const ScanInfo& scan,
                                 ImageKind kind) {
  const std::string_view layer = LayerOf(kind);
  std::ostringstream stamp;
  if (layer.empty()) {
    const ScanStats& s = scan.stats;
    stamp << "grid " << scan.columns << ' ' << scan.rows << ' ' << scan.tile_size << ' '
          << scan.azimuth_wraps << scan.structured << scan.has_colour << scan.camera.has_value()
          << ' ' << HexDouble(scan.azimuth_start) << ' ' << HexDouble(scan.azimuth_step) << ' '
          << HexDouble(scan.zenith_start) << ' ' << HexDouble(scan.zenith_step) << " points "
          << s.points << ' ' << s.stacked << ' ' << s.no_return << ' ' << HexDouble(s.intensity_min)
          << ' ' << HexDouble(s.intensity_max);
    for (double v : s.bbox_scanner)
      stamp << ' ' << HexDouble(v);
    stamp << " source " << scan.source.size() << ':' << scan.source;
    return stamp.str();
  }
  ASBUILT_ASSIGN_OR_RETURN(const auto catalogue, ReadLayers(snapshot));
  const LayerInfo* info = nullptr;
  for (const LayerInfo& l : catalogue)
    if (l.name == layer) info = &l;
  const std::string what = "scan " + std::to_string(scan.id) + " " + scan.name;
  if (info == nullptr) return Status::NotFound(what + " has no " + std::string(layer) + " layer");
  const std::string key = LayerJobKey(scan.id, info->id);
  ASBUILT_ASSIGN_OR_RETURN(const auto value, snapshot.Get(Db::kLedger, key));
  if (!value) return Status::NotFound(what + " has no " + std::string(layer) + " layer");
  ASBUILT_ASSIGN_OR_RETURN(const LayerJobRecord record, DecodeLayerJobRecord(*value));
  if (!record.complete)
    return Status::BadInput(what + ": its " + std::string(layer) +
                            " layer is not complete (its job was interrupted or is running)");
  stamp << "layer " << info->id << ' ';
  char hex[3];
  for (std::uint8_t byte : *value) {
    std::snprintf(hex, sizeof hex, "%02x", byte);
    stamp << hex;
  }
  return stamp.str();
}

struct Head {
  std::uint32_t version = 0;
  std::string kind;
  double lo = 0, hi = 0;
  int max_zoom = -1;
  std::string stamp;
};

std::vector<std::uint8_t> EncodeHead(const Head& head) {
  std::ostringstream text;
  text << "asbuilt-overview " << head.version << "\nkind " << head.kind << "\nsampling nearest"
       << "\nlo " << HexDouble(head.lo) << "\nhi " << HexDouble(head.hi) << "\nzooms 0 "
       << head.max_zoom << "\nstamp " << head.stamp << "\n";
  const std::string s = text.str();
  return {s.begin(), s.end()};
}

// nullopt for a head this build cannot read (a newer version): the overview is not used.
std::optional<Head> DecodeHead(const std::vector<std::uint8_t>& bytes) {
  std::istringstream text(std::string(bytes.begin(), bytes.end()));
  Head head;
  std::string word, sampling, lo, hi;
  int first_zoom = -1;
  if (!(text >> word >> head.version) || word != "asbuilt-overview" ||
      head.version != kOverviewFormatVersion)
    return std::nullopt;
  if (!(text >> word >> head.kind) || word != "kind") return std::nullopt;
  if (!(text >> word >> sampling) || word != "sampling" || sampling != "nearest")
    return std::nullopt;
  if (!(text >> word >> lo) || word != "lo") return std::nullopt;
  if (!(text >> word >> hi) || word != "hi") return std::nullopt;
  if (!(text >> word >> first_zoom >> head.max_zoom) || word != "zooms" || first_zoom != 0)
    return std::nullopt;
  if (!(text >> word) || word != "stamp") return std::nullopt;
  text.get();
  std::getline(text, head.stamp);
  head.lo = std::strtod(lo.c_str(), nullptr);
  head.hi = std::strtod(hi.c_str(), nullptr);
  return head;
}

std::uint8_t Code(ImageKind kind) {
  return static_cast<std::uint8_t>(kind);
}

// The tiles of one zoom into `batch`: the level's rectangle rendered as one separable image, so
// the scan is decoded once per zoom (a tile at a time would decode each tile row of the scan once
// per tile column), each band of 256 rows cut into its tiles as it completes. Every pixel samples
// its cell as the tile rendered alone does (PyramidCells, RenderSeparable), so the tiles are
// RenderPyramidTile's bytes (stored_overview_test checks it).
Status RenderLevel(const TileStore& store, const ScanInfo& scan, const Shading& shading,
                   const OverviewOptions& options, const PyramidLevel& level, WriteBatch& batch,
                   OverviewSummary& summary) {
  constexpr std::uint32_t kTile = web_map::kTileSize;
  ASBUILT_ASSIGN_OR_RETURN(const ScanLattice lattice, ScanLattice::FromScan(scan));
  const std::size_t width = std::size_t{level.columns} * kTile;
  std::vector<double> columns(width), rows(std::size_t{level.rows} * kTile);
  PyramidCells(lattice, level.zoom, std::uint64_t{level.x0} * kTile, columns,
               std::uint64_t{level.y0} * kTile, rows);
  CellWindowOptions window_options;
  window_options.channels = {ChannelOf(shading.kind)};
  window_options.budget_bytes = options.memory_bytes;
  window_options.threads = options.threads;
  ASBUILT_ASSIGN_OR_RETURN(auto window, CellWindow::Open(store, scan, window_options));
  const std::size_t pixel = static_cast<std::size_t>(PixelBytes(shading.kind)) + 1;
  const std::uint64_t sphere = web_map::LevelSize(level.zoom) / kTile;
  std::vector<std::uint8_t> band(width * kTile * pixel), tile(std::size_t{kTile} * kTile * pixel);
  return RenderSeparable(
      *window, 0, shading, Sampling::kNearest, SeparableImage{columns, rows, true}, options.threads,
      [&](std::uint32_t y, std::span<const std::uint8_t> row) -> Status {
        std::copy(row.begin(), row.end(), band.begin() + std::size_t{y % kTile} * width * pixel);
        if (y % kTile != kTile - 1) return Status::Ok();
        for (std::uint32_t i = 0; i < level.columns; ++i) {
          for (std::uint32_t r = 0; r < kTile; ++r)
            std::copy_n(band.begin() + (std::size_t{r} * width + std::size_t{i} * kTile) * pixel,
                        std::size_t{kTile} * pixel, tile.begin() + std::size_t{r} * kTile * pixel);
          ASBUILT_ASSIGN_OR_RETURN(const auto png,
                                   EncodePyramidTile(tile, static_cast<int>(pixel)));
          if (!png) continue;
          const auto x = static_cast<std::uint32_t>((std::uint64_t{level.x0} + i) % sphere);
          PutOverviewTile(batch, scan.id, Code(shading.kind), static_cast<std::uint8_t>(level.zoom),
                          x, level.y0 + y / kTile, *png);
          ++summary.tiles;
          summary.bytes += png->size();
        }
        return Status::Ok();
      },
      nullptr);
}

}  // namespace

Result<OverviewSummary> WriteStoredOverview(TileStore& store, const ScanInfo& scan, ImageKind kind,
                                            const OverviewOptions& options) {
  OverviewSummary summary;
  Head head;
  head.version = kOverviewFormatVersion;
  head.kind = std::string(ImageKindName(kind));
  {
    ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store.Snapshot());
    ASBUILT_ASSIGN_OR_RETURN(head.stamp, CurrentStamp(snapshot, scan, kind));
  }
  PyramidOptions pyramid;
  pyramid.memory_bytes = ~0ull;  // the plan only
  ASBUILT_ASSIGN_OR_RETURN(const PyramidPlan plan, PlanImagePyramid(scan, pyramid));
  if (options.max_zoom < 0 || options.max_zoom > web_map::kMaxZoom)
    return Status::InvalidArgument("an overview's zoom must be 0..16");
  summary.max_zoom = std::min(options.max_zoom, plan.max_zoom);
  ASBUILT_ASSIGN_OR_RETURN(summary.shading, ComputeShading(store, scan, kind, std::nullopt,
                                                           options.threads, kOverviewStretchTiles));
  head.lo = summary.shading.lo;
  head.hi = summary.shading.hi;
  head.max_zoom = summary.max_zoom;
  WriteBatch batch;
  for (int zoom = 0; zoom <= summary.max_zoom; ++zoom)
    ASBUILT_RETURN_IF_ERROR(RenderLevel(store, scan, summary.shading, options,
                                        plan.levels[static_cast<std::size_t>(zoom)], batch,
                                        summary));
  PutOverviewHead(batch, scan.id, Code(kind), EncodeHead(head));
  // The old overview goes first (its head sorts first), so no reader pairs a new head with an
  // old tile; the new one goes in whole, head and tiles in one transaction.
  ASBUILT_RETURN_IF_ERROR(DeleteOverview(store, scan.id, Code(kind)));
  ASBUILT_RETURN_IF_ERROR(store.Apply(batch).status());
  return summary;
}

namespace {

// The head of the current overview of `kind`, or nullopt (none, another version, another stamp).
Result<std::optional<Head>> CurrentHead(const ReadSnapshot& snapshot, const ScanInfo& scan,
                                        ImageKind kind) {
  ASBUILT_ASSIGN_OR_RETURN(const auto bytes, ReadOverviewHead(snapshot, scan.id, Code(kind)));
  if (!bytes) return std::optional<Head>();
  std::optional<Head> head = DecodeHead(*bytes);
  if (!head || head->kind != ImageKindName(kind)) return std::optional<Head>();
  auto stamp = CurrentStamp(snapshot, scan, kind);
  if (!stamp.ok() || *stamp != head->stamp) return std::optional<Head>();
  return head;
}

}  // namespace

Result<std::optional<std::vector<std::uint8_t>>> StoredOverviewTile(const TileStore& store,
                                                                    const ScanInfo& scan,
                                                                    const Shading& shading,
                                                                    int zoom, std::uint32_t x,
                                                                    std::uint32_t y) {
  using Answer = std::optional<std::vector<std::uint8_t>>;
  if (zoom < 0 || zoom > web_map::kMaxZoom) return Answer();
  ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store.Snapshot());
  ASBUILT_ASSIGN_OR_RETURN(const auto head, CurrentHead(snapshot, scan, shading.kind));
  if (!head || zoom > head->max_zoom || head->lo != shading.lo || head->hi != shading.hi)
    return Answer();
  ASBUILT_ASSIGN_OR_RETURN(auto png, ReadOverviewTile(snapshot, scan.id, Code(shading.kind),
                                                      static_cast<std::uint8_t>(zoom), x, y));
  return Answer(png ? std::move(*png) : std::vector<std::uint8_t>());
}

Result<std::optional<Shading>> StoredOverviewShading(const TileStore& store, const ScanInfo& scan,
                                                     ImageKind kind) {
  ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store.Snapshot());
  ASBUILT_ASSIGN_OR_RETURN(const auto head, CurrentHead(snapshot, scan, kind));
  if (!head) return std::optional<Shading>();
  Shading shading;
  shading.kind = kind;
  shading.lo = head->lo;
  shading.hi = head->hi;
  return std::optional<Shading>(shading);
}

}  // namespace asbuilt
