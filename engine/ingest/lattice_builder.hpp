// LatticeBuilder: turns a structured scan (points arriving column by column, one per grid cell,
// as PTX lays them out) into finished PointTiles, one band of T columns at a time.
//
// Owns: the open band buffer (T columns × rows cells), quantisation to the archive's quantum
// relative to a per-tile origin, the scan statistics (points, no-return cells, bounding boxes in
// the scanner and world frames, intensity range) and the nominal angular grid estimated from the
// data. Memory: one band, about 30 bytes × T × rows. Grid row r = input row r (PTX: row 0 is the
// first point of each column), grid column c = input column c.
// Thread-safety: one thread at a time (the ingest pipeline's serial assemble stage).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "engine/ingest/ptx_format.hpp"
#include "storage/archive_meta.hpp"
#include "storage/point_tile.hpp"

namespace asbuilt {

// Running estimate of the nominal angles (azimuth per column, zenith per row). Its fields are
// saved in the ingest ledger so a resumed ingest ends with the same estimate.
struct AngleEstimate {
  double first_column = -1, last_column = -1, first_azimuth = 0, last_azimuth = 0, sweep = 0;
  double n = 0, sum_row = 0, sum_zenith = 0, sum_row2 = 0, sum_row_zenith = 0;
};

class LatticeBuilder {
 public:
  // REQUIRES: scan.columns, rows, tile_size valid (TileGrid::Create succeeds); quantum > 0.
  // `next_column` and `stats`/`angles` restore a resumed scan (0 and empty for a new one).
  LatticeBuilder(const ScanInfo& scan, double quantum, std::uint32_t next_column,
                 const ScanStats& stats, const AngleEstimate& angles);

  // Number of input lines that completes the open band.
  std::uint64_t LinesToBandEnd() const;
  // Adds `points` (column-major, continuing where the previous call stopped; never past the
  // open band). When the band completes its tiles are appended to `finished`. kBadInput when a
  // coordinate is too far from its tile's first point to fit the quantum in 32 bits.
  Status Add(const PtxPoints& points, std::vector<PointTile>& finished);

  bool complete() const { return next_column_ >= scan_.columns; }
  std::uint32_t next_column() const { return next_column_; }
  const ScanStats& stats() const { return stats_; }
  const AngleEstimate& angles() const { return angles_; }
  // The scan record to publish: stats, estimated angles and whether azimuth wraps.
  ScanInfo FinishedScan() const;

 private:
  void StartBand();
  Status FlushBand(std::vector<PointTile>& finished);

  ScanInfo scan_;
  double quantum_;
  std::uint32_t next_column_;  // first column of the open band
  std::uint32_t band_width_ = 0;
  std::uint64_t filled_ = 0;  // cells of the open band received
  ScanStats stats_;
  AngleEstimate angles_;
  // Open band, cell (column-in-band, row) at index column * rows + row.
  std::vector<std::int64_t> qx_, qy_, qz_;
  std::vector<std::uint16_t> intensity_;
  std::vector<std::uint8_t> rgb_, returned_;
};

}  // namespace asbuilt
