// The synthetic scan of the imaging tests: a full turn of 200 × 100 cells, tile 32, each cell's
// range and intensity known (and, with the normals layer, its normal and confidence), written
// to an archive by Fixture::Build. Shared by image_render_test and cell_window_cache_test.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "index/projection.hpp"
#include "index/tile_grid.hpp"
#include "storage/archive_meta.hpp"
#include "storage/layer_tile.hpp"
#include "storage/point_tile.hpp"
#include "storage/tile_key.hpp"
#include "storage/tile_store.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt::synthetic_scan {

using testing::TempDir;

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180;
constexpr std::uint32_t kColumns = 200, kRows = 100, kTile = 32;

// The synthetic scan: a full turn of 1.8° columns, zenith 0.75°..149.25° in 1.5° rows; cell
// (c, r) at range 4 + r/50 m along its nominal direction, intensity q = 200 + 300·c, no return
// where (c + 2r) % 13 == 0.
inline bool Returns(std::uint32_t c, std::uint32_t r) {
  return (c + 2 * r) % 13 != 0;
}
inline std::uint16_t IntensityOf(std::uint32_t c) {
  return static_cast<std::uint16_t>(200 + 300 * c);
}
inline double RangeOf(std::uint32_t r) {
  return 4 + r / 50.0;
}

inline ScanInfo SyntheticScan() {
  ScanInfo scan;
  scan.id = 3;
  scan.name = "synthetic";
  scan.columns = kColumns;
  scan.rows = kRows;
  scan.tile_size = kTile;
  scan.azimuth_wraps = true;
  scan.azimuth_start = 0.9 * kDeg;
  scan.azimuth_step = 1.8 * kDeg;
  scan.zenith_start = 0.75 * kDeg;
  scan.zenith_step = 1.5 * kDeg;
  scan.pose = {0, -1, 0, 10, 1, 0, 0, 20, 0, 0, 1, 1.5, 0, 0, 0, 1};  // 90° about z, moved
  return scan;
}

struct Fixture {
  TempDir dir;
  std::string archive = dir.Sub("a");
  ScanInfo scan = SyntheticScan();

  // Writes the scan (and, with `normals`, a `normals` layer whose normal is the cell's direction
  // turned to face the scanner and whose confidence is r/100).
  void Build(bool normals = false) {
    auto store = std::move(OpenArchive(archive, {.create = true}).value());
    const TileGrid grid =
        TileGrid::Create(scan.columns, scan.rows, kTile, scan.azimuth_wraps).value();
    WriteBatch batch;
    const ScanLattice lattice = ScanLattice::FromScan(scan).value();
    if (normals) PutLayer(batch, {kFirstCustomLayer, "normals", LayerKind::kValues});
    float intensity_min = 1, intensity_max = 0;
    for (std::uint16_t tr = 0; tr < grid.tile_rows(); ++tr) {
      for (std::uint16_t tc = 0; tc < grid.tile_cols(); ++tc) {
        PointTile tile;
        tile.header = {{scan.id, kPointsLayer, tr, tc},
                       static_cast<std::uint16_t>(grid.TileWidth({tr, tc})),
                       static_cast<std::uint16_t>(grid.TileHeight({tr, tc}))};
        tile.quantum = 1e-4;
        LayerTile layer;
        layer.header = tile.header;
        layer.header.key.layer = kFirstCustomLayer;
        std::vector<float> n, k;
        for (std::uint32_t i = 0; i < std::uint32_t{tile.header.width} * tile.header.height; ++i) {
          const CellCoord cell = grid.CellAt({tr, tc}, i);
          if (!Returns(cell.column, cell.row)) continue;
          const Vec3 d = UnitDirection(lattice.AnglesAt({double(cell.column), double(cell.row)}));
          const double range = RangeOf(cell.row);
          tile.cells.push_back(i);
          tile.x.push_back(static_cast<std::int32_t>(std::lround(range * d[0] / 1e-4)));
          tile.y.push_back(static_cast<std::int32_t>(std::lround(range * d[1] / 1e-4)));
          tile.z.push_back(static_cast<std::int32_t>(std::lround(range * d[2] / 1e-4)));
          tile.intensity.push_back(IntensityOf(cell.column));
          tile.flags.push_back(0);
          intensity_min = std::min(intensity_min, IntensityOf(cell.column) / 65535.0f);
          intensity_max = std::max(intensity_max, IntensityOf(cell.column) / 65535.0f);
          for (int j = 0; j < 3; ++j)
            n.push_back(static_cast<float>(-d[static_cast<std::size_t>(j)]));
          k.push_back(static_cast<float>(cell.row) / 100.0f);
          ++scan.stats.points;
        }
        if (tile.cells.empty()) continue;
        batch.Put(Db::kTiles, EncodeTileKey(tile.header.key), EncodePointTile(tile).value());
        if (normals) {
          layer.count = static_cast<std::uint32_t>(tile.cells.size());
          layer.channels.push_back({"normal", 3, std::move(n)});
          layer.channels.push_back({"confidence", 1, std::move(k)});
          batch.Put(Db::kTiles, EncodeTileKey(layer.header.key), EncodeLayerTile(layer).value());
        }
      }
    }
    scan.stats.no_return = std::uint64_t{scan.columns} * scan.rows - scan.stats.points;
    scan.stats.intensity_min = intensity_min;
    scan.stats.intensity_max = intensity_max;
    scan.stats.has_bbox = true;
    scan.stats.bbox_scanner = {-6, -6, -6, 6, 6, 6};
    PutScan(batch, scan);
    ASSERT_TRUE(store->Apply(batch).ok());
  }

  std::unique_ptr<TileStore> Open() const {
    return std::move(OpenArchive(archive, {.read_only = true}).value());
  }
};

}  // namespace asbuilt::synthetic_scan
