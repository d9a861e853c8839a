// The archive's `meta` database: format version, settings, scans and the layer catalogue.
//
// Owns: the meta keys ("format_version", "settings", "scan/<id>", "layer/<id>", "next_scan_id"),
// the C++ forms of ScanInfo / LayerInfo / ArchiveSettings (schema in storage/schema/tiles.capnp)
// and their encoding. OpenArchive refuses an archive whose format is newer than this build.
// Thread-safety: free functions over a snapshot or a batch; value types.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "storage/layer_tile.hpp"
#include "storage/status.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

// 1: one point per cell (binned collisions were dropped). 2: a cell may hold several points
// (storage/point_tile.hpp); a version-1 archive opened writable is marked 2 (its tiles are valid
// version-2 tiles), so an older asbuilt refuses it once it may hold stacked points.
inline constexpr std::uint32_t kFormatVersion = 2;

struct ArchiveSettings {
  std::uint32_t format_version = kFormatVersion;
  double quantum = 1e-4;  // metres per coordinate step
  std::string created_by;
};

// Records of a source that were not stored, and why ("no coordinates", "at the scanner", ...).
struct InvalidCount {
  std::string reason;
  std::uint64_t count = 0;
  friend bool operator==(const InvalidCount&, const InvalidCount&) = default;
};

// What ingest kept of a scan. The counts reconcile: records = points + Σ invalid (when records is
// known, i.e. not 0 for a non-empty scan of format 1); points = cells with a return + stacked.
struct ScanStats {
  std::uint64_t points = 0;     // stored, every one (export returns exactly these)
  std::uint64_t stacked = 0;    // of those, stored behind a nearer point of the same cell
  std::uint64_t no_return = 0;  // cells of the grid without a point
  std::uint64_t records = 0;    // records the source held for this scan
  std::vector<InvalidCount> invalid;
  std::uint64_t dropped_collisions = 0;  // format-1 archives only: binned points not stored
  bool has_bbox = false;
  std::array<double, 6> bbox_scanner{};  // xmin ymin zmin xmax ymax zmax
  std::array<double, 6> bbox_world{};
  float intensity_min = 0, intensity_max = 0;
};

// An image a scan file carries alongside the points (E57 images2D): what it is, and, when
// `stored`, its bytes (the JPEG or PNG file as the source holds it, never decoded) under the
// scan's image keys (storage/image_blob.hpp; its index is its position in ScanInfo::images).
struct SourceImage {
  std::string name, representation, encoding;
  std::uint64_t width = 0, height = 0, bytes = 0;
  std::string guid, associated_scan_guid;
  std::vector<double> pose;  // rotation w x y z, translation x y z; empty: none given
  std::vector<std::pair<std::string, double>> parameters;  // focalLength, pixelWidth, ...
  bool stored = false;
  friend bool operator==(const SourceImage&, const SourceImage&) = default;
};

// A per-point attribute the source carried, kept as one channel of the scan's `attributes` value
// layer (storage/README.md), in the order of ScanInfo::attributes.
struct ScanAttribute {
  std::string name;  // the channel's
  ChannelType type = ChannelType::kUint8;
  std::uint8_t components = 1;
  std::string source;  // where it came from in the file ("LAS gps_time", "PLY property 'quality'")
  friend bool operator==(const ScanAttribute&, const ScanAttribute&) = default;
};

// The pinhole model of a camera's organized cloud (storage/schema/tiles.capnp PinholeCamera):
// cell (c, r) sees the camera's ray (u, v, 1), v = (r − cy)/fy, u = (c − cx − skew·v)/fx, which is
// (1, −u, −v) in the scan's scanner frame (x the optical axis, z up its picture).
struct PinholeCamera {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double rms = 0;  // the fit's RMS reprojection error, pixels
  double skew = 0;
  friend bool operator==(const PinholeCamera&, const PinholeCamera&) = default;
};

struct ScanInfo {
  std::uint32_t id = 0;
  std::string name, source;
  std::uint32_t columns = 0, rows = 0, tile_size = 0;
  bool azimuth_wraps = false, structured = true, has_colour = false;
  std::array<double, 16> pose{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};  // world ← scanner
  double azimuth_start = 0, azimuth_step = 0, zenith_start = 0, zenith_step = 0;  // radians
  ScanStats stats;
  std::string source_name;  // the scan's own name inside its file (E57), if any
  std::vector<SourceImage> images;
  std::vector<ScanAttribute> attributes;  // empty: no `attributes` layer
  // A camera's organized cloud: its lattice is this camera's pixels (the angles above are then
  // those at the principal point, per cell, for the spacing their users need).
  std::optional<PinholeCamera> camera;
};

enum class LayerKind : std::uint8_t { kPoints = 0, kMesh = 1, kValues = 2 };

struct LayerInfo {
  std::uint16_t id = 0;
  std::string name;
  LayerKind kind = LayerKind::kPoints;
};

// Layer ids of the built-in layers; others are allocated from kFirstCustomLayer up.
inline constexpr std::uint16_t kPointsLayer = 0;
// The per-point attributes ingest keeps (ScanInfo::attributes; a values layer named "attributes").
inline constexpr std::uint16_t kAttributesLayer = 1;
inline constexpr std::string_view kAttributesLayerName = "attributes";
inline constexpr std::uint16_t kFirstCustomLayer = 16;
std::string_view LayerKindName(LayerKind kind);

// Opens an archive: kNotFound when missing and !create; kUnsupported naming both versions when
// the archive is newer than kFormatVersion; kCorruption when its settings do not decode. A new
// archive gets `settings_for_new` and the `points` layer.
Result<std::unique_ptr<TileStore>> OpenArchive(const std::string& directory,
                                               const StoreOptions& options,
                                               const ArchiveSettings& settings_for_new = {});

Result<ArchiveSettings> ReadSettings(const ReadSnapshot& snapshot);
Result<std::vector<ScanInfo>> ReadScans(const ReadSnapshot& snapshot);
// The same from a snapshot of its own, closed before returning: use this where the caller goes on
// to work that opens snapshots (a thread must not hold one while another may need a map resize).
Result<std::vector<ScanInfo>> ReadScans(const TileStore& store);
Result<std::optional<ScanInfo>> ReadScan(const ReadSnapshot& snapshot, std::uint32_t id);
Result<std::vector<LayerInfo>> ReadLayers(const ReadSnapshot& snapshot);

void PutSettings(WriteBatch& batch, const ArchiveSettings& settings);
void PutScan(WriteBatch& batch, const ScanInfo& scan);
void DeleteScanRecord(WriteBatch& batch, std::uint32_t id);
void PutLayer(WriteBatch& batch, const LayerInfo& layer);

// The scan id the next new scan gets: the stored counter ("next_scan_id", big-endian u32, so ids
// of deleted scans are never reused), at least one past every scan present.
Result<std::uint32_t> ReadNextScanId(const ReadSnapshot& snapshot);
void PutNextScanId(WriteBatch& batch, std::uint32_t next);

// "scan/" + big-endian id: the meta key of a scan.
std::string ScanMetaKey(std::uint32_t id);

// Finds a scan by decimal id, by name, or by its own name inside its file (an E57 scan's) when
// one scan has it; kNotFound lists what exists.
Result<ScanInfo> FindScan(const std::vector<ScanInfo>& scans, const std::string& id_or_name);

}  // namespace asbuilt
