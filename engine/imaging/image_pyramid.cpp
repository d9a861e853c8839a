#include "engine/imaging/image_pyramid.hpp"

#include <filesystem>
#include <limits>
#include <vector>

#include "engine/imaging/image_render.hpp"
#include "engine/imaging/png_writer.hpp"
#include "index/projection.hpp"

namespace asbuilt {
namespace {

constexpr std::uint32_t kTile = web_map::kTileSize;

// One zoom level's band of 256 rows (one row of tiles), grey + alpha.
struct Level {
  int zoom = 0;
  std::uint32_t width = 0;  // pixels
  std::vector<std::uint8_t> band;
  std::uint32_t filled = 0;    // rows in the band
  std::uint32_t tile_row = 0;  // y of the band's tiles
};

class Pyramid {
 public:
  Pyramid(std::string directory, int max_zoom) : directory_(std::move(directory)) {
    for (int z = 0; z <= max_zoom; ++z) {
      Level level;
      level.zoom = z;
      level.width = static_cast<std::uint32_t>(web_map::LevelSize(z));
      level.band.resize(std::size_t{level.width} * 2 * kTile);
      levels_.push_back(std::move(level));
    }
  }

  // The next row of the deepest zoom.
  Status Add(std::span<const std::uint8_t> row) { return Feed(levels_.size() - 1, row); }

  std::uint64_t tiles_written() const { return tiles_written_; }

 private:
  Status Feed(std::size_t index, std::span<const std::uint8_t> row) {
    Level& level = levels_[index];
    const std::size_t row_bytes = std::size_t{level.width} * 2;
    std::copy(row.begin(), row.end(), level.band.begin() + std::size_t{level.filled} * row_bytes);
    ++level.filled;
    if (index > 0 && level.filled % 2 == 0) {
      // The 2 × 2 mean of the grey of the pixels with a return (alpha 255 if any has one).
      const std::uint8_t* a = &level.band[std::size_t{level.filled - 2} * row_bytes];
      const std::uint8_t* b = a + row_bytes;
      std::vector<std::uint8_t> half(row_bytes / 2);
      for (std::size_t x = 0; x < level.width / 2; ++x) {
        unsigned sum = 0, count = 0;
        for (const std::uint8_t* p : {a + 4 * x, a + 4 * x + 2, b + 4 * x, b + 4 * x + 2}) {
          if (p[1] == 0) continue;
          sum += p[0];
          ++count;
        }
        half[2 * x] = count ? static_cast<std::uint8_t>((sum + count / 2) / count) : 0;
        half[2 * x + 1] = count ? 255 : 0;
      }
      ASBUILT_RETURN_IF_ERROR(Feed(index - 1, half));
    }
    if (level.filled == kTile) {
      ASBUILT_RETURN_IF_ERROR(Flush(level));
      level.filled = 0;
      ++level.tile_row;
    }
    return Status::Ok();
  }

  Status Flush(const Level& level) {
    const std::size_t row_bytes = std::size_t{level.width} * 2;
    for (std::uint32_t tx = 0; tx < level.width / kTile; ++tx) {
      bool any = false;
      for (std::uint32_t y = 0; y < kTile && !any; ++y) {
        const std::uint8_t* p = &level.band[y * row_bytes + std::size_t{tx} * kTile * 2];
        for (std::uint32_t x = 0; x < kTile && !any; ++x)
          any = p[2 * x + 1] != 0;
      }
      if (!any) continue;
      const std::filesystem::path folder =
          std::filesystem::path(directory_) / std::to_string(level.zoom) / std::to_string(tx);
      std::error_code error;
      std::filesystem::create_directories(folder, error);
      if (error) return Status::IoError(folder.string() + ": cannot create: " + error.message());
      const std::string path = (folder / (std::to_string(level.tile_row) + ".png")).string();
      ASBUILT_ASSIGN_OR_RETURN(auto png,
                               PngWriter::Create(path, kTile, kTile, PngColour::kGreyAlpha, 6));
      for (std::uint32_t y = 0; y < kTile; ++y)
        ASBUILT_RETURN_IF_ERROR(png->WriteRow(std::span<const std::uint8_t>(
            &level.band[y * row_bytes + std::size_t{tx} * kTile * 2], kTile * 2)));
      ASBUILT_RETURN_IF_ERROR(png->Finish());
      ++tiles_written_;
    }
    return Status::Ok();
  }

  std::string directory_;
  std::vector<Level> levels_;
  std::uint64_t tiles_written_ = 0;
};

}  // namespace

Result<PyramidSummary> WriteImagePyramid(const TileStore& store, const ScanInfo& scan,
                                         const PyramidOptions& options,
                                         ProgressReporter* progress) {
  ASBUILT_ASSIGN_OR_RETURN(const ScanLattice lattice, ScanLattice::FromScan(scan));
  PyramidSummary summary;
  summary.max_zoom = options.max_zoom < 0 ? web_map::NativeZoom(lattice) : options.max_zoom;
  if (summary.max_zoom > web_map::kMaxZoom)
    return Status::InvalidArgument("--max-zoom must be 0..16");
  // The deepest zoom's pixels as grid columns and rows (separable: x ↔ azimuth, y ↔ zenith).
  const std::uint64_t n = web_map::LevelSize(summary.max_zoom);
  std::vector<double> columns(n), rows(n);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::uint64_t i = 0; i < n; ++i) {
    const double centre = static_cast<double>(i) + 0.5;
    const Angles a = web_map::AnglesAt(summary.max_zoom, {centre, centre});
    const CellPos cell = lattice.CellAt(a);
    columns[i] = lattice.Contains({cell.column, 0}) ? cell.column : nan;
    rows[i] = cell.row >= -0.5 && cell.row < lattice.rows() - 0.5 ? cell.row : nan;
  }
  CellWindowOptions window_options;
  window_options.channels = {CellChannel::kLogIntensity};
  window_options.budget_bytes = options.memory_bytes;
  window_options.threads = options.threads;
  window_options.surface_guard = options.sampling == Sampling::kBilinear;
  ASBUILT_ASSIGN_OR_RETURN(auto window, CellWindow::Open(store, scan, window_options));
  ASBUILT_ASSIGN_OR_RETURN(summary.shading, ComputeShading(store, scan, ImageKind::kReflectance,
                                                           options.percentiles, options.threads));
  std::error_code error;
  std::filesystem::create_directories(options.directory, error);
  if (error) return Status::IoError(options.directory + ": cannot create: " + error.message());
  Pyramid pyramid(options.directory, summary.max_zoom);
  if (progress) progress->SetTotal(n);
  ASBUILT_RETURN_IF_ERROR(RenderSeparable(
      *window, 0, summary.shading, options.sampling, SeparableImage{columns, rows, true},
      options.threads,
      [&](std::uint32_t, std::span<const std::uint8_t> row) { return pyramid.Add(row); },
      progress));
  summary.tiles_written = pyramid.tiles_written();
  summary.peak_window_bytes = window->peak_bytes();
  return summary;
}

}  // namespace asbuilt
