// VerifyArchive: reads and decodes every tile of an archive and checks it belongs where it is.
//
// Owns: the checks behind `asbuilt verify`: meta decodes; each tile key decodes; its scan and
// layer exist; its row/column lie inside the scan's tile grid; its blob passes the checksum and
// decodes as its layer's kind; the key, width and height inside the tile match where it is stored.
// Each bad tile is reported by its key. The feature model's records (storage/model_store.hpp)
// and the scans' pose history (storage/pose_history.hpp) must decode and be what their keys
// name; their problems are meta problems. Thread-safety: reads
// one snapshot; safe beside a writer.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/run/progress.hpp"
#include "storage/tile_key.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

struct TileProblem {
  TileKey key;
  std::string problem;
  std::string where;  // "scan 0 layer 'normals' tile (1, 2)": the key with the layer's name
};

struct VerifyReport {
  std::uint64_t tiles_checked = 0;
  std::uint64_t points_checked = 0;
  std::vector<std::string> meta_problems;
  std::vector<TileProblem> tile_problems;
  bool ok() const { return meta_problems.empty() && tile_problems.empty(); }
};

// Fails only when the archive cannot be read at all; damage goes into the report.
Result<VerifyReport> VerifyArchive(const TileStore& store, ProgressReporter* progress = nullptr);

}  // namespace asbuilt
