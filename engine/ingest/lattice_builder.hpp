// LatticeBuilder: turns a structured scan (points arriving column by column, one per grid cell,
// as PTX lays them out) into finished PointTiles, one band of T columns at a time.
//
// Owns: the work split of the ingest pipeline. QuantizePoints (parallel stage) quantises a run
// of parsed points to the archive's quantum and computes its partial statistics; the builder
// (serial stage) copies runs into the open band, merges statistics and samples the nominal angles;
// BuildBandTiles (parallel stage) cuts a finished band into tiles relative to per-tile origins.
// Memory: one open band, about 30 bytes × T × rows, plus bands handed to the encode stage.
// Grid row r = input row r (PTX: row 0 is the first point of each column), column c = column c.
// Thread-safety: QuantizePoints and BuildBandTiles are reentrant; a LatticeBuilder is used by one
// thread at a time (the serial assemble stage).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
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

// A run of points quantised to the archive's quantum, with its partial statistics.
struct QuantizedPoints {
  std::vector<std::int64_t> q;  // x y z per point, in quanta (scanner frame)
  std::vector<std::uint16_t> intensity;
  std::vector<std::uint8_t> rgb;       // 3 per point
  std::vector<std::uint8_t> returned;  // 0 for a no-return cell
  ScanStats stats;                     // points, no_return, boxes, intensity range of the run
  std::uint64_t with_colour = 0, clamped_intensity = 0;
  std::size_t size() const { return returned.size(); }
};

// Quantises `points`; the world box uses `pose` (row-major world ← scanner).
void QuantizePoints(const PtxPoints& points, double quantum, const std::array<double, 16>& pose,
                    QuantizedPoints& out);

// A finished band of T columns, cell (column-in-band, row) at index column * rows + row.
struct Band {
  std::uint32_t first_column = 0, width = 0, rows = 0;
  std::vector<std::int64_t> q;  // 3 per cell
  std::vector<std::uint16_t> intensity;
  std::vector<std::uint8_t> rgb;  // 3 per cell when the scan has colour, else empty
  std::vector<std::uint8_t> returned;
};

// The tiles of `band` (one per tile row). kBadInput when points of one tile lie too far apart
// for 32-bit offsets at `quantum`.
Result<std::vector<PointTile>> BuildBandTiles(const Band& band, const ScanInfo& scan,
                                              double quantum);

class LatticeBuilder {
 public:
  // REQUIRES: scan.columns, rows, tile_size valid (TileGrid::Create succeeds); quantum > 0.
  // `next_column` and `stats`/`angles` restore a resumed scan (0 and empty for a new one).
  LatticeBuilder(const ScanInfo& scan, double quantum, std::uint32_t next_column,
                 const ScanStats& stats, const AngleEstimate& angles);

  // Number of input lines that completes the open band.
  std::uint64_t LinesToBandEnd() const;
  // Adds `points` (column-major, continuing where the previous call stopped; never past the
  // open band). When the band completes it is moved to `finished`.
  Status Add(const QuantizedPoints& points, std::unique_ptr<Band>& finished);

  bool complete() const { return next_column_ >= scan_.columns; }
  std::uint32_t next_column() const { return next_column_; }
  const ScanStats& stats() const { return stats_; }
  const AngleEstimate& angles() const { return angles_; }
  const ScanInfo& scan() const { return scan_; }
  // The scan record to publish: stats, estimated angles and whether azimuth wraps.
  ScanInfo FinishedScan() const;

 private:
  void StartBand();
  void SampleAngles(std::uint32_t column_in_band);

  ScanInfo scan_;
  double quantum_;
  std::uint32_t next_column_;  // first column of the open band
  std::uint64_t filled_ = 0;   // cells of the open band received
  ScanStats stats_;
  AngleEstimate angles_;
  std::unique_ptr<Band> band_;
};

}  // namespace asbuilt
