#include "engine/imaging/view_render.hpp"

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <numbers>
#include <vector>

#include "engine/imaging/image_overlay.hpp"
#include "engine/imaging/png_writer.hpp"
#include "engine/imaging/shading_choice.hpp"

namespace asbuilt {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the pick map is written in the host's byte order, which must be little-endian");

// Output rows whose rays are cast together; their tiles are resident at once.
constexpr std::uint32_t kBandRows = 16;
constexpr double kDegree = 180 / std::numbers::pi;

class PickMapFile {
 public:
  ~PickMapFile() {
    if (file_) std::fclose(file_);
    if (file_ && !finished_) std::remove(path_.c_str());
  }
  Status Open(const std::string& path, const PerspectiveCamera& camera, std::uint32_t scan) {
    path_ = path;
    file_ = std::fopen(path.c_str(), "wb");
    if (!file_) return Status::IoError(path + ": cannot create: " + std::strerror(errno));
    std::uint8_t header[kPickMapHeaderBytes] = {};
    std::memcpy(header, kPickMapMagic, 8);
    const std::uint32_t words[4] = {kPickMapVersion, camera.width(), camera.height(), scan};
    std::memcpy(header + 8, words, sizeof words);
    const double angles[3] = {camera.yaw() * kDegree, camera.pitch() * kDegree,
                              camera.horizontal_fov() * kDegree};
    std::memcpy(header + 24, angles, sizeof angles);
    return Write(header, sizeof header);
  }
  Status Write(const void* data, std::size_t bytes) {
    if (std::fwrite(data, 1, bytes, file_) != bytes)
      return Status::IoError(path_ + ": write failed: " + std::strerror(errno));
    return Status::Ok();
  }
  Status Finish() {
    const bool failed = std::fflush(file_) != 0 || std::ferror(file_);
    const int error = errno;
    const bool closed = std::fclose(file_) == 0;
    file_ = nullptr;
    if (failed || !closed) {
      std::remove(path_.c_str());
      return Status::IoError(path_ + ": write failed: " + std::strerror(error));
    }
    finished_ = true;
    return Status::Ok();
  }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
  bool finished_ = false;
};

}  // namespace

