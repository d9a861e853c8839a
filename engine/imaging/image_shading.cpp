#include "engine/imaging/image_shading.hpp"

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <span>
#include <vector>

#include "engine/tiles/scan_reader.hpp"
#include "engine/tiles/tile_decode.hpp"
#include "engine/tiles/well_known_layers.hpp"
#include "index/tile_grid.hpp"
#include "storage/point_tile.hpp"

namespace asbuilt {
namespace {

std::uint8_t Stretch(double value, double lo, double hi) {
  const double t = hi > lo ? std::clamp((value - lo) / (hi - lo), 0.0, 1.0) : 0.5;
  // round(254 t) for t ≥ 0 (half away from zero, as lround), without the libm call per pixel.
  return static_cast<std::uint8_t>(1 + static_cast<int>(254 * t + 0.5));
}

// Histogram bins of the percentile pass: intensity by its 16-bit step, range in 65536 bins, |K|
// in 65536 logarithmic bins from kDistanceFloor to kDistanceCeiling (0.03 % each).
constexpr std::size_t kBins = 65536;
constexpr double kDistanceFloor = 1e-6, kDistanceCeiling = 1e3;

std::uint16_t DistanceBin(double k) {
  const double a = std::max(std::abs(k), kDistanceFloor);
  const double t = std::log(a / kDistanceFloor) / std::log(kDistanceCeiling / kDistanceFloor);
  return static_cast<std::uint16_t>(std::clamp<double>(std::floor(t * (kBins - 1)), 0, kBins - 1));
}

double DistanceOfBin(std::size_t bin) {
  return kDistanceFloor * std::pow(kDistanceCeiling / kDistanceFloor,
                                   static_cast<double>(bin) / static_cast<double>(kBins - 1));
}

double ParseNumber(std::string_view text, bool& ok) {
  double v = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), v);
  ok = error == std::errc() && end == text.data() + text.size();
  return v;
}

// The value at percentile p of a histogram (the lower edge of the bin holding it).
std::size_t PercentileBin(const std::vector<std::uint64_t>& histogram, std::uint64_t total,
                          double p) {
  const auto target =
      static_cast<std::uint64_t>(std::floor(p / 100 * static_cast<double>(total - 1)));
  std::uint64_t seen = 0;
  for (std::size_t b = 0; b < histogram.size(); ++b) {
    seen += histogram[b];
    if (seen > target) return b;
  }
  return histogram.size() - 1;
}

}  // namespace

Result<ImageKind> ParseImageKind(std::string_view name) {
  if (name == "reflectance") return ImageKind::kReflectance;
  if (name == "range") return ImageKind::kRange;
  if (name == "normals") return ImageKind::kNormals;
  if (name == "confidence") return ImageKind::kConfidence;
  if (name == "colour" || name == "color") return ImageKind::kColour;
  if (name == "labels") return ImageKind::kLabels;
  if (name == "distance") return ImageKind::kDistance;
  if (name == "regions") return ImageKind::kRegions;
  return Status::InvalidArgument(
      "image kind '" + std::string(name) +
      "' is not reflectance, range, normals, confidence, colour, labels, distance or regions");
}

std::string_view ImageKindName(ImageKind kind) {
  switch (kind) {
    case ImageKind::kReflectance:
      return "reflectance";
    case ImageKind::kRange:
      return "range";
    case ImageKind::kNormals:
      return "normals";
    case ImageKind::kConfidence:
      return "confidence";
    case ImageKind::kColour:
      return "colour";
    case ImageKind::kLabels:
      return "labels";
    case ImageKind::kDistance:
      return "distance";
    case ImageKind::kRegions:
      return "regions";
  }
  return "?";
}

CellChannel ChannelOf(ImageKind kind) {
  switch (kind) {
    case ImageKind::kReflectance:
      return CellChannel::kLogIntensity;
    case ImageKind::kRange:
      return CellChannel::kRange;
    case ImageKind::kNormals:
      return CellChannel::kNormal;
    case ImageKind::kConfidence:
      return CellChannel::kConfidence;
    case ImageKind::kColour:
      return CellChannel::kColour;
    case ImageKind::kLabels:
      return CellChannel::kLabel;
    case ImageKind::kDistance:
      return CellChannel::kDistance;
    case ImageKind::kRegions:
      return CellChannel::kRegion;
  }
  return CellChannel::kLogIntensity;
}

int PixelBytes(ImageKind kind) {
  return kind == ImageKind::kNormals || kind == ImageKind::kColour || kind == ImageKind::kLabels ||
                 kind == ImageKind::kDistance || kind == ImageKind::kRegions
             ? 3
             : 1;
}

