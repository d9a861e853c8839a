#include "engine/imaging/stored_overview.hpp"

#include <cinttypes>
#include <cstdio>
#include <sstream>

#include "engine/imaging/image_pyramid.hpp"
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
  for (int zoom = 0; zoom <= summary.max_zoom; ++zoom) {
    const PyramidLevel& level = plan.levels[static_cast<std::size_t>(zoom)];
    const std::uint64_t width = web_map::LevelSize(zoom) / web_map::kTileSize;
    for (std::uint32_t i = 0; i < level.columns; ++i) {
      for (std::uint32_t j = 0; j < level.rows; ++j) {
        PyramidTileRequest request;
        request.zoom = zoom;
        request.x = static_cast<std::uint32_t>((std::uint64_t{level.x0} + i) % width);
        request.y = level.y0 + j;
        request.memory_bytes = options.memory_bytes;
        request.threads = options.threads;
        request.stored_overview = false;
        ASBUILT_ASSIGN_OR_RETURN(const auto png,
                                 RenderPyramidTile(store, scan, summary.shading, request));
        if (!png) continue;
        PutOverviewTile(batch, scan.id, Code(kind), static_cast<std::uint8_t>(zoom), request.x,
                        request.y, *png);
        ++summary.tiles;
        summary.bytes += png->size();
      }
    }
  }
  PutOverviewHead(batch, scan.id, Code(kind), EncodeHead(head));
  // The old overview goes first (its head sorts first), so no reader pairs a new head with an
  // old tile; the new one goes in whole, head and tiles in one transaction.
  ASBUILT_RETURN_IF_ERROR(DeleteOverview(store, scan.id, Code(kind)));
  ASBUILT_RETURN_IF_ERROR(store.Apply(batch).status());
  return summary;
}

Result<std::optional<std::vector<std::uint8_t>>> StoredOverviewTile(const TileStore& store,
                                                                    const ScanInfo& scan,
                                                                    const Shading& shading,
                                                                    int zoom, std::uint32_t x,
                                                                    std::uint32_t y) {
  using Answer = std::optional<std::vector<std::uint8_t>>;
  if (zoom < 0 || zoom > web_map::kMaxZoom) return Answer();
  ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store.Snapshot());
  ASBUILT_ASSIGN_OR_RETURN(const auto head_bytes,
                           ReadOverviewHead(snapshot, scan.id, Code(shading.kind)));
  if (!head_bytes) return Answer();
  const std::optional<Head> head = DecodeHead(*head_bytes);
  if (!head || head->kind != ImageKindName(shading.kind) || zoom > head->max_zoom ||
      head->lo != shading.lo || head->hi != shading.hi)
    return Answer();
  auto stamp = CurrentStamp(snapshot, scan, shading.kind);
  if (!stamp.ok() || *stamp != head->stamp) return Answer();
  ASBUILT_ASSIGN_OR_RETURN(auto png, ReadOverviewTile(snapshot, scan.id, Code(shading.kind),
                                                      static_cast<std::uint8_t>(zoom), x, y));
  return Answer(png ? std::move(*png) : std::vector<std::uint8_t>());
}

}  // namespace asbuilt
