#include "engine/imaging/image_pyramid.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>

#include "engine/imaging/image_render.hpp"
#include "engine/imaging/png_writer.hpp"
#include "engine/imaging/shading_choice.hpp"
#include "index/projection.hpp"

namespace asbuilt {
namespace {

constexpr std::uint32_t kTile = web_map::kTileSize;
constexpr double kTurn = 2 * std::numbers::pi;

// The deepest zoom's tile rectangle of the lattice's extent: its azimuth edges (a turn when it
// wraps) and zenith edges, a cell's half beyond the outer centres.
PyramidLevel DeepestLevel(const ScanLattice& lattice, int zoom) {
  const std::uint64_t n = web_map::LevelSize(zoom), tiles = n / kTile;
  PyramidLevel level;
  level.zoom = zoom;
  const double span = lattice.columns() * std::abs(lattice.azimuth_step());
  if (lattice.wraps() || span >= kTurn) {
    level.x0 = 0;
    level.columns = static_cast<std::uint32_t>(tiles);
  } else {
    // x falls as azimuth rises: the extent starts at the x of its largest azimuth.
    const double first = lattice.AnglesAt({-0.5, 0}).azimuth;
    const double high = lattice.azimuth_step() > 0 ? first + span : first;
    const double x = web_map::PixelAt(zoom, {high, std::numbers::pi / 2}).x;
    const double end = x + span / kTurn * static_cast<double>(n);
    const auto x0 = static_cast<std::uint64_t>(std::floor(x / kTile));
    const auto x1 = static_cast<std::uint64_t>(std::ceil(end / kTile));
    level.x0 = static_cast<std::uint32_t>(x0 % tiles);
    level.columns = static_cast<std::uint32_t>(std::min<std::uint64_t>(x1 - x0, tiles));
    if (level.columns == tiles) level.x0 = 0;
  }
  const double top = lattice.AnglesAt({0, -0.5}).zenith;
  const double bottom = lattice.AnglesAt({0, lattice.rows() - 0.5}).zenith;
  const double y_top = web_map::PixelAt(zoom, {0, std::min(top, bottom)}).y;
  const double y_bottom = web_map::PixelAt(zoom, {0, std::max(top, bottom)}).y;
  const auto clamp = [&](double y) { return std::clamp(y, 0.0, static_cast<double>(n)) / kTile; };
  level.y0 = static_cast<std::uint32_t>(std::floor(clamp(y_top)));
  level.rows = static_cast<std::uint32_t>(std::ceil(clamp(y_bottom))) - level.y0;
  return level;
}

// The tiles of zoom z − 1 that hold the halves of `finer`'s.
PyramidLevel Coarser(const PyramidLevel& finer) {
  const std::uint32_t tiles = 1u << (finer.zoom - 1);
  PyramidLevel level;
  level.zoom = finer.zoom - 1;
  level.x0 = finer.x0 / 2;
  level.columns = std::min((finer.x0 + finer.columns + 1) / 2 - level.x0, tiles);
  if (level.columns == tiles) level.x0 = 0;
  level.y0 = finer.y0 / 2;
  level.rows = (finer.y0 + finer.rows + 1) / 2 - level.y0;
  return level;
}

std::uint64_t BandBytes(const PyramidLevel& level) {
  return std::uint64_t{level.columns} * kTile * kTile * 2;
}

// One zoom level's band of 256 rows (one row of its tiles), grey + alpha, over its rectangle.
struct Band {
  PyramidLevel level;
  std::uint32_t width = 0;  // pixels: the rectangle's columns of tiles
  std::vector<std::uint8_t> pixels;
  std::uint32_t tile_row = 0;  // y of the band's tiles
  bool written = false;        // a row has gone into the band since it was last flushed
};

class Pyramid {
 public:
  Pyramid(std::string directory, const PyramidPlan& plan) : directory_(std::move(directory)) {
    for (const PyramidLevel& level : plan.levels) {
      Band band;
      band.level = level;
      band.width = level.columns * kTile;
      band.pixels.assign(std::size_t{band.width} * 2 * kTile, 0);
      band.tile_row = level.y0;
      bands_.push_back(std::move(band));
    }
  }

  // The next row of the deepest zoom (y: its row in the whole level).
  Status Add(std::uint64_t y, std::span<const std::uint8_t> row) {
    return Feed(bands_.size() - 1, y, 0, row);
  }

  // What is left in each band, deepest first.
  Status Finish() {
    for (std::size_t i = bands_.size(); i-- > 0;)
      if (bands_[i].written) ASBUILT_RETURN_IF_ERROR(Flush(bands_[i]));
    return Status::Ok();
  }

  std::uint64_t tiles_written() const { return tiles_written_; }

