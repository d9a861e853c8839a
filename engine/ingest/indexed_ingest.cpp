#include "engine/ingest/indexed_ingest.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>

#include "engine/ingest/cell_band.hpp"
#include "engine/ingest/spill_file.hpp"
#include "index/tile_grid.hpp"

namespace asbuilt {
namespace {

constexpr std::uint64_t kCellBytes = 32;   // CellBand's memory per cell
constexpr std::uint32_t kMaxGroups = 256;  // spill files open at once
constexpr std::uint32_t kRowSampling = 8;  // as LatticeBuilder samples PTX columns

double WrapAngle(double a) {
  while (a > std::numbers::pi)
    a -= 2 * std::numbers::pi;
  while (a <= -std::numbers::pi)
    a += 2 * std::numbers::pi;
  return a;
}

// The nominal angles of a lattice from points arriving in any order: per column the azimuth of
// its lowest sampled row's point, and the sums of a zenith-over-row line (every 8th row).
class GridAngles {
 public:
  GridAngles(std::uint32_t columns, bool enabled) {
    if (enabled) first_.assign(columns, {kNone, 0});
  }
  void Add(std::uint32_t column, std::uint32_t row, const std::int64_t* q) {
    if (first_.empty() || row % kRowSampling != 0) return;
    const auto x = static_cast<double>(q[0]), y = static_cast<double>(q[1]),
               z = static_cast<double>(q[2]);
    const double r = std::sqrt(x * x + y * y + z * z);
    if (r == 0) return;
    Sample& first = first_[column];
    if (row < first.row) first = {row, std::atan2(y, x)};
    const double zenith = std::acos(std::clamp(z / r, -1.0, 1.0));
    const double rr = row;
    n_ += 1;
    sum_row_ += rr;
    sum_zenith_ += zenith;
    sum_row2_ += rr * rr;
    sum_row_zenith_ += rr * zenith;
  }
  void Finish(ScanInfo& scan) const {
    double first_column = -1, last_column = -1, first_azimuth = 0, last_azimuth = 0, sweep = 0;
    for (std::size_t c = 0; c < first_.size(); ++c) {
      if (first_[c].row == kNone) continue;
      const double azimuth = first_[c].azimuth;
      if (first_column < 0) {
        first_column = last_column = static_cast<double>(c);
        first_azimuth = last_azimuth = azimuth;
      } else {
        sweep += WrapAngle(azimuth - last_azimuth);
        last_column = static_cast<double>(c);
        last_azimuth = azimuth;
      }
    }
    if (last_column > first_column) {
      scan.azimuth_step = sweep / (last_column - first_column);
      scan.azimuth_start = WrapAngle(first_azimuth - first_column * scan.azimuth_step);
      const double turn = std::abs(scan.azimuth_step) * scan.columns;
      scan.azimuth_wraps =
          std::abs(turn - 2 * std::numbers::pi) <= 1.5 * std::abs(scan.azimuth_step);
    }
    const double denominator = n_ * sum_row2_ - sum_row_ * sum_row_;
    if (n_ >= 2 && denominator > 0) {
      scan.zenith_step = (n_ * sum_row_zenith_ - sum_row_ * sum_zenith_) / denominator;
      scan.zenith_start = (sum_zenith_ - scan.zenith_step * sum_row_) / n_;
    }
  }

