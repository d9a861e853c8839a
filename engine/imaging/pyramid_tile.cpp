#include "engine/imaging/pyramid_tile.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

#include "engine/imaging/image_pyramid.hpp"
#include "engine/imaging/image_render.hpp"
#include "engine/imaging/png_writer.hpp"
#include "engine/imaging/stored_overview.hpp"
#include "index/projection.hpp"

namespace asbuilt {
namespace {

constexpr std::uint32_t kTile = web_map::kTileSize;

// Reads back what a PngWriter wrote into an anonymous file (the writer takes a path).
Result<std::vector<std::uint8_t>> ReadAll(std::FILE* file) {
  std::vector<std::uint8_t> bytes;
  std::rewind(file);
  std::uint8_t buffer[1 << 14];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, file)) > 0)
    bytes.insert(bytes.end(), buffer, buffer + n);
  if (std::ferror(file)) return Status::IoError("reading back the tile's PNG");
  return bytes;
}

}  // namespace

Result<std::optional<std::vector<std::uint8_t>>> RenderPyramidTile(
    const TileStore& store, const ScanInfo& scan, const Shading& shading,
    const PyramidTileRequest& request) {
  ASBUILT_ASSIGN_OR_RETURN(const ScanLattice lattice, ScanLattice::FromScan(scan));
  if (lattice.camera())
    return Status::Unsupported("scan " + scan.name +
                               " is a camera's picture, which has no web map: its 'image' is "
                               "the picture");
  if (request.zoom < 0 || request.zoom > web_map::kMaxZoom)
    return Status::InvalidArgument("zoom " + std::to_string(request.zoom) + " is not 0..16");
  const std::uint64_t tiles = web_map::LevelSize(request.zoom) / kTile;
  if (request.x >= tiles || request.y >= tiles)
    return Status::InvalidArgument("tile " + std::to_string(request.x) + "/" +
                                   std::to_string(request.y) + " is outside zoom " +
                                   std::to_string(request.zoom) + "'s " + std::to_string(tiles) +
                                   " x " + std::to_string(tiles) + " tiles");
  if (shading.kind == ImageKind::kLabels && request.sampling == Sampling::kBilinear)
    return Status::InvalidArgument("labels are primitive ids, sampled nearest");
  if (shading.kind == ImageKind::kColour && !scan.has_colour)
    return Status::Unsupported("scan " + std::to_string(scan.id) + " " + scan.name +
                               " has no colour");
  if (request.stored_overview && request.sampling == Sampling::kNearest) {
    ASBUILT_ASSIGN_OR_RETURN(
        auto stored, StoredOverviewTile(store, scan, shading, request.zoom, request.x, request.y));
    if (stored && stored->empty()) return std::optional<std::vector<std::uint8_t>>();
    if (stored) return std::optional<std::vector<std::uint8_t>>(std::move(*stored));
  }
  std::vector<double> columns(kTile), rows(kTile);
  PyramidCells(lattice, request.zoom, std::uint64_t{request.x} * kTile, columns,
               std::uint64_t{request.y} * kTile, rows);
  const auto finite = [](double v) { return v == v; };
  if (std::none_of(columns.begin(), columns.end(), finite) ||
      std::none_of(rows.begin(), rows.end(), finite))
    return std::optional<std::vector<std::uint8_t>>();  // outside the scan's extent: no read
  CellWindowOptions window_options;
  window_options.channels = {ChannelOf(shading.kind)};
  window_options.budget_bytes = request.memory_bytes;
  window_options.threads = request.threads;
  window_options.surface_guard = request.sampling == Sampling::kBilinear;
  ASBUILT_ASSIGN_OR_RETURN(auto window, CellWindow::Open(store, scan, window_options));
  const std::size_t pixel = static_cast<std::size_t>(PixelBytes(shading.kind)) + 1;
  std::vector<std::uint8_t> pixels(std::size_t{kTile} * kTile * pixel);
  ASBUILT_RETURN_IF_ERROR(RenderSeparable(
      *window, 0, shading, request.sampling, SeparableImage{columns, rows, true}, request.threads,
      [&](std::uint32_t y, std::span<const std::uint8_t> row) {
        std::copy(row.begin(), row.end(), pixels.begin() + std::size_t{y} * kTile * pixel);
        return Status::Ok();
      },
      nullptr));
  return EncodePyramidTile(pixels, static_cast<int>(pixel));
}

Result<std::optional<std::vector<std::uint8_t>>> EncodePyramidTile(
    std::span<const std::uint8_t> pixels, int pixel_bytes) {
  const std::size_t pixel = static_cast<std::size_t>(pixel_bytes);
  if (pixels.size() != std::size_t{kTile} * kTile * pixel)
    return Status::InvalidArgument("a tile is 256 x 256 pixels");
  bool any = false;
  for (std::size_t i = pixel - 1; i < pixels.size() && !any; i += pixel)
    any = pixels[i] != 0;
  if (!any) return std::optional<std::vector<std::uint8_t>>();
  // The pyramid's own writer and compression (image_pyramid.cpp), into an anonymous file.
  std::FILE* file = std::tmpfile();
  if (file == nullptr) return Status::IoError("no temporary file for the tile's PNG");
  const std::string path = "/proc/self/fd/" + std::to_string(::fileno(file));
  Result<std::vector<std::uint8_t>> bytes = Status::Internal("not written");
  {
    auto png = PngWriter::Create(path, kTile, kTile,
                                 pixel == 2 ? PngColour::kGreyAlpha : PngColour::kRgbAlpha, 6);
    Status written = png.status();
    for (std::uint32_t y = 0; written.ok() && y < kTile; ++y)
      written = (*png)->WriteRow(std::span<const std::uint8_t>(
          pixels.data() + std::size_t{y} * kTile * pixel, std::size_t{kTile} * pixel));
    if (written.ok()) written = (*png)->Finish();
    bytes = written.ok() ? ReadAll(file) : Result<std::vector<std::uint8_t>>(written);
  }
  std::fclose(file);
  if (!bytes.ok()) return bytes.status();
  return std::optional<std::vector<std::uint8_t>>(std::move(bytes).value());
}

}  // namespace asbuilt