std::array<std::uint8_t, 3> LabelColour(std::uint32_t id) {
  const double hue = static_cast<double>(id * 2654435761u) / 4294967296.0 * 6;  // sextants
  std::uint32_t mix = id * 0x9E3779B9u;  // the splitmix32 finaliser
  mix = (mix ^ (mix >> 16)) * 0x85EBCA6Bu;
  mix = (mix ^ (mix >> 13)) * 0xC2B2AE35u;
  mix ^= mix >> 16;
  const double saturation = 0.55 + 0.45 * static_cast<double>(mix & 0xFF) / 255;
  const double value = 0.7 + 0.3 * static_cast<double>((mix >> 8) & 0xFF) / 255;
  // HSV → RGB: the channel at sextant offset k.
  std::array<std::uint8_t, 3> rgb{};
  for (int c = 0; c < 3; ++c) {
    const double k = std::fmod(hue + (c == 0 ? 5 : c == 1 ? 3 : 1), 6);
    const double f = value - value * saturation * std::clamp(std::min(k, 4 - k), 0.0, 1.0);
    rgb[static_cast<std::size_t>(c)] = static_cast<std::uint8_t>(std::lround(255 * f));
  }
  return rgb;
}

void Shading::Shade(const float* values, std::uint8_t* out) const {
  if (!values) {
    std::fill(out, out + PixelBytes(kind), kNoReturnPixel);
    return;
  }
  switch (kind) {
    case ImageKind::kReflectance:
    case ImageKind::kRange:
      out[0] = Stretch(values[0], lo, hi);
      return;
    case ImageKind::kConfidence:
      out[0] = Stretch(values[0], lo, hi);
      return;
    case ImageKind::kLabels:
    case ImageKind::kRegions: {
      const auto id = static_cast<std::uint32_t>(values[0]);
      if (id == 0) {
        std::fill(out, out + 3, kUnlabelledPixel);
        return;
      }
      const auto rgb = LabelColour(id);
      std::copy(rgb.begin(), rgb.end(), out);
      return;
    }
    case ImageKind::kDistance: {
      // White at 0, blue (inside) or red (outside) at ±K_s; 1..255 as every returned pixel.
      const double t = hi > 0 ? std::clamp(double{values[0]} / hi, -1.0, 1.0) : 0.0;
      const auto fade = static_cast<std::uint8_t>(1 + std::lround(254 * (1 - std::abs(t))));
      out[0] = t < 0 ? fade : 255;
      out[1] = fade;
      out[2] = t > 0 ? fade : 255;
      return;
    }
    case ImageKind::kColour:
      // 1..255: a black return stays apart from the no-return pixel.
      for (int k = 0; k < 3; ++k)
        out[k] = static_cast<std::uint8_t>(std::clamp(values[k], 1.0f, 255.0f));
      return;
    case ImageKind::kNormals: {
      // A bilinear blend shortens the normal; shade its direction.
      const double n = std::sqrt(double{values[0]} * values[0] + double{values[1]} * values[1] +
                                 double{values[2]} * values[2]);
      for (int k = 0; k < 3; ++k)
        out[k] = static_cast<std::uint8_t>(
            1 + std::lround(127 * (std::clamp(n > 0 ? values[k] / n : 0.0, -1.0, 1.0) + 1)));
      return;
    }
  }
}

Result<Percentiles> ParsePercentiles(std::string_view text) {
  const auto comma = text.find(',');
  bool ok_lo = false, ok_hi = false;
  Percentiles p;
  if (comma != std::string_view::npos) {
    p.lo = ParseNumber(text.substr(0, comma), ok_lo);
    p.hi = ParseNumber(text.substr(comma + 1), ok_hi);
  }
  if (!ok_lo || !ok_hi || !(p.lo >= 0) || !(p.hi <= 100) || !(p.lo < p.hi))
    return Status::InvalidArgument("--percentile '" + std::string(text) +
                                   "' is not LO,HI with 0 <= LO < HI <= 100");
  return p;
}

