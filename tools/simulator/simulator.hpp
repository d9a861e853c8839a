// The simulator driver: scans a scene from a list of stations into PTX text and the labels file.
//
// Owns: StationGrid (the beam directions of a station's angular grid, seed 000 §3.1–3.2:
// x = r cosθ sinφ, y = r sinθ sinφ, z = r cosφ in the scanner frame) and Simulate(), which
// streams scan after scan through a TBB pipeline: an in-order source of blocks of whole columns,
// a parallel stage that casts the block's beams (plus one halo column on each side for the depth
// edges), applies the beam model and formats its text, and an in-order writer. At most
// `max_blocks_in_flight` blocks exist at once, so memory does not grow with the scan. Random
// numbers come from one counter-based stream per (seed, station, column): the bytes do not
// depend on the number of threads or the block size.
// Thread-safety: Simulate() runs in the caller's TBB arena (its concurrency is the thread count)
// and must not be called concurrently on the same sinks.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "storage/status.hpp"
#include "tools/simulator/beam_model.hpp"
#include "tools/simulator/bvh.hpp"
#include "tools/simulator/byte_sink.hpp"
#include "tools/simulator/scene.hpp"

namespace asbuilt::sim {

class StationGrid {
 public:
  explicit StationGrid(const Station& station);

  // Unit beam direction of cell (column, row) in the scanner frame / in the world.
  Vec3 ScannerDirection(std::uint32_t column, std::uint32_t row) const {
    return {cos_azimuth_[column] * sin_zenith_[row], sin_azimuth_[column] * sin_zenith_[row],
            cos_zenith_[row]};
  }
  Vec3 WorldDirection(std::uint32_t column, std::uint32_t row) const {
    return rotation_ * ScannerDirection(column, row);
  }
  double Azimuth(std::uint32_t column) const;  // radians
  double Zenith(std::uint32_t row) const;      // radians
  // Angle between the beams of neighbouring columns in `row` / of neighbouring rows.
  double ColumnStep(std::uint32_t row) const { return azimuth_step_ * sin_zenith_[row]; }
  double RowStep() const { return zenith_step_; }

 private:
  Mat3 rotation_;
  double azimuth_start_, azimuth_step_, zenith_start_, zenith_step_;
  std::vector<double> cos_azimuth_, sin_azimuth_, cos_zenith_, sin_zenith_;
};

// The geometric truth of one beam: nearest surface with range limits applied (a surface closer
// than min_range blocks the beam and gives no return).
GeoSample CastBeam(const RayCaster& caster, const Station& station, const StationGrid& grid,
                   std::uint32_t column, std::uint32_t row);

struct SimulationOptions {
  std::uint64_t seed = 1;
  std::size_t block_cells = std::size_t{1} << 17;  // target cells per block (whole columns)
  std::size_t max_blocks_in_flight = 0;            // 0: 2 × arena concurrency + 1
  // Called by the writer stage after each block with the number of cells written.
  std::function<void(std::uint64_t cells)> on_progress;
};

struct StationStats {
  std::uint64_t cells = 0;
  BeamCounters counters;
  // Per object (by id): the cells labelled with it, mixed pixels included, outliers not.
  std::vector<std::uint64_t> object_cells;
};

// Simulates `stations` of `scene` (objects prepared) into `ptx` and, when not null, `labels`
// (file header included). Validates every station's scanner settings first (kBadInput naming
// the station). Returns per-station statistics.
Result<std::vector<StationStats>> Simulate(const Scene& scene, const std::vector<Station>& stations,
                                           const SimulationOptions& options, ByteSink& ptx,
                                           ByteSink* labels);

}  // namespace asbuilt::sim
