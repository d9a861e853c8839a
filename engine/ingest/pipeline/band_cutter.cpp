#include "engine/ingest/pipeline/band_cutter.hpp"

#include <algorithm>
#include <cstring>
#include <limits>

#include "engine/ingest/pipeline/scan_stats.hpp"

namespace asbuilt {
namespace {

// One tile: columns [col0, col0 + width) × rows [row0, row0 + height) of the band.
// The attribute tile of `points`, from its points' records (back to back, in its order).
LayerTile AttributeTile(const PointTile& points, const AttributeLayout& layout,
                        const std::vector<std::uint8_t>& records) {
  LayerTile tile;
  tile.header = points.header;
  tile.header.key.layer = kAttributesLayer;
  tile.count = static_cast<std::uint32_t>(points.size());
  tile.channels = layout.Channels(records.data(), points.size());
  return tile;
}

Status CutTile(const CellBand& band, std::uint32_t col0, std::uint32_t width, std::uint32_t row0,
               std::uint32_t height, const TileCut& cut, ScanStats& stats,
               std::vector<PointTile>& tiles, std::vector<LayerTile>* attribute_tiles) {
  std::size_t count = 0;
  for (std::uint32_t c = 0; c < width; ++c)
    for (std::uint32_t r = 0; r < height; ++r)
      count += band.occupied(band.Index(col0 + c, row0 + r));
  const std::span<const StackedPoint> stacked = band.StackedIn(col0, row0, cut.tile_size);
  count += stacked.size();
  if (count == 0 && !cut.keep_empty_tiles) return Status::Ok();
  const std::uint32_t tile = cut.tile_size;
  PointTile out;
  out.header = {{cut.scan_id, kPointsLayer, static_cast<std::uint16_t>(row0 / tile),
                 static_cast<std::uint16_t>(col0 / tile)},
                static_cast<std::uint16_t>(width),
                static_cast<std::uint16_t>(height)};
  out.quantum = cut.quantum;
  // The columns are sized first and filled by index (AppendPoint's work without its per-point
  // growth checks); a point too far from the tile's first is left to AppendPoint to report.
  out.cells.resize(count);
  out.x.resize(count);
  out.y.resize(count);
  out.z.resize(count);
  out.intensity.resize(count);
  out.flags.assign(count, 0);
  const bool colour = band.colour();
  if (colour) out.rgb.resize(3 * count);
  constexpr std::int64_t kMax = std::numeric_limits<std::int32_t>::max();
  const std::size_t a = band.attribute_bytes();
  std::vector<std::uint8_t> records(a * count);
  std::size_t k = 0;
  const auto put = [&](std::uint32_t cell, const std::int64_t* q, std::uint16_t intensity,
                       const std::uint8_t* rgb, const std::uint8_t* attributes) {
    if (k == 0) out.origin = {q[0], q[1], q[2]};
    const std::int64_t d[3] = {q[0] - out.origin[0], q[1] - out.origin[1], q[2] - out.origin[2]};
    if (std::max({std::abs(d[0]), std::abs(d[1]), std::abs(d[2])}) > kMax)
      return AppendPoint(out, q, cell, 0, nullptr);  // its error
    out.cells[k] = cell;
    out.x[k] = static_cast<std::int32_t>(d[0]);
    out.y[k] = static_cast<std::int32_t>(d[1]);
    out.z[k] = static_cast<std::int32_t>(d[2]);
    out.intensity[k] = intensity;
    if (colour) std::memcpy(&out.rgb[3 * k], rgb, 3);
    if (a) std::memcpy(&records[a * k], attributes, a);
    ++k;
    AddStoredPoint(stats, q, intensity, cut.quantum, cut.pose);
    return Status::Ok();
  };
  std::size_t next_stacked = 0;
  for (std::uint32_t r = 0; r < height; ++r) {
    for (std::uint32_t c = 0; c < width; ++c) {
      const std::size_t cell = band.Index(col0 + c, row0 + r);
      if (!band.occupied(cell)) continue;
      ASBUILT_RETURN_IF_ERROR(put(r * width + c, band.q(cell), band.intensity(cell),
                                  colour ? band.rgb(cell) : nullptr, band.attributes(cell)));
      // The points stacked behind this one, nearest first.
      for (; next_stacked < stacked.size() && stacked[next_stacked].row == row0 + r &&
             stacked[next_stacked].column == col0 + c;
           ++next_stacked) {
        const StackedPoint& p = stacked[next_stacked];
        ASBUILT_RETURN_IF_ERROR(put(r * width + c, p.q, p.intensity, p.rgb, band.attributes(p)));
        ++stats.stacked;
      }
    }
  }
  if (next_stacked != stacked.size())
    return Status::Internal("a stacked point lies in a cell without a point");
  if (a) {
    if (!attribute_tiles || a != cut.attributes.record_bytes())
      return Status::Internal("a band's attribute records without their layout");
    attribute_tiles->push_back(AttributeTile(out, cut.attributes, records));
  }
  tiles.push_back(std::move(out));
  return Status::Ok();
}

}  // namespace

Status CutTiles(const CellBand& band, std::uint32_t column_begin, std::uint32_t column_end,
                const TileCut& cut, ScanStats& stats, std::vector<PointTile>& tiles,
                std::vector<LayerTile>* attribute_tiles) {
  const std::uint32_t tile = cut.tile_size;
  // Tiles in key order: tile rows outer, tile columns inner.
  for (std::uint32_t row0 = band.first_row(); row0 < band.end_row(); row0 += tile) {
    const std::uint32_t height = std::min(tile, band.end_row() - row0);
    for (std::uint32_t col0 = column_begin; col0 < column_end; col0 += tile)
      ASBUILT_RETURN_IF_ERROR(CutTile(band, col0, std::min(tile, column_end - col0), row0, height,
                                      cut, stats, tiles, attribute_tiles));
  }
  return Status::Ok();
}

}  // namespace asbuilt