namespace {

// The farthest corner of the bounding box bounds every range.
double MaxRange(const ScanInfo& scan) {
  if (!scan.stats.has_bbox) return 1;
  const auto& b = scan.stats.bbox_scanner;
  double far = 0;
  for (int corner = 0; corner < 8; ++corner) {
    const double x = b[corner & 1 ? 3 : 0], y = b[corner & 2 ? 4 : 1], z = b[corner & 4 ? 5 : 2];
    far = std::max(far, std::sqrt(x * x + y * y + z * z));
  }
  return std::max(far, 1e-3);
}

// The bins of one tile's values: each cell's nearest point (what the image shows) for
// reflectance and range, each point's confidence for the confidence kind.
Status TileBins(const ScanReader& reader, ImageKind kind, std::uint16_t layer, TileCoord coord,
                std::span<const std::uint8_t> blob, double range_bin,
                std::vector<std::uint16_t>& out) {
  const ScanInfo& scan = reader.scan();
  const TileKey key{scan.id, layer, coord.row, coord.col};
  if (kind == ImageKind::kDistance) {
    ASBUILT_ASSIGN_OR_RETURN(const LayerTile tile, DecodeValuesAt(blob, key, reader.grid()));
    ASBUILT_ASSIGN_OR_RETURN(const std::vector<float>* distance,
                             FloatChannel(tile, channels::kDistance, 1));
    for (const float k : *distance)
      if (std::isfinite(k)) out.push_back(DistanceBin(k));
    return Status::Ok();
  }
  if (kind == ImageKind::kConfidence) {
    ASBUILT_ASSIGN_OR_RETURN(const LayerTile tile, DecodeValuesAt(blob, key, reader.grid()));
    ASBUILT_ASSIGN_OR_RETURN(const std::vector<float>* confidence,
                             FloatChannel(tile, channels::kConfidence, 1));
    for (const float k : *confidence)
      out.push_back(static_cast<std::uint16_t>(
          std::clamp<double>(std::floor(double{k} * (kBins - 1)), 0, kBins - 1)));
    return Status::Ok();
  }
  ASBUILT_ASSIGN_OR_RETURN(const PointTile tile, DecodePointsAt(blob, key, reader.grid()));
  out.reserve(tile.size());
  for (std::size_t p = 0; p < tile.size(); ++p) {
    if (p > 0 && tile.cells[p] == tile.cells[p - 1]) continue;  // stacked behind the nearest
    if (kind == ImageKind::kReflectance) {
      out.push_back(std::max<std::uint16_t>(tile.intensity[p], 1));
      continue;
    }
    const auto q = tile.Position(p);
    const double r = tile.range.empty() ? std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2])
                                        : double{tile.range[p]};
    out.push_back(
        static_cast<std::uint16_t>(std::clamp<double>(std::floor(r / range_bin), 0, kBins - 1)));
  }
  return Status::Ok();
}

// The tiles the percentile pass reads, row-major: every tile of the grid, or, with `sample` > 0
// and fewer than the grid's, `sample` tiles of a Fibonacci lattice over it (tile row (k + ½)/N of
// the rows, column frac(k·φ) of the columns: spread evenly in both directions, with no stride to
// alias against the grid's columns). Deterministic: the same grid gives the same tiles.
std::vector<TileCoord> PassTiles(const TileGrid& grid, std::uint32_t sample) {
  std::vector<TileCoord> tiles;
  const std::uint32_t rows = grid.tile_rows(), cols = grid.tile_cols();
  if (sample == 0 || sample >= grid.tile_count()) {
    tiles.reserve(grid.tile_count());
    for (std::uint32_t r = 0; r < rows; ++r)
      for (std::uint32_t c = 0; c < cols; ++c)
        tiles.push_back({static_cast<std::uint16_t>(r), static_cast<std::uint16_t>(c)});
    return tiles;
  }
  const double phi = (std::sqrt(5.0) - 1) / 2;
  for (std::uint32_t k = 0; k < sample; ++k) {
    const double fraction = static_cast<double>(k) * phi - std::floor(static_cast<double>(k) * phi);
    const auto r = static_cast<std::uint32_t>((k + 0.5) / sample * rows);
    const auto c = static_cast<std::uint32_t>(fraction * cols);
    tiles.push_back({static_cast<std::uint16_t>(std::min(r, rows - 1)),
                     static_cast<std::uint16_t>(std::min(c, cols - 1))});
  }
  std::sort(tiles.begin(), tiles.end(), [](TileCoord a, TileCoord b) {
    return a.row != b.row ? a.row < b.row : a.col < b.col;
  });
  tiles.erase(
      std::unique(tiles.begin(), tiles.end(),
                  [](TileCoord a, TileCoord b) { return a.row == b.row && a.col == b.col; }),
      tiles.end());
  return tiles;
}