 private:
  // Row y of zoom `index`, its pixels from `offset` (in its band) on. A band round the whole
  // sphere takes a row that crosses its seam (x = 0) in two parts: offsets are modulo its width.
  Status Feed(std::size_t index, std::uint64_t y, std::uint32_t offset,
              std::span<const std::uint8_t> row) {
    Band& band = bands_[index];
    while (y >= std::uint64_t{band.tile_row + 1} * kTile) {
      if (band.written) ASBUILT_RETURN_IF_ERROR(Flush(band));
      std::fill(band.pixels.begin(), band.pixels.end(), 0);
      band.written = false;
      ++band.tile_row;
    }
    const std::size_t row_bytes = std::size_t{band.width} * 2;
    const std::size_t in_band = static_cast<std::size_t>(y - std::uint64_t{band.tile_row} * kTile);
    std::uint8_t* line = &band.pixels[in_band * row_bytes];
    const std::size_t pixels = row.size() / 2;
    // The row in at most two runs: to the band's end, and on from its start past the seam.
    const std::size_t first_run = std::min<std::size_t>(pixels, band.width - offset);
    const std::size_t runs[2][2] = {{offset, first_run}, {0, pixels - first_run}};
    std::copy_n(row.begin(), 2 * first_run, line + 2 * std::size_t{offset});
    std::copy_n(row.begin() + 2 * first_run, 2 * runs[1][1], line);
    band.written = true;
    if (index == 0 || y % 2 == 0) return Status::Ok();
    // Rows y − 1 and y are complete: the 2 × 2 mean of the grey of the pixels with a return
    // (alpha 255 if any has one) is row y / 2 of the zoom above. Offsets and the band's width
    // are even: pairs of pixels never straddle the seam.
    std::vector<std::uint8_t> half(pixels);
    std::uint8_t* out = half.data();
    for (const auto& [from, count_pixels] : runs) {
      const std::uint8_t* below = line + 2 * from;
      const std::uint8_t* above = below - row_bytes;
      for (std::size_t x = 0; x < count_pixels / 2; ++x, out += 2) {
        unsigned sum = 0, count = 0;
        for (const std::uint8_t* p :
             {above + 4 * x, above + 4 * x + 2, below + 4 * x, below + 4 * x + 2}) {
          if (p[1] == 0) continue;
          sum += p[0];
          ++count;
        }
        out[0] = count ? static_cast<std::uint8_t>((sum + count / 2) / count) : 0;
        out[1] = count ? 255 : 0;
      }
    }
    // The row's first pixel, in its zoom's x, halves to the coarser zoom's.
    const std::uint64_t n = web_map::LevelSize(band.level.zoom);
    const std::uint64_t x = (std::uint64_t{band.level.x0} * kTile + offset) % n / 2;
    const Band& up = bands_[index - 1];
    const std::uint64_t up_n = n / 2;
    const auto up_offset =
        static_cast<std::uint32_t>((x + up_n - std::uint64_t{up.level.x0} * kTile % up_n) % up_n);
    return Feed(index - 1, y / 2, up_offset, half);
  }

  Status Flush(const Band& band) {
    const std::size_t row_bytes = std::size_t{band.width} * 2;
    const std::uint32_t tiles = 1u << band.level.zoom;
    for (std::uint32_t t = 0; t < band.level.columns; ++t) {
      bool any = false;
      for (std::uint32_t y = 0; y < kTile && !any; ++y) {
        const std::uint8_t* p = &band.pixels[y * row_bytes + std::size_t{t} * kTile * 2];
        for (std::uint32_t x = 0; x < kTile && !any; ++x)
          any = p[2 * x + 1] != 0;
      }
      if (!any) continue;
      const std::uint32_t tx = (band.level.x0 + t) % tiles;
      const std::filesystem::path folder =
          std::filesystem::path(directory_) / std::to_string(band.level.zoom) / std::to_string(tx);
      std::error_code error;
      std::filesystem::create_directories(folder, error);
      if (error) return Status::IoError(folder.string() + ": cannot create: " + error.message());
      const std::string path = (folder / (std::to_string(band.tile_row) + ".png")).string();
      ASBUILT_ASSIGN_OR_RETURN(auto png,
                               PngWriter::Create(path, kTile, kTile, PngColour::kGreyAlpha, 6));
      for (std::uint32_t y = 0; y < kTile; ++y)
        ASBUILT_RETURN_IF_ERROR(png->WriteRow(std::span<const std::uint8_t>(
            &band.pixels[y * row_bytes + std::size_t{t} * kTile * 2], kTile * 2)));
      ASBUILT_RETURN_IF_ERROR(png->Finish());
      ++tiles_written_;
    }
    return Status::Ok();
  }

