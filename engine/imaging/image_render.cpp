#include "engine/imaging/image_render.hpp"

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>
#include <oneapi/tbb/task_group.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "engine/imaging/image_overlay.hpp"
#include "engine/imaging/png_writer.hpp"
#include "engine/imaging/shading_choice.hpp"
#include "index/projection.hpp"

namespace asbuilt {
namespace {

// Output rows rendered together: enough to keep both cores busy, few enough that a band of an
// 8192-pixel-wide RGB image stays at 1.5 MiB.
constexpr std::uint32_t kBandRows = 64;

// The grid rows [lo, hi] that sampling image row coordinate `row` reads; none when it lies
// outside the grid.
std::optional<std::pair<std::int64_t, std::int64_t>> GridRowsFor(double row, Sampling sampling,
                                                                 std::uint32_t rows) {
  if (!std::isfinite(row)) return std::nullopt;
  std::int64_t lo, hi;
  if (sampling == Sampling::kNearest) {
    lo = hi = static_cast<std::int64_t>(std::floor(row + 0.5));
  } else {
    lo = static_cast<std::int64_t>(std::floor(row));
    hi = lo + 1;
  }
  lo = std::max<std::int64_t>(lo, 0);
  hi = std::min<std::int64_t>(hi, std::int64_t{rows} - 1);
  if (lo > hi) return std::nullopt;
  return std::make_pair(lo, hi);
}

}  // namespace

Result<ImageProjection> ParseImageProjection(std::string_view name) {
  if (name == "equirect") return ImageProjection::kEquirect;
  if (name == "mercator") return ImageProjection::kMercator;
  return Status::InvalidArgument("projection '" + std::string(name) +
                                 "' is not equirect or mercator");
}

Result<ImageSize> ParseImageSize(std::string_view text) {
  const auto x = text.find_first_of("xX");
  ImageSize size;
  bool ok = x != std::string_view::npos;
  if (ok) {
    const auto parse = [](std::string_view part, std::uint32_t& v) {
      const auto [end, error] = std::from_chars(part.data(), part.data() + part.size(), v);
      return error == std::errc() && end == part.data() + part.size();
    };
    ok = parse(text.substr(0, x), size.width) && parse(text.substr(x + 1), size.height);
  }
  if (!ok || size.width == 0 || size.height == 0 || size.width > 65536 || size.height > 65536)
    return Status::InvalidArgument("size '" + std::string(text) +
                                   "' is not WxH with 1 <= W, H <= 65536");
  return size;
}

Status RenderSeparable(CellWindow& window, std::size_t channel, const Shading& shading,
                       Sampling sampling, const SeparableImage& image, unsigned threads,
                       const RowSink& sink, ProgressReporter* progress) {
  const std::size_t width = image.columns.size();
  const std::uint32_t height = static_cast<std::uint32_t>(image.rows.size());
  const int colour = PixelBytes(shading.kind);
  const std::size_t pixel = static_cast<std::size_t>(colour + (image.alpha ? 1 : 0));
  const std::size_t row_bytes = width * pixel;
  const std::uint32_t tile = window.grid().tile_size();
  const std::uint32_t grid_rows = window.grid().rows();
  // Nearest sampling: the grid column of each image column (−1: none).
  const std::uint32_t tile_cols = window.grid().tile_cols();
  const std::size_t components =
      static_cast<std::size_t>(ChannelComponents(window.channels()[channel]));
  std::vector<std::int64_t> nearest(width, -1);
  for (std::size_t x = 0; x < width; ++x) {
    const double c = image.columns[x];
    if (!std::isfinite(c)) continue;
    std::int64_t column = static_cast<std::int64_t>(std::floor(c + 0.5));
    const std::int64_t n = window.grid().columns();
    if (window.grid().azimuth_wraps()) column = ((column % n) + n) % n;
    if (column >= 0 && column < n) nearest[x] = column;
  }
  oneapi::tbb::task_arena arena(threads ? static_cast<int>(threads)
                                        : oneapi::tbb::task_arena::automatic);
  // Two bands: while the workers render one, this thread hands the previous one to the sink
  // (PNG compression is serial), so rendering and writing overlap.
  struct Band {
    std::uint32_t y0 = 0, y1 = 0;
    std::vector<std::uint8_t> bytes;
  };
  Band bands[2];
  for (Band& b : bands)
    b.bytes.resize(row_bytes * kBandRows);
  const auto render = [&](Band& b) {
    oneapi::tbb::parallel_for(b.y0, b.y1, [&](std::uint32_t y) {
      std::uint8_t* out = b.bytes.data() + std::size_t{y - b.y0} * row_bytes;
      const double row = image.rows[y];
      if (sampling == Sampling::kNearest) {
        // The fast path: one grid row, each image column's cell looked up in a table.
        const auto rows = GridRowsFor(row, sampling, grid_rows);
        std::vector<const float*> row_pointers(tile_cols, nullptr);
        if (rows)
          for (std::uint32_t c = 0; c < tile_cols; ++c)
            row_pointers[c] = window.RowValues(static_cast<std::uint32_t>(rows->first), c, channel);
        for (std::size_t x = 0; x < width; ++x, out += pixel) {
          const float* v = nullptr;
          if (const std::int64_t cell = nearest[x]; cell >= 0)
            if (const float* base = row_pointers[static_cast<std::size_t>(cell) / tile])
              v = base + (static_cast<std::size_t>(cell) % tile) * components;
          const bool valid = v && !std::isnan(v[0]);
          shading.Shade(valid ? v : nullptr, out);
          if (image.alpha) out[colour] = valid ? 255 : 0;
        }
        return;
      }
      float values[3];
      for (std::size_t x = 0; x < width; ++x, out += pixel) {
        const bool valid =
            std::isfinite(row) && window.Sample({image.columns[x], row}, sampling, channel, values);
        shading.Shade(valid ? values : nullptr, out);
        if (image.alpha) out[colour] = valid ? 255 : 0;
      }
    });
  };
  const auto drain = [&](const Band& b) -> Status {
    for (std::uint32_t y = b.y0; y < b.y1; ++y)
      ASBUILT_RETURN_IF_ERROR(
          sink(y, std::span<const std::uint8_t>(b.bytes.data() + std::size_t{y - b.y0} * row_bytes,
                                                row_bytes)));
    if (progress) progress->Advance(b.y1 - b.y0, (b.y1 - b.y0) * width);
    return Status::Ok();
  };
  oneapi::tbb::task_group group;
  const Band* pending = nullptr;
  int next = 0;
  for (std::uint32_t y0 = 0; y0 < height;) {
    // Grow the band while its rows read at most two tile rows.
    std::int64_t lo_tile = -1, hi_tile = -1;
    std::uint32_t y1 = y0;
    while (y1 < height && y1 - y0 < kBandRows) {
      const auto rows = GridRowsFor(image.rows[y1], sampling, grid_rows);
      if (rows) {
        const std::int64_t lo = rows->first / tile, hi = rows->second / tile;
        const std::int64_t new_lo = lo_tile < 0 ? lo : std::min(lo_tile, lo);
        const std::int64_t new_hi = hi_tile < 0 ? hi : std::max(hi_tile, hi);
        if (y1 > y0 && new_hi - new_lo > 1) break;
        lo_tile = new_lo;
        hi_tile = new_hi;
      }
      ++y1;
    }
    // Nothing renders now: the previous band is done, so its tiles may go.
    if (lo_tile >= 0)
      ASBUILT_RETURN_IF_ERROR(window.KeepTileRows(static_cast<std::uint32_t>(lo_tile),
                                                  static_cast<std::uint32_t>(hi_tile)));
    Band& band = bands[next];
    next ^= 1;
    band.y0 = y0;
    band.y1 = y1;
    arena.execute([&] { group.run([&] { render(band); }); });
    const Status drained = pending ? drain(*pending) : Status::Ok();
    arena.execute([&] { group.wait(); });
    ASBUILT_RETURN_IF_ERROR(drained);
    pending = &band;
    y0 = y1;
  }
  if (pending) ASBUILT_RETURN_IF_ERROR(drain(*pending));
  return Status::Ok();
}

ImageSize DefaultImageSize(const ScanInfo& scan) {
  const double across = std::abs(scan.azimuth_step), down = std::abs(scan.zenith_step);
  if (!(across > 0) || !(down > 0) || !std::isfinite(across) || !std::isfinite(down))
    return {scan.columns, scan.rows};
  const double rows = std::round(static_cast<double>(scan.rows) * down / across);
  return {scan.columns, static_cast<std::uint32_t>(std::clamp(rows, 1.0, 65536.0))};
}

Result<ImageSummary> RenderImage(const TileStore& store, const ScanInfo& scan,
                                 const ImageOptions& options, ProgressReporter* progress) {
  ImageSummary summary;
  summary.size = options.size;
  if (summary.size.width == 0 || summary.size.height == 0) summary.size = DefaultImageSize(scan);
  ASBUILT_ASSIGN_OR_RETURN(const ScanLattice lattice, ScanLattice::FromScan(scan));
  if (options.kind == ImageKind::kColour && !scan.has_colour)
    return Status::Unsupported("scan " + std::to_string(scan.id) + " " + scan.name +
                               " has no colour; its kinds are reflectance and range (and "
                               "normals, confidence after 'asbuilt normals')");
  std::vector<double> columns(summary.size.width), rows(summary.size.height);
  std::function<PixelPos(Angles)> pixel_at;
  if (options.projection == ImageProjection::kEquirect) {
    ASBUILT_ASSIGN_OR_RETURN(
        const EquirectProjection projection,
        EquirectProjection::Create(lattice, summary.size.width, summary.size.height));
    for (std::size_t x = 0; x < columns.size(); ++x)
      columns[x] = projection.ColumnAt(static_cast<double>(x) + 0.5);
    for (std::size_t y = 0; y < rows.size(); ++y)
      rows[y] = projection.RowAt(static_cast<double>(y) + 0.5);
    pixel_at = [projection](Angles angles) { return projection.PixelAt(angles); };
  } else {
    ASBUILT_ASSIGN_OR_RETURN(
        const MercatorProjection projection,
        MercatorProjection::Create(lattice, summary.size.width, summary.size.height,
                                   options.max_latitude_deg * std::numbers::pi / 180));
    for (std::size_t x = 0; x < columns.size(); ++x)
      columns[x] = projection.ColumnAt(static_cast<double>(x) + 0.5);
    for (std::size_t y = 0; y < rows.size(); ++y)
      rows[y] = projection.RowAt(static_cast<double>(y) + 0.5);
    pixel_at = [projection](Angles angles) { return projection.PixelAt(angles); };
  }
  if ((options.kind == ImageKind::kLabels || options.kind == ImageKind::kRegions) &&
      options.sampling == Sampling::kBilinear)
    return Status::InvalidArgument(
        "labels are primitive ids, sampled nearest: a blend of two "
        "ids is no id (leave out --sampling bilinear)");
  CellWindowOptions window_options;
  window_options.channels = {ChannelOf(options.kind)};
  window_options.budget_bytes = options.memory_bytes;
  window_options.threads = options.threads;
  window_options.surface_guard = options.sampling == Sampling::kBilinear;
  ASBUILT_ASSIGN_OR_RETURN(auto window, CellWindow::Open(store, scan, window_options));
  ASBUILT_ASSIGN_OR_RETURN(
      summary.shading, ChooseShading(store, scan, options.kind, options.shading,
                                     options.percentiles, options.threads, options.stretch_tiles));
  const ImageOverlay overlay(scan, summary.size.width, summary.size.height, pixel_at,
                             options.overlay);
  summary.overlay_pixels = overlay.pixels();
  const bool rgb = PixelBytes(options.kind) == 3 || !options.overlay.empty();
  ASBUILT_ASSIGN_OR_RETURN(
      auto png, PngWriter::Create(options.output, summary.size.width, summary.size.height,
                                  rgb ? PngColour::kRgb : PngColour::kGrey));
  if (progress) progress->SetTotal(summary.size.height);
  std::vector<std::uint8_t> painted;
  ASBUILT_RETURN_IF_ERROR(RenderSeparable(
      *window, 0, summary.shading, options.sampling, SeparableImage{columns, rows, false},
      options.threads,
      [&](std::uint32_t y, std::span<const std::uint8_t> row) {
        if (options.overlay.empty()) return png->WriteRow(row);
        // The grey (or RGB) row as RGB, the overlay's pixels painted over it.
        painted.resize(std::size_t{summary.size.width} * 3);
        if (PixelBytes(options.kind) == 3)
          std::copy(row.begin(), row.end(), painted.begin());
        else
          for (std::size_t x = 0; x < summary.size.width; ++x)
            painted[3 * x] = painted[3 * x + 1] = painted[3 * x + 2] = row[x];
        overlay.Paint(y, painted, options.overlay_colour);
        return png->WriteRow(painted);
      },
      progress));
  ASBUILT_RETURN_IF_ERROR(png->Finish());
  summary.tiles_read = window->tiles_read();
  summary.peak_window_bytes = window->peak_bytes();
  return summary;
}

}  // namespace asbuilt