Result<ViewSummary> RenderView(const TileStore& store, const ScanInfo& scan,
                               const PerspectiveCamera& camera, const ViewOptions& options,
                               ProgressReporter* progress) {
  ViewSummary summary;
  ASBUILT_ASSIGN_OR_RETURN(const ScanLattice lattice, ScanLattice::FromScan(scan));
  const bool pick = !options.pick_map.empty();
  if ((options.kind == ImageKind::kLabels || options.kind == ImageKind::kRegions) &&
      options.sampling == Sampling::kBilinear)
    return Status::InvalidArgument(
        "labels are primitive ids, sampled nearest: a blend of two "
        "ids is no id (leave out --sampling bilinear)");
  CellWindowOptions window_options;
  window_options.channels = {ChannelOf(options.kind)};
  if (pick) window_options.channels.push_back(CellChannel::kPosition);
  // Ranges are read only by bilinear sampling (its surface test, and a bilinear pick's point):
  // a nearest view neither decodes nor keeps them.
  window_options.surface_guard = options.sampling == Sampling::kBilinear;
  window_options.budget_bytes = options.memory_bytes;
  window_options.threads = options.threads;
  window_options.shared_cache = options.cells_cache;
  ASBUILT_ASSIGN_OR_RETURN(auto window, CellWindow::Open(store, scan, window_options));
  const std::size_t display = window->channel_index(ChannelOf(options.kind));
  const std::size_t range = window_options.surface_guard
                                ? window->channel_index(CellChannel::kRange)
                                : std::size_t{0};  // unused: nearest
  const std::size_t position = pick ? window->channel_index(CellChannel::kPosition) : 0;
  ASBUILT_ASSIGN_OR_RETURN(
      summary.shading, ChooseShading(store, scan, options.kind, options.shading,
                                     options.percentiles, options.threads, options.stretch_tiles));
  const std::uint32_t width = camera.width(), height = camera.height();
  PickMapFile pick_file;
  if (pick) ASBUILT_RETURN_IF_ERROR(pick_file.Open(options.pick_map, camera, scan.id));
  // Behind the image plane a point has no pixel: NaN, which the overlay does not draw.
  const ImageOverlay overlay(
      scan, width, height,
      [&camera](Angles angles) {
        const auto pixel = camera.PixelAt(UnitDirection(angles));
        const double nan = std::numeric_limits<double>::quiet_NaN();
        return pixel ? *pixel : PixelPos{nan, nan};
      },
      options.overlay);
  summary.overlay_pixels = overlay.pixels();
  const bool rgb = PixelBytes(options.kind) == 3 || !options.overlay.empty();
  ASBUILT_ASSIGN_OR_RETURN(auto png, PngWriter::Create(options.output, width, height,
                                                       rgb ? PngColour::kRgb : PngColour::kGrey));
  if (progress) progress->SetTotal(height);
  std::vector<std::uint8_t> painted;

  const std::size_t pixel_bytes = static_cast<std::size_t>(PixelBytes(options.kind));
  std::vector<CellPos> cells(std::size_t{width} * kBandRows);
  std::vector<Vec3> rays(pick ? cells.size() : 0);
  std::vector<std::uint8_t> image(cells.size() * pixel_bytes);
  std::vector<float> points(pick ? 3 * cells.size() : 0);
  std::vector<std::uint64_t> hits(kBandRows);
  std::vector<TileCoord> tiles, pixel_tiles;
  const std::size_t grid_cols = window->grid().tile_cols();
  std::vector<std::uint32_t> seen(window->grid().tile_count(), 0);  // the band that listed a tile
  std::uint32_t band = 1;
  oneapi::tbb::task_arena arena(options.threads ? static_cast<int>(options.threads)
                                                : oneapi::tbb::task_arena::automatic);
  for (std::uint32_t y0 = 0; y0 < height; y0 += kBandRows) {
    const std::uint32_t y1 = std::min(height, y0 + kBandRows);
    // The rays of the band (seed 000 Fig. 7: pixel (i, j) ↔ direction (θ, φ) ↔ cell), the rows
    // in parallel (the atan2s of a megapixel view are a good part of its time).
    arena.execute([&] {
      oneapi::tbb::parallel_for(y0, y1, [&](std::uint32_t y) {
        for (std::uint32_t x = 0; x < width; ++x) {
          const std::size_t i = std::size_t{y - y0} * width + x;
          const Vec3 ray = camera.RayAt({x + 0.5, y + 0.5});
          cells[i] = lattice.CellAt(AnglesOf(ray));
          if (pick) rays[i] = ray;
        }
      });
    });
    // The band's tiles, each once (neighbouring pixels share their tiles: a list of every
    // pixel's, sorted, cost as much as the rays).
    tiles.clear();
    const std::size_t n = std::size_t{y1 - y0} * width;
    for (std::size_t i = 0; i < n; ++i) {
      if (!lattice.Contains(cells[i])) continue;
      pixel_tiles.clear();
      window->TilesFor(cells[i], options.sampling, pixel_tiles);
      for (const TileCoord& t : pixel_tiles) {
        const std::size_t index = std::size_t{t.row} * grid_cols + t.col;
        if (seen[index] == band) continue;
        seen[index] = band;
        tiles.push_back(t);
      }
    }
    ++band;
    std::sort(tiles.begin(), tiles.end(), [](const TileCoord& a, const TileCoord& b) {
      return a.row != b.row ? a.row < b.row : a.col < b.col;
    });
    ASBUILT_RETURN_IF_ERROR(window->Keep(tiles));
    arena.execute([&] {
      oneapi::tbb::parallel_for(y0, y1, [&](std::uint32_t y) {
        std::uint64_t row_hits = 0;
        for (std::uint32_t x = 0; x < width; ++x) {
          const std::size_t i = std::size_t{y - y0} * width + x;
          const bool inside = lattice.Contains(cells[i]);
          float values[3];
          const bool valid = inside && window->Sample(cells[i], options.sampling, display, values);
          summary.shading.Shade(valid ? values : nullptr, &image[i * pixel_bytes]);
          if (!pick) {
            row_hits += valid ? 1 : 0;
            continue;
          }
          float* p = &points[3 * i];
          std::fill(p, p + 3, std::numeric_limits<float>::quiet_NaN());
          if (options.sampling == Sampling::kNearest) {
            if (inside && window->Sample(cells[i], Sampling::kNearest, position, values))
              std::copy(values, values + 3, p);
          } else if (float r; inside && window->Sample(cells[i], Sampling::kBilinear, range, &r)) {
            for (int k = 0; k < 3; ++k)
              p[k] = static_cast<float>(r * rays[i][static_cast<std::size_t>(k)]);
          }
          row_hits += std::isnan(p[0]) ? 0 : 1;
        }
        hits[y - y0] = row_hits;
      });
    });
    for (std::uint32_t y = y0; y < y1; ++y) {
      const std::size_t offset = std::size_t{y - y0} * width;
      const std::span<const std::uint8_t> row(&image[offset * pixel_bytes],
                                              std::size_t{width} * pixel_bytes);
      if (options.overlay.empty()) {
        ASBUILT_RETURN_IF_ERROR(png->WriteRow(row));
      } else {
        painted.resize(std::size_t{width} * 3);
        for (std::size_t x = 0; x < width; ++x)
          for (std::size_t c = 0; c < 3; ++c)
            painted[3 * x + c] = row[pixel_bytes == 3 ? 3 * x + c : x];
        overlay.Paint(y, painted, options.overlay_colour);
        ASBUILT_RETURN_IF_ERROR(png->WriteRow(painted));
      }
      if (pick) {
        ASBUILT_RETURN_IF_ERROR(
            pick_file.Write(&points[3 * offset], 3 * sizeof(float) * std::size_t{width}));
      }
      summary.pixels_with_point += hits[y - y0];
    }
    if (progress) progress->Advance(y1 - y0, n);
  }
  ASBUILT_RETURN_IF_ERROR(png->Finish());
  if (pick) {
    if (Status status = pick_file.Finish(); !status.ok()) {
      std::remove(options.output.c_str());
      return status;
    }
  }
  summary.tiles_read = window->tiles_read();
  summary.tiles_from_cache = window->tiles_from_cache();
  summary.peak_window_bytes = window->peak_bytes();
  return summary;
}

}  // namespace asbuilt