  std::string directory_;
  std::vector<Band> bands_;
  std::uint64_t tiles_written_ = 0;
};

std::vector<PyramidLevel> LevelsTo(const ScanLattice& lattice, int zoom) {
  std::vector<PyramidLevel> levels(static_cast<std::size_t>(zoom) + 1);
  levels.back() = DeepestLevel(lattice, zoom);
  for (int z = zoom; z > 0; --z)
    levels[static_cast<std::size_t>(z - 1)] = Coarser(levels[static_cast<std::size_t>(z)]);
  return levels;
}

std::uint64_t BandsBytes(const std::vector<PyramidLevel>& levels) {
  std::uint64_t bytes = 0;
  for (const PyramidLevel& level : levels)
    bytes += BandBytes(level);
  // The deepest zoom's cell coordinates, a column and a row per pixel.
  return bytes + 8 * (std::uint64_t{levels.back().columns} + levels.back().rows) * kTile;
}

}  // namespace

std::uint64_t PyramidPlan::tiles() const {
  std::uint64_t tiles = 0;
  for (const PyramidLevel& level : levels)
    tiles += level.tiles();
  return tiles;
}

Result<PyramidPlan> PlanImagePyramid(const ScanInfo& scan, const PyramidOptions& options) {
  ASBUILT_ASSIGN_OR_RETURN(const ScanLattice lattice, ScanLattice::FromScan(scan));
  if (lattice.camera())
    return Status::Unsupported("scan " + scan.name +
                               " is a camera's picture, which has no web map (its rows are not "
                               "of one zenith): its 'image' is the picture");
  if (options.max_zoom > web_map::kMaxZoom)
    return Status::InvalidArgument("--max-zoom must be 0..16");
  PyramidPlan plan;
  plan.max_zoom = options.max_zoom < 0 ? web_map::NativeZoom(lattice) : options.max_zoom;
  plan.levels = LevelsTo(lattice, plan.max_zoom);
  plan.band_bytes = BandsBytes(plan.levels);
  if (plan.band_bytes > options.memory_bytes / 2) {
    int fits = plan.max_zoom - 1;
    while (fits >= 0 && BandsBytes(LevelsTo(lattice, fits)) > options.memory_bytes / 2)
      --fits;
    return Status::InvalidArgument(
        "zoom " + std::to_string(plan.max_zoom) + " over scan " + scan.name + " needs " +
        std::to_string(plan.band_bytes >> 20) + " MiB of tile bands, more than half of --memory" +
        (fits >= 0 ? "; --max-zoom " + std::to_string(fits) + " fits" : std::string()));
  }
  return plan;
}

void PyramidCells(const ScanLattice& lattice, int zoom, std::uint64_t x0,
                  std::vector<double>& columns, std::uint64_t y0, std::vector<double>& rows) {
  const std::uint64_t n = web_map::LevelSize(zoom);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < columns.size(); ++i) {
    const double x = static_cast<double>((x0 + i) % n) + 0.5;
    const CellPos cell = lattice.CellAt(web_map::AnglesAt(zoom, {x, 0.5}));
    columns[i] = lattice.Contains({cell.column, 0}) ? cell.column : nan;
  }
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const double y = static_cast<double>(y0 + i) + 0.5;
    const CellPos cell = lattice.CellAt(web_map::AnglesAt(zoom, {0.5, y}));
    rows[i] = cell.row >= -0.5 && cell.row < lattice.rows() - 0.5 ? cell.row : nan;
  }
}

Result<PyramidSummary> WriteImagePyramid(const TileStore& store, const ScanInfo& scan,
                                         const PyramidOptions& options, const PyramidPlan& plan,
                                         ProgressReporter* progress) {
  ASBUILT_ASSIGN_OR_RETURN(const ScanLattice lattice, ScanLattice::FromScan(scan));
  PyramidSummary summary;
  summary.max_zoom = plan.max_zoom;
  // The deepest zoom's pixels over its rectangle as grid columns and rows (separable: x ↔
  // azimuth, y ↔ zenith).
  const PyramidLevel& deepest = plan.levels.back();
  std::vector<double> columns(std::size_t{deepest.columns} * kTile),
      rows(std::size_t{deepest.rows} * kTile);
  PyramidCells(lattice, plan.max_zoom, std::uint64_t{deepest.x0} * kTile, columns,
               std::uint64_t{deepest.y0} * kTile, rows);
  CellWindowOptions window_options;
  window_options.channels = {CellChannel::kLogIntensity};
  window_options.budget_bytes = options.memory_bytes - plan.band_bytes;
  window_options.threads = options.threads;
  window_options.surface_guard = options.sampling == Sampling::kBilinear;
  ASBUILT_ASSIGN_OR_RETURN(auto window, CellWindow::Open(store, scan, window_options));
  ASBUILT_ASSIGN_OR_RETURN(
      summary.shading, ChooseShading(store, scan, ImageKind::kReflectance, std::nullopt,
                                     options.percentiles, options.threads, options.stretch_tiles));
  std::error_code error;
  std::filesystem::create_directories(options.directory, error);
  if (error) return Status::IoError(options.directory + ": cannot create: " + error.message());
  Pyramid pyramid(options.directory, plan);
  if (progress) progress->SetTotal(rows.size());
  const std::uint64_t first_row = std::uint64_t{deepest.y0} * kTile;
  ASBUILT_RETURN_IF_ERROR(RenderSeparable(
      *window, 0, summary.shading, options.sampling, SeparableImage{columns, rows, true},
      options.threads,
      [&](std::uint32_t y, std::span<const std::uint8_t> row) {
        return pyramid.Add(first_row + y, row);
      },
      progress));
  ASBUILT_RETURN_IF_ERROR(pyramid.Finish());
  summary.tiles_written = pyramid.tiles_written();
  summary.peak_window_bytes = window->peak_bytes();
  return summary;
}

}  // namespace asbuilt
