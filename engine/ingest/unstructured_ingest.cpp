#include "engine/ingest/unstructured_ingest.hpp"

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>

#include "engine/ingest/cell_band.hpp"
#include "index/angular_grid.hpp"
#include "index/tile_grid.hpp"
#include "storage/point_tile.hpp"

namespace asbuilt {
namespace {

constexpr std::uint64_t kCellBytes = 32;   // CellBand's memory per cell
constexpr std::size_t kSpillRecord = 37;   // column, row (u32), q (3 × i64), intensity, rgb
constexpr std::uint32_t kMaxGroups = 256;  // spill files open at once
constexpr std::uint32_t kNoCell = std::numeric_limits<std::uint32_t>::max();
// Beyond this a coordinate is garbage, and its quantised value would not fit 64 bits.
constexpr double kMaxCoordinate = 1e9;

std::vector<std::uint8_t> BigEndian32(std::uint32_t value) {
  return {static_cast<std::uint8_t>(value >> 24), static_cast<std::uint8_t>(value >> 16),
          static_cast<std::uint8_t>(value >> 8), static_cast<std::uint8_t>(value)};
}

// world ← scanner, and its inverse applied to input points.
struct Frame {
  std::array<double, 16> pose{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  // Scanner-frame coordinate s = Rᵀ (p − t).
  void ToScanner(const double* p, double* s) const {
    const double d[3] = {p[0] - pose[3], p[1] - pose[7], p[2] - pose[11]};
    for (int i = 0; i < 3; ++i)
      s[i] = pose[i] * d[0] + pose[4 + i] * d[1] + pose[8 + i] * d[2];
  }
};

// Quantises the valid points of a batch into b.q; with `directions`, also computes each point's
// direction from its quantised coordinate (cells[i] = 0 when it has one, kNoCell otherwise).
Status Quantise(PointBatch& b, const Frame& frame, double quantum, bool directions,
                const std::string& name) {
  const std::size_t n = b.size();
  b.q.assign(3 * n, 0);
  b.cells.assign(n, kNoCell);
  if (directions) b.directions.assign(2 * n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!b.valid[i]) continue;
    double s[3];
    frame.ToScanner(&b.xyz[3 * i], s);
    for (int k = 0; k < 3; ++k) {
      if (!(std::abs(s[k]) < kMaxCoordinate))
        return Status::BadInput(name + ": a coordinate beyond 1e9 m in the data before byte " +
                                std::to_string(b.end_offset));
      b.q[3 * i + k] = std::llround(s[k] / quantum);
    }
    if (!directions) continue;
    const Direction d = DirectionOf(static_cast<double>(b.q[3 * i]) * quantum,
                                    static_cast<double>(b.q[3 * i + 1]) * quantum,
                                    static_cast<double>(b.q[3 * i + 2]) * quantum);
    if (!(d.range > 0)) continue;
    b.directions[2 * i] = d.azimuth;
    b.directions[2 * i + 1] = d.zenith;
    b.cells[i] = 0;
  }
  return Status::Ok();
}

// Encodes and submits the tiles of one band, with the ledger record; the last band publishes.
class BandSink {
 public:
  BandSink(const CloudIngestSettings& settings, SourceProgress& progress, std::uint32_t scan_id,
           bool reserve_scan_id, TileWriter& writer, tbb::task_arena& arena)
      : settings_(settings),
        progress_(progress),
        scan_id_(scan_id),
        reserve_(reserve_scan_id),
        writer_(writer),
        arena_(arena) {}

  Status Submit(std::vector<PointTile> tiles, const ScanInfo* published) {
    std::vector<std::vector<std::uint8_t>> blobs(tiles.size());
    std::vector<Status> statuses(tiles.size());
    PointCodecOptions options;
    options.zstd_level = settings_.zstd_level;
    arena_.execute([&] {
      tbb::parallel_for(std::size_t{0}, tiles.size(), [&](std::size_t i) {
        auto blob = EncodePointTile(tiles[i], options);
        if (blob.ok())
          blobs[i] = std::move(blob).value();
        else
          statuses[i] = blob.status();
      });
    });
    WriteBatch batch;
    for (std::size_t i = 0; i < tiles.size(); ++i) {
      ASBUILT_RETURN_IF_ERROR(statuses[i]);
      batch.Put(Db::kTiles, EncodeTileKey(tiles[i].header.key), std::move(blobs[i]));
    }
    if (std::exchange(reserve_, false))
      batch.Put(Db::kMeta, kNextScanIdKey, BigEndian32(scan_id_ + 1));
    SourceProgress ledger = progress_;
    ledger.scan_id = scan_id_;
    ledger.offset = 0;
    ledger.line = 0;
    if (published) {
      PutScan(batch, *published);
      ledger.done = true;
      ledger.in_scan = false;
      ledger.scans = {scan_id_};
      ledger.next_scan_index = 1;
    } else {
      ledger.done = false;
      ledger.in_scan = true;
      ledger.scans.clear();
      ledger.next_scan_index = 0;
    }
    batch.Put(Db::kLedger, LedgerKey(ledger.path), EncodeSourceProgress(ledger));
    ASBUILT_RETURN_IF_ERROR(writer_.Submit(std::move(batch)));
    progress_ = ledger;
    return Status::Ok();
  }