 private:
  static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  struct Sample {
    std::uint32_t row;
    double azimuth;
  };
  std::vector<Sample> first_;
  double n_ = 0, sum_row_ = 0, sum_zenith_ = 0, sum_row2_ = 0, sum_row_zenith_ = 0;
};

enum class Placement { kWhole, kColumnBands, kRowBands, kSpill };

const char* PlacementName(Placement p) {
  switch (p) {
    case Placement::kWhole:
      return "whole grid";
    case Placement::kColumnBands:
      return "column bands";
    case Placement::kRowBands:
      return "row bands";
    case Placement::kSpill:
      return "spilled";
  }
  return "";
}

Status Interrupted(const IndexedIngestSettings& settings) {
  return Status::Cancelled(settings.name +
                           ": interrupted; rerun the same command to resume (the unfinished "
                           "scan starts over)");
}

}  // namespace

Result<IndexedIngestResult> IngestIndexed(PointReader& reader,
                                          const IndexedIngestSettings& settings,
                                          const CloudFrame& frame, ScanInfo scan, BandSink& sink,
                                          ProgressReporter* reporter,
                                          const std::atomic<bool>* cancel) {
  IndexedIngestResult result;
  const CloudHeader& header = reader.header();
  const std::uint32_t width = header.width, height = header.height, tile = settings.tile_size;
  if (auto grid = TileGrid::Create(width, height, tile, false); !grid.ok())
    return Status::BadInput(settings.name + ": a structured scan of " + std::to_string(width) +
                            " x " + std::to_string(height) + " cells: " + grid.status().message());
  scan.columns = width;
  scan.rows = height;
  scan.structured = true;
  const std::uint64_t budget = settings.memory_bytes / 4;
  const std::uint64_t column_band_bytes = std::uint64_t{tile} * height * kCellBytes;
  const std::uint64_t row_band_bytes = std::uint64_t{tile} * width * kCellBytes;
  const bool whole = std::uint64_t{width} * height * kCellBytes <= budget;
  PassOptions pass;
  pass.threads = settings.threads;
  pass.chunk_bytes = std::clamp<std::uint64_t>(settings.memory_bytes / 64, 256u << 10, 8u << 20);
  pass.cancel = cancel;
  ByteProgress bytes{reporter};

  // ---- pass 1, when needed: the order of the cells, the float intensity's maximum
  Placement placement = Placement::kWhole;
  float scale = 1.0f;
  const bool need_scale = header.has_intensity && header.intensity_is_float;
  const std::uint64_t passes = whole && !need_scale ? 1 : 2;
  if (reporter) reporter->SetTotal(passes * reader.data_bytes());
  if (passes == 2) {
    const bool indices_only = !need_scale && reader.SetIndicesOnly(true);
    bool by_columns = true, by_rows = true;
    std::uint32_t column_band = 0, row_band = 0;
    float intensity_max = 0;
    ASBUILT_RETURN_IF_ERROR(ForEachBatch(reader, pass, nullptr, [&](PointBatch& b) -> Status {
      for (std::size_t i = 0; i < b.size(); ++i) {
        if (!b.valid[i]) continue;
        const std::uint32_t c = b.grid_column[i] / tile, r = b.grid_row[i] / tile;
        by_columns = by_columns && c >= column_band;
        by_rows = by_rows && r >= row_band;
        column_band = std::max(column_band, c);
        row_band = std::max(row_band, r);
        if (need_scale) intensity_max = std::max(intensity_max, b.intensity[i]);
      }
      bytes.To(b.end_offset, 0);
      return Status::Ok();
    }));
    if (indices_only) reader.SetIndicesOnly(false);
    if (cancel && cancel->load()) return Interrupted(settings);
    ASBUILT_RETURN_IF_ERROR(reader.Rewind());
    if (need_scale && intensity_max > 1.0f)
      scale = intensity_max <= 255.0f     ? 1.0f / 255.0f
              : intensity_max <= 65535.0f ? 1.0f / 65535.0f
                                          : 1.0f;
    if (!whole) {
      if (by_columns && column_band_bytes <= budget)
        placement = Placement::kColumnBands;
      else if (by_rows && row_band_bytes <= budget)
        placement = Placement::kRowBands;
      else
        placement = Placement::kSpill;
    }
  }
  if (placement == Placement::kSpill && column_band_bytes > budget)
    return Status::InvalidArgument(settings.name + ": a band of " + std::to_string(tile) +
                                   " columns x " + std::to_string(height) +
                                   " rows needs more than a quarter of --memory; raise it or use "
                                   "a smaller --tile");
  result.placement = PlacementName(placement);

  // ---- the open cells
  const std::uint32_t bands = (width + tile - 1) / tile;
  std::uint32_t group_columns = width;
  std::optional<SpillDir> spill_dir;
  std::vector<std::unique_ptr<SpillFile>> spills;
  if (placement == Placement::kSpill) {
    const auto bands_per_group =
        static_cast<std::uint32_t>(std::min<std::uint64_t>(bands, budget / column_band_bytes));
    const std::uint32_t groups = (bands + bands_per_group - 1) / bands_per_group;
    if (groups > kMaxGroups)
      return Status::InvalidArgument(settings.name + ": a grid of " + std::to_string(width) +
                                     " x " + std::to_string(height) +
                                     " cells in this order needs more spill files than allowed; "
                                     "raise --memory");
    group_columns = bands_per_group * tile;
    spill_dir.emplace(settings.spill_dir);
    ASBUILT_RETURN_IF_ERROR(spill_dir->Create());
    const std::size_t buffer =
        std::clamp<std::uint64_t>(settings.memory_bytes / 8 / groups, 64u << 10, 1u << 20);
    for (std::uint32_t g = 0; g < groups; ++g) {
      spills.push_back(std::make_unique<SpillFile>());
      ASBUILT_RETURN_IF_ERROR(
          spills.back()->Open(spill_dir->path() + "/group-" + std::to_string(g) + ".bin", buffer));
    }
  }
  auto band_at = [&](std::uint32_t first) -> std::unique_ptr<CellBand> {
    switch (placement) {
      case Placement::kWhole:
        return std::make_unique<CellBand>(0, width, 0, height, scan.has_colour);
      case Placement::kColumnBands:
        return std::make_unique<CellBand>(first, std::min(tile, width - first), 0, height,
                                          scan.has_colour);
      case Placement::kRowBands:
        return std::make_unique<CellBand>(0, width, first, std::min(tile, height - first),
                                          scan.has_colour);
      case Placement::kSpill:
        return std::make_unique<CellBand>(first, std::min(group_columns, width - first), 0, height,
                                          scan.has_colour);
    }
    return nullptr;
  };

  ScanStats stats;
  std::uint64_t collisions = 0, clamped = 0;
  GridAngles angles(width, std::uint64_t{width} * 16 <= budget / 4);
  const std::uint32_t extent = placement == Placement::kRowBands ? height : width;
  // Emits columns [c0, c1) of `band` (all its rows); the last call publishes the scan.
  auto emit = [&](const CellBand& band, std::uint32_t c0, std::uint32_t c1, bool last) -> Status {
    if (cancel && cancel->load()) return Interrupted(settings);
    std::vector<PointTile> tiles;
    ASBUILT_RETURN_IF_ERROR(
        band.Emit(c0, c1, scan.id, tile, settings.quantum, scan.pose, stats, tiles)
            .WithContext(settings.name));
    if (last) {
      stats.collisions = collisions;
      stats.no_return = std::uint64_t{width} * height - stats.points;
      scan.stats = stats;
      angles.Finish(scan);
    }
    return sink.Submit(std::move(tiles), last ? &scan : nullptr);
  };
  // Bands of a streaming placement are emitted as the points move past them.
  std::uint32_t open_first = 0;
  std::unique_ptr<CellBand> band;
  if (placement != Placement::kSpill) band = band_at(0);
  auto emit_open = [&](bool last) -> Status {
    if (placement == Placement::kRowBands) return emit(*band, 0, width, last);
    const std::uint32_t end = band->first_column() + band->width();
    for (std::uint32_t c0 = band->first_column(); c0 < end; c0 += tile) {
      const std::uint32_t c1 = std::min(end, c0 + tile);
      ASBUILT_RETURN_IF_ERROR(emit(*band, c0, c1, last && c1 == end));
    }
    return Status::Ok();
  };

  // ---- pass 2: every point into its cell (or its group's spill file)
  auto parallel = [&](PointBatch& b) {
    return QuantiseBatch(b, frame, settings.quantum, settings.name);
  };
  const std::uint8_t no_colour[3] = {0, 0, 0};
  auto serial = [&](PointBatch& b) -> Status {
    for (std::size_t i = 0; i < b.size(); ++i) {
      if (!b.valid[i]) continue;
      ++result.input_points;
      const std::uint32_t column = b.grid_column[i], row = b.grid_row[i];
      const std::uint16_t intensity = StoredIntensity(b.intensity[i], scale, clamped);
      const std::uint8_t* rgb = scan.has_colour ? &b.rgb[3 * i] : no_colour;
      angles.Add(column, row, &b.q[3 * i]);
      if (placement == Placement::kSpill) {
        ASBUILT_RETURN_IF_ERROR(
            spills[column / group_columns]->Append(column, row, &b.q[3 * i], intensity, rgb));
        continue;
      }
      if (placement != Placement::kWhole) {
        const std::uint32_t at = placement == Placement::kRowBands ? row : column;
        if (at < open_first)
          return Status::BadInput(settings.name +
                                  ": the cells came in another order than in the "
                                  "first pass (did the file change while it "
                                  "was read?)");
        while (at >= open_first + tile) {
          ASBUILT_RETURN_IF_ERROR(emit_open(false));
          open_first += tile;
          band = band_at(open_first);
        }
      }
      collisions += band->Offer(column, row, &b.q[3 * i], intensity, rgb);
    }
    bytes.To((passes - 1) * reader.data_bytes() + b.end_offset, b.size());
    return Status::Ok();
  };
  bytes.Start((passes - 1) * reader.data_bytes());
  ASBUILT_RETURN_IF_ERROR(ForEachBatch(reader, pass, parallel, serial));
  if (cancel && cancel->load()) return Interrupted(settings);

  // ---- what is still open, to the end of the grid
  if (placement == Placement::kWhole) {
    ASBUILT_RETURN_IF_ERROR(emit_open(true));
  } else if (placement != Placement::kSpill) {
    while (true) {
      const bool last = open_first + tile >= extent;
      ASBUILT_RETURN_IF_ERROR(emit_open(last));
      if (last) break;
      open_first += tile;
      band = band_at(open_first);
    }
  } else {
    for (std::size_t g = 0; g < spills.size(); ++g) {
      band = band_at(static_cast<std::uint32_t>(g) * group_columns);
      ASBUILT_RETURN_IF_ERROR(spills[g]->ForEach([&](const std::uint8_t* r) {
        std::uint32_t column, row;
        std::int64_t q[3];
        std::uint16_t intensity;
        SpillFile::Decode(r, column, row, q, intensity);
        collisions += band->Offer(column, row, q, intensity, r + 34);
      }));
      spills[g].reset();
      ASBUILT_RETURN_IF_ERROR(emit_open(g + 1 == spills.size()));
    }
  }
  result.scan = scan;
  result.clamped_intensity = clamped;
  return result;
}

}  // namespace asbuilt
