// ArchiveSummary: what `asbuilt info` reports about an archive.
//
// Owns: gathering settings, scans (from meta) and per-(scan, layer) tile counts, stored bytes and
// raw bytes (from the blob headers, without decompressing) in one consistent snapshot.
// Thread-safety: SummarizeArchive only reads; safe alongside a writer (it sees one snapshot).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "storage/archive_meta.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

struct LayerUsage {
  std::uint32_t scan = 0;
  std::uint16_t layer = 0;
  std::string name;  // from the catalogue, or "layer <id>" when it has no entry
  std::uint64_t tiles = 0, bytes = 0, raw_bytes = 0;
};

struct ArchiveSummary {
  std::uint64_t snapshot = 0;  // the LMDB transaction it was read from
  ArchiveSettings settings;
  std::vector<ScanInfo> scans;
  std::vector<LayerInfo> layers;
  std::vector<LayerUsage> usage;  // sorted by (scan, layer)
  std::uint64_t points = 0;       // sum over scans
  std::uint64_t tile_bytes = 0, tile_raw_bytes = 0;
  std::uint64_t disk_bytes = 0;  // data file, allocated
  std::uint64_t point_layer_bytes = 0;
  // The feature model (storage/model_store.hpp) at its head: its version (0: no edit yet) and
  // its features by type name ("pipe" → 18).
  std::uint64_t model_version = 0;
  std::map<std::string, std::uint64_t> model_features;

  double bytes_per_point() const {
    return points ? static_cast<double>(point_layer_bytes) / points : 0.0;
  }
  double compression_ratio() const {
    return tile_bytes ? static_cast<double>(tile_raw_bytes) / tile_bytes : 0.0;
  }
};

Result<ArchiveSummary> SummarizeArchive(const TileStore& store);

}  // namespace asbuilt