 private:
  const CloudIngestSettings& settings_;
  SourceProgress& progress_;
  std::uint32_t scan_id_;
  bool reserve_;
  TileWriter& writer_;
  tbb::task_arena& arena_;
};

std::uint16_t StoredIntensity(float value, float scale, std::uint64_t& clamped) {
  float v = value * scale;
  if (v < 0.0f || v > 1.0f) {
    ++clamped;
    v = v < 0.0f ? 0.0f : 1.0f;
  }
  return static_cast<std::uint16_t>(std::lround(v * 65535.0f));
}

// Progress in bytes of the file, across passes.
struct ByteProgress {
  ProgressReporter* reporter = nullptr;
  std::uint64_t last = 0;
  void Start(std::uint64_t at) { last = at; }
  void To(std::uint64_t offset, std::uint64_t points) {
    if (!reporter) return;
    reporter->Advance(offset > last ? offset - last : 0, points);
    last = std::max(last, offset);
  }
};

class SpillFile {
 public:
  ~SpillFile() {
    if (file_) std::fclose(file_);
  }
  Status Open(const std::string& path, std::size_t buffer_bytes) {
    path_ = path;
    file_ = std::fopen(path.c_str(), "w+b");
    if (!file_) return Status::IoError(path + ": cannot create: " + std::strerror(errno));
    buffer_.resize(buffer_bytes);
    std::setvbuf(file_, buffer_.data(), _IOFBF, buffer_.size());
    return Status::Ok();
  }
  Status Append(const std::uint8_t* record) {
    if (std::fwrite(record, kSpillRecord, 1, file_) != 1)
      return Status::IoError(path_ + ": write: " + std::strerror(errno));
    return Status::Ok();
  }
  // Calls `each` with every record, in the order written.
  template <typename Fn>
  Status ForEach(Fn&& each) {
    if (std::fflush(file_) != 0 || std::fseek(file_, 0, SEEK_SET) != 0)
      return Status::IoError(path_ + ": " + std::strerror(errno));
    std::vector<std::uint8_t> block(kSpillRecord * 65536);
    while (true) {
      const std::size_t got = std::fread(block.data(), kSpillRecord, 65536, file_);
      for (std::size_t i = 0; i < got; ++i)
        each(block.data() + i * kSpillRecord);
      if (got < 65536) break;
    }
    if (std::ferror(file_)) return Status::IoError(path_ + ": read: " + std::strerror(errno));
    return Status::Ok();
  }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
  std::vector<char> buffer_;
};

// Removes the spill directory (and whatever a killed earlier run left there) on both ends.
class SpillDir {
 public:
  explicit SpillDir(std::string path) : path_(std::move(path)) {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ~SpillDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  Status Create() {
    std::error_code ec;
    std::filesystem::create_directories(path_, ec);
    if (ec) return Status::IoError(path_ + ": " + ec.message());
    return Status::Ok();
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

Status Interrupted(const CloudIngestSettings& settings) {
  return Status::Cancelled(settings.name +
                           ": interrupted; rerun the same command to ingest this file again "
                           "from its start");
}

Result<CloudIngestResult> IngestBinned(PointReader& reader, const CloudIngestSettings& settings,
                                       const Frame& frame, ScanInfo scan, BandSink& sink,
                                       ProgressReporter* reporter,
                                       const std::atomic<bool>* cancel) {
  CloudIngestResult result;
  const CloudHeader& header = reader.header();
  PassOptions pass;
  pass.threads = settings.threads;
  pass.chunk_bytes = std::clamp<std::uint64_t>(settings.memory_bytes / 64, 256u << 10, 8u << 20);
  pass.cancel = cancel;
  ByteProgress bytes{reporter};

  // ---- pass 1: the directions' extent, the intensity range
  AngularExtent extent;
  float intensity_max = 0;
  auto parallel_extent = [&](PointBatch& b) -> Status {
    ASBUILT_RETURN_IF_ERROR(Quantise(b, frame, settings.quantum, true, settings.name));
    for (std::size_t i = 0; i < b.size(); ++i)
      if (b.cells[i] != kNoCell)
        b.cells[i] = AngularExtent::BinOf(b.directions[2 * i], b.directions[2 * i + 1]);
    return Status::Ok();
  };
  auto serial_extent = [&](PointBatch& b) -> Status {
    for (std::size_t i = 0; i < b.size(); ++i) {
      if (!b.valid[i]) continue;
      ++result.input_points;
      if (b.cells[i] == kNoCell) {
        ++result.dropped;
        continue;
      }
      extent.Add(b.cells[i], b.directions[2 * i], b.directions[2 * i + 1]);
      intensity_max = std::max(intensity_max, b.intensity[i]);
    }
    bytes.To(b.end_offset, 0);
    return Status::Ok();
  };
  ASBUILT_RETURN_IF_ERROR(ForEachBatch(reader, pass, parallel_extent, serial_extent));
  if (cancel && cancel->load()) return Interrupted(settings);
  if (extent.count() == 0)
    return Status::BadInput(settings.name + ": holds no points" +
                            (result.dropped ? " away from the origin" : ""));
  float scale = 1.0f;
  if (header.intensity_is_float && intensity_max > 1.0f)
    scale = intensity_max <= 255.0f     ? 1.0f / 255.0f
            : intensity_max <= 65535.0f ? 1.0f / 65535.0f
                                        : 1.0f;

  auto fitted = FitAngularGrid(extent, settings.resolution, settings.tile_size);
  if (!fitted.ok()) return fitted.status().WithContext(settings.name);
  const AngularGrid grid = *fitted;
  if (auto tiles = TileGrid::Create(grid.columns(), grid.rows(), settings.tile_size, grid.wraps());
      !tiles.ok())
    return tiles.status().WithContext(settings.name);
  const std::uint32_t columns = grid.columns(), rows = grid.rows(), tile = settings.tile_size;
  const std::uint64_t budget = settings.memory_bytes / 4;
  const std::uint64_t band_bytes = std::uint64_t{tile} * rows * kCellBytes;
  if (band_bytes > budget)
    return Status::InvalidArgument(settings.name + ": a band of " + std::to_string(tile) +
                                   " columns x " + std::to_string(rows) +
                                   " rows needs more than a quarter of --memory; raise it, use a "
                                   "smaller --tile or a coarser --resolution");
  const std::uint32_t bands = (columns + tile - 1) / tile;
  const auto bands_per_group =
      static_cast<std::uint32_t>(std::min<std::uint64_t>(bands, budget / band_bytes));
  const std::uint32_t groups = (bands + bands_per_group - 1) / bands_per_group;
  if (groups > kMaxGroups)
    return Status::InvalidArgument(settings.name + ": a grid of " + std::to_string(columns) +
                                   " x " + std::to_string(rows) +
                                   " cells needs more spill files than allowed; raise --memory or "
                                   "use a coarser --resolution");
  const std::uint32_t group_columns = bands_per_group * tile;

  // ---- pass 2: each point's cell, into the grid or into its group's spill file
  ASBUILT_RETURN_IF_ERROR(reader.Rewind());
  std::optional<SpillDir> spill_dir;
  std::vector<std::unique_ptr<SpillFile>> spills;
  if (groups > 1) {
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
  std::unique_ptr<CellBand> first_band;  // the whole grid, when it fits
  if (groups == 1) first_band = std::make_unique<CellBand>(0, columns, 0, rows, scan.has_colour);
  std::uint64_t collisions = 0, clamped = 0;
  const std::uint8_t no_colour[3] = {0, 0, 0};
  auto parallel_cells = [&](PointBatch& b) -> Status {
    ASBUILT_RETURN_IF_ERROR(Quantise(b, frame, settings.quantum, true, settings.name));
    for (std::size_t i = 0; i < b.size(); ++i) {
      if (b.cells[i] == kNoCell) continue;
      const auto cell = grid.CellOf(b.directions[2 * i], b.directions[2 * i + 1]);
      if (!cell)
        return Status::BadInput(settings.name +
                                ": a point outside the extent of the first pass (did the file "
                                "change while it was read?)");
      b.cells[i] = cell->row * columns + cell->column;
    }
    return Status::Ok();
  };
  auto serial_cells = [&](PointBatch& b) -> Status {
    std::uint8_t record[kSpillRecord];
    for (std::size_t i = 0; i < b.size(); ++i) {
      if (b.cells[i] == kNoCell) continue;
      const std::uint32_t column = b.cells[i] % columns, row = b.cells[i] / columns;
      const std::uint16_t intensity = StoredIntensity(b.intensity[i], scale, clamped);
      const std::uint8_t* rgb = scan.has_colour ? &b.rgb[3 * i] : no_colour;
      if (groups == 1) {
        collisions += first_band->Offer(column, row, &b.q[3 * i], intensity, rgb);
        continue;
      }
      std::memcpy(record, &column, 4);
      std::memcpy(record + 4, &row, 4);
      std::memcpy(record + 8, &b.q[3 * i], 24);
      std::memcpy(record + 32, &intensity, 2);
      std::memcpy(record + 34, rgb, 3);
      ASBUILT_RETURN_IF_ERROR(spills[column / group_columns]->Append(record));
    }
    bytes.To(reader.data_bytes() + b.end_offset, b.size());
    return Status::Ok();
  };
  bytes.Start(reader.data_bytes());
  ASBUILT_RETURN_IF_ERROR(ForEachBatch(reader, pass, parallel_cells, serial_cells));
  if (cancel && cancel->load()) return Interrupted(settings);

  // ---- emit, group by group, band by band
  ScanStats stats;
  for (std::uint32_t g = 0; g < groups; ++g) {
    const std::uint32_t c0 = g * group_columns, c1 = std::min(columns, c0 + group_columns);
    std::unique_ptr<CellBand> band = std::move(first_band);
    if (groups > 1) {
      band = std::make_unique<CellBand>(c0, c1 - c0, 0, rows, scan.has_colour);
      ASBUILT_RETURN_IF_ERROR(spills[g]->ForEach([&](const std::uint8_t* r) {
        std::uint32_t column, row;
        std::int64_t q[3];
        std::uint16_t intensity;
        std::memcpy(&column, r, 4);
        std::memcpy(&row, r + 4, 4);
        std::memcpy(q, r + 8, 24);
        std::memcpy(&intensity, r + 32, 2);
        collisions += band->Offer(column, row, q, intensity, r + 34);
      }));
      spills[g].reset();  // its file is no longer needed; the directory goes at the end
    }
    for (std::uint32_t b0 = c0; b0 < c1; b0 += tile) {
      if (cancel && cancel->load()) return Interrupted(settings);
      const std::uint32_t b1 = std::min(c1, b0 + tile);
      std::vector<PointTile> tiles;
      ASBUILT_RETURN_IF_ERROR(
          band->Emit(b0, b1, scan.id, tile, settings.quantum, scan.pose, stats, tiles)
              .WithContext(settings.name));
      const bool last = b1 == columns;
      if (last) {
        stats.collisions = collisions;
        stats.no_return = std::uint64_t{columns} * rows - stats.points;
        scan.stats = stats;
        scan.columns = columns;
        scan.rows = rows;
        scan.structured = false;
        scan.azimuth_wraps = grid.wraps();
        const Direction centre = grid.CentreOf({0, 0});
        scan.azimuth_start = centre.azimuth;
        scan.azimuth_step = grid.azimuth_step();
        scan.zenith_start = centre.zenith;
        scan.zenith_step = grid.zenith_step();
      }
      ASBUILT_RETURN_IF_ERROR(sink.Submit(std::move(tiles), last ? &scan : nullptr));
    }
  }
  result.scan = scan;
  result.points = stats.points;
  result.clamped_intensity = clamped;
  return result;
}

Result<CloudIngestResult> IngestOrganized(PointReader& reader, const CloudIngestSettings& settings,
                                          const Frame& frame, ScanInfo scan, BandSink& sink,
                                          ProgressReporter* reporter,
                                          const std::atomic<bool>* cancel) {
  CloudIngestResult result;
  const CloudHeader& header = reader.header();
  const std::uint32_t width = header.width, height = header.height, tile = settings.tile_size;
  scan.columns = width;
  scan.rows = height;
  scan.structured = true;
  if (auto grid = TileGrid::Create(width, height, tile, false); !grid.ok())
    return Status::BadInput(settings.name + ": " + grid.status().message());
  if (std::uint64_t{width} * height > (1ull << 31))
    return Status::BadInput(settings.name + ": organized cloud of " + std::to_string(width) +
                            " x " + std::to_string(height) + " points is too large");
  if (std::uint64_t{tile} * width * kCellBytes > settings.memory_bytes / 4)
    return Status::InvalidArgument(settings.name + ": a band of " + std::to_string(tile) +
                                   " rows x " + std::to_string(width) +
                                   " columns needs more than a quarter of --memory; raise it or "
                                   "use a smaller --tile");
  PassOptions pass;
  pass.threads = settings.threads;
  pass.chunk_bytes = std::clamp<std::uint64_t>(settings.memory_bytes / 64, 256u << 10, 8u << 20);
  pass.cancel = cancel;
  ByteProgress bytes{reporter};
  ScanStats stats;
  std::uint64_t clamped = 0;
  const std::uint8_t no_colour[3] = {0, 0, 0};
  auto band = std::make_unique<CellBand>(0, width, 0, std::min(tile, height), scan.has_colour);
  auto emit = [&](bool last) -> Status {
    std::vector<PointTile> tiles;
    ASBUILT_RETURN_IF_ERROR(
        band->Emit(0, width, scan.id, tile, settings.quantum, scan.pose, stats, tiles)
            .WithContext(settings.name));
    if (last) scan.stats = stats;
    ASBUILT_RETURN_IF_ERROR(sink.Submit(std::move(tiles), last ? &scan : nullptr));
    const std::uint32_t next = band->first_row() + band->height();
    if (!last)
      band = std::make_unique<CellBand>(0, width, next, std::min(tile, height - next),
                                        scan.has_colour);
    return Status::Ok();
  };
  auto parallel = [&](PointBatch& b) {
    return Quantise(b, frame, settings.quantum, false, settings.name);
  };
  auto serial = [&](PointBatch& b) -> Status {
    for (std::size_t i = 0; i < b.size(); ++i) {
      const std::uint64_t index = b.first_index + i;
      const auto row = static_cast<std::uint32_t>(index / width);
      const auto column = static_cast<std::uint32_t>(index % width);
      while (row >= band->first_row() + band->height())
        ASBUILT_RETURN_IF_ERROR(emit(false));
      if (!b.valid[i]) {
        ++stats.no_return;
        continue;
      }
      ++result.input_points;
      band->Set(column, row, &b.q[3 * i], StoredIntensity(b.intensity[i], 1.0f, clamped),
                scan.has_colour ? &b.rgb[3 * i] : no_colour);
    }
    bytes.To(b.end_offset, b.size());
    return Status::Ok();
  };
  ASBUILT_RETURN_IF_ERROR(ForEachBatch(reader, pass, parallel, serial));
  if (cancel && cancel->load()) return Interrupted(settings);
  ASBUILT_RETURN_IF_ERROR(emit(true));
  result.scan = scan;
  result.points = stats.points;
  result.clamped_intensity = clamped;
  return result;
}

}  // namespace

Result<CloudIngestResult> IngestPointCloud(PointReader& reader, const CloudIngestSettings& settings,
                                           SourceProgress& progress, std::uint32_t scan_id,
                                           bool reserve_scan_id, TileWriter& writer,
                                           ProgressReporter* reporter,
                                           const std::atomic<bool>* cancel) {
  Frame frame;
  if (settings.origin) {
    frame.pose[3] = (*settings.origin)[0];
    frame.pose[7] = (*settings.origin)[1];
    frame.pose[11] = (*settings.origin)[2];
  } else if (reader.header().viewpoint) {
    frame.pose = *reader.header().viewpoint;
  }
  ScanInfo scan;
  scan.id = scan_id;
  scan.name = settings.scan_name;
  scan.source = progress.path;
  scan.tile_size = settings.tile_size;
  scan.has_colour = reader.header().has_colour;
  scan.pose = frame.pose;
  tbb::task_arena arena(static_cast<int>(std::max(1u, settings.threads)));
  BandSink sink(settings, progress, scan_id, reserve_scan_id, writer, arena);
  auto result = reader.header().organized
                    ? IngestOrganized(reader, settings, frame, scan, sink, reporter, cancel)
                    : IngestBinned(reader, settings, frame, scan, sink, reporter, cancel);
  if (Status flushed = writer.Flush(); !flushed.ok()) return flushed;
  return result;
}

}  // namespace asbuilt