// The histogram of the kind's values over the pass's tiles (PassTiles), a tile row's worth at a
// time (their blobs read here, decoded in parallel into per-tile bins). Returns the values
// counted.
Result<std::uint64_t> Histogram(const TileStore& store, const ScanInfo& scan, ImageKind kind,
                                double range_bin, unsigned threads, std::uint32_t sample,
                                std::vector<std::uint64_t>& histogram) {
  ASBUILT_ASSIGN_OR_RETURN(const std::unique_ptr<ScanReader> reader,
                           ScanReader::Open(store, scan, {.recent = 0}));
  std::uint16_t layer = kPointsLayer;
  if (kind == ImageKind::kConfidence || kind == ImageKind::kDistance) {
    const bool confidence = kind == ImageKind::kConfidence;
    const std::string_view name = confidence ? layers::kNormals : layers::kDistance;
    ASBUILT_ASSIGN_OR_RETURN(const auto found, reader->FindLayer(name));
    if (!found)
      return Status::NotFound("scan " + std::to_string(scan.id) + " has no " + std::string(name) +
                              " layer; run 'asbuilt " + std::string(name) + "' first");
    layer = found->id;
  }
  const TileGrid& grid = reader->grid();
  const std::vector<TileCoord> tiles = PassTiles(grid, sample);
  histogram.assign(kBins, 0);
  std::uint64_t total = 0;
  const int arena_threads =
      threads ? static_cast<int>(threads) : oneapi::tbb::task_arena::automatic;
  oneapi::tbb::task_arena arena(arena_threads);
  const std::size_t batch = std::max<std::size_t>(grid.tile_cols(), 1);
  for (std::size_t at = 0; at < tiles.size(); at += batch) {
    const std::span<const TileCoord> coords(tiles.data() + at, std::min(batch, tiles.size() - at));
    std::vector<std::optional<std::span<const std::uint8_t>>> blobs(coords.size());
    for (std::size_t i = 0; i < coords.size(); ++i) {
      ASBUILT_ASSIGN_OR_RETURN(blobs[i], reader->Blob(layer, coords[i]));
    }
    std::vector<std::vector<std::uint16_t>> bins(coords.size());
    std::vector<Status> failures(coords.size());
    arena.execute([&] {
      oneapi::tbb::parallel_for(std::size_t{0}, blobs.size(), [&](std::size_t i) {
        if (blobs[i])
          failures[i] = TileBins(*reader, kind, layer, coords[i], *blobs[i], range_bin, bins[i]);
      });
    });
    for (std::size_t i = 0; i < blobs.size(); ++i) {
      ASBUILT_RETURN_IF_ERROR(failures[i]);
      for (std::uint16_t b : bins[i])
        ++histogram[b];
      total += bins[i].size();
    }
  }
  return total;
}

}  // namespace

Result<Shading> ComputeShading(const TileStore& store, const ScanInfo& scan, ImageKind kind,
                               std::optional<Percentiles> percentiles, unsigned threads,
                               std::uint32_t sample_tiles) {
  Shading shading;
  shading.kind = kind;
  if (kind == ImageKind::kNormals || kind == ImageKind::kColour || kind == ImageKind::kLabels ||
      kind == ImageKind::kRegions) {
    if (percentiles)
      return Status::InvalidArgument(
          "--percentile applies to reflectance, range, confidence and distance images only");
    return shading;
  }
  const Percentiles stretch = percentiles.value_or(kDefaultStretch);
  const double range_bin = MaxRange(scan) / kBins;
  std::vector<std::uint64_t> histogram;
  ASBUILT_ASSIGN_OR_RETURN(std::uint64_t total, Histogram(store, scan, kind, range_bin, threads,
                                                          sample_tiles, histogram));
  if (total == 0 && sample_tiles != 0) {  // the sample met no value: count every tile
    ASBUILT_ASSIGN_OR_RETURN(total, Histogram(store, scan, kind, range_bin, threads, 0, histogram));
  }
  if (total == 0) {  // no values: every pixel is the no-value one anyway
    if (kind == ImageKind::kConfidence) shading.hi = 1;
    return shading;
  }
  const std::size_t lo = PercentileBin(histogram, total, stretch.lo);
  const std::size_t hi = PercentileBin(histogram, total, stretch.hi);
  if (kind == ImageKind::kDistance) {
    shading.hi = DistanceOfBin(hi + 1);
    shading.lo = -shading.hi;
  } else if (kind == ImageKind::kReflectance) {
    shading.lo = std::log(static_cast<double>(lo) / 65535);
    shading.hi = std::log(static_cast<double>(hi) / 65535);
  } else if (kind == ImageKind::kConfidence) {
    shading.lo = static_cast<double>(lo) / (kBins - 1);
    shading.hi = static_cast<double>(hi + 1) / (kBins - 1);
  } else {
    shading.lo = static_cast<double>(lo) * range_bin;
    shading.hi = static_cast<double>(hi + 1) * range_bin;
  }
  return shading;
}

}  // namespace asbuilt
