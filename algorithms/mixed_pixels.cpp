#include "algorithms/mixed_pixels.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

#include "engine/tiles/scan_reader.hpp"
#include "engine/tiles/tile_decode.hpp"
#include "engine/tiles/well_known_layers.hpp"
#include "engine/visit/tile_context.hpp"

namespace asbuilt {
namespace {

// Whether `x` lies between `a` and `b`, off both by more than `gap`.
bool Between(double x, double a, double b, double gap) {
  return (x - a) * (b - x) > 0 && std::abs(x - a) > gap && std::abs(b - x) > gap;
}

// The veil line[3] (with line[3 + other] when `other` is ±1, else alone) between the surfaces at
// line[3 + side_a] and line[3 + side_b]: both surfaces present with the cell beyond each (their own
// step), the veil off both by the gap and by `ratio` times the surface's step on its side. The
// smaller of its jumps to the two surfaces, or 0 when it is no veil.
double VeilJump(const LatticeLine& line, int side_a, int side_b, int other,
                const MixedPixelOptions& options) {
  const auto& a = line[3 + side_a];
  const auto& a2 = line[3 + side_a + (side_a < 0 ? -1 : 1)];
  const auto& b = line[3 + side_b];
  const auto& b2 = line[3 + side_b + (side_b < 0 ? -1 : 1)];
  if (!a || !a2 || !b || !b2) return 0;
  const double step_a = std::abs(*a - *a2), step_b = std::abs(*b - *b2);
  const double p = *line[3];
  if (!Between(p, *a, *b, options.min_gap)) return 0;
  double near_a = std::abs(p - *a), near_b = std::abs(p - *b);
  if (other != 0) {
    const auto& m = line[3 + other];
    if (!m || !Between(*m, *a, *b, options.min_gap)) return 0;
    near_a = std::min(near_a, std::abs(*m - *a));
    near_b = std::min(near_b, std::abs(*m - *b));
  }
  if (near_a <= options.ratio * step_a || near_b <= options.ratio * step_b) return 0;
  return std::min(near_a, near_b);
}

// The jump of line[3]'s veil along `line` (0: none), alone or two cells wide.
double MixedJump(const LatticeLine& line, const MixedPixelOptions& options) {
  if (!line[3]) return 0;
  return std::max({VeilJump(line, -1, +1, 0, options),     // one cell wide
                   VeilJump(line, -1, +2, +1, options),    // two: this one and the next
                   VeilJump(line, -2, +1, -1, options)});  // two: the one before and this one
}

// Whether the point goes on as a surface across `line`'s direction: both neighbours along
// `across` within a quarter of the veil's jump of its range, or within `ratio` times the step the
// nearer surface beside it takes along the edge (`surface_step`: as steep as it, at the same
// range). A face seen edge on (an H column's flange from a station in its web's plane, a box's
// side) lies along the beam a cell or two wide, as a veil does, but runs on smoothly along the
// edge; a veil's ranges vary along the edge with the share of the footprint each surface takes.
bool GoesOnAcross(const LatticeLine& across, double jump, double surface_step,
                  const MixedPixelOptions& options) {
  if (!across[2] || !across[4]) return false;
  const double p = *across[3], limit = std::max(0.25 * jump, options.ratio * surface_step);
  return std::abs(*across[2] - p) < limit && std::abs(*across[4] - p) < limit;
}

// The offset along `line` (±1, ±2) of its nearest range: the near surface beside a veil.
int NearestOffset(const LatticeLine& line) {
  int best = 0;
  for (const int k : {-2, -1, 1, 2})
    if (line[3 + k] && (best == 0 || *line[3 + k] < *line[3 + best])) best = k;
  return best;
}

double RangeOf(const PointTile& tile, std::uint32_t i) {
  if (!tile.range.empty()) return tile.range[i];
  const auto p = tile.Position(i);
  return std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
}

}  // namespace

bool IsMixedAlongLine(const LatticeLine& line, const MixedPixelOptions& options) {
  return MixedJump(line, options) > 0;
}

bool IsMixedPixel(const LatticeLine& row, const LatticeLine& column,
                  const MixedPixelOptions& options, const SurfaceStep& step) {
  auto veil = [&](const LatticeLine& line, const LatticeLine& across, bool along_row) {
    const double jump = MixedJump(line, options);
    if (jump <= 0) return false;
    const int near = NearestOffset(line);
    const double surface_step =
        step && near != 0 ? step(along_row ? near : 0, along_row ? 0 : near) : 0;
    return !GoesOnAcross(across, jump, surface_step, options);
  };
  return veil(row, column, true) || veil(column, row, false);
}

std::string MixedPixelVisitor::parameters() const {
  char text[96];
  std::snprintf(text, sizeof text, "min_gap=%.9g ratio=%.9g", options_.min_gap, options_.ratio);
  return text;
}

Status MixedPixelVisitor::Visit(TileContext& context) const {
  const PointTile& points = context.points();
  const std::size_t n = points.size();
  std::vector<std::uint8_t> flags(n, 0);
  auto range_at = [&](std::int64_t column, std::int64_t row) -> std::optional<double> {
    const auto p = context.At(column, row);
    if (!p || (p->tile->flags[p->index] & kFlagOutlier)) return std::nullopt;
    return RangeOf(*p->tile, p->index);
  };
  LatticeLine along_row, along_column;
  std::int64_t c = 0, r = 0;
  // The step of the surface at (c + dc, r + dr) to its neighbours across the veil's line.
  const SurfaceStep step = [&](int dc, int dr) {
    const auto at = range_at(c + dc, r + dr);
    double largest = 0;
    if (!at) return largest;
    for (const int k : {-1, 1}) {
      const auto beside = dr == 0 ? range_at(c + dc, r + k) : range_at(c + k, r + dr);
      if (beside) largest = std::max(largest, std::abs(*beside - *at));
    }
    return largest;
  };
  for (std::uint32_t i = 0; i < n; ++i) {
    const CellCoord cell = context.Cell(i);
    c = cell.column;
    r = cell.row;
    // The lattice point of its cell only: stacked points behind it are no lattice samples.
    const auto self = context.At(c, r);
    if (!self || self->tile != &points || self->index != i) continue;
    if (points.flags[i] & kFlagOutlier) continue;
    for (int k = -3; k <= 3; ++k) {
      along_row[3 + k] = k == 0 ? std::optional<double>(RangeOf(points, i)) : range_at(c + k, r);
      along_column[3 + k] = k == 0 ? along_row[3] : range_at(c, r + k);
    }
    if (IsMixedPixel(along_row, along_column, options_, step)) flags[i] = kFlagMixedPixel;
  }
  context.output().channels.push_back({std::string(channels::kFlags), 1, std::move(flags)});
  return Status::Ok();
}

namespace {

constexpr ParameterSpec kMixedParameters[] = {
    {.name = "min_gap",
     .type = ParameterType::kNumber,
     .default_text = "0.02",
     .help = "Metres a mixed pixel's range lies off both surfaces at least",
     .min = 0.001,
     .max = 10},
    {.name = "ratio",
     .type = ParameterType::kNumber,
     .default_text = "3",
     .help = "Times each surface's own step from cell to cell that the range jump exceeds",
     .min = 1,
     .max = 100},
};

Result<std::unique_ptr<Visitor>> MakeMixedPixelVisitor(const ParameterValues& values) {
  MixedPixelOptions options;
  options.min_gap = values.Number("min_gap");
  options.ratio = values.Number("ratio");
  return std::unique_ptr<Visitor>(std::make_unique<MixedPixelVisitor>(options));
}

// "N points flagged mixed (x % of P)" of a scan's finished `mixed` layer.
Result<std::string> CountFlagged(ScanReader& reader, const LayerInfo& layer) {
  const TileGrid& grid = reader.grid();
  std::uint64_t flagged = 0, total = 0;
  for (std::uint32_t t = 0; t < grid.tile_count(); ++t) {
    const TileCoord coord{static_cast<std::uint16_t>(t / grid.tile_cols()),
                          static_cast<std::uint16_t>(t % grid.tile_cols())};
    ASBUILT_ASSIGN_OR_RETURN(const std::optional<PointTile> points, reader.ReadPoints(coord));
    if (!points) continue;
    ASBUILT_ASSIGN_OR_RETURN(
        const LayerTile tile,
        reader.ReadValues(layer, coord, static_cast<std::uint32_t>(points->size())));
    ASBUILT_ASSIGN_OR_RETURN(const auto* values, Uint8Channel(tile, channels::kFlags, 1));
    for (const std::uint8_t f : *values)
      flagged += (f & kFlagMixedPixel) != 0;
    total += values->size();
  }
  char line[128];
  std::snprintf(line, sizeof line, "%llu points flagged mixed (%.3f %% of %llu)",
                static_cast<unsigned long long>(flagged),
                total > 0 ? 100.0 * double(flagged) / double(total) : 0.0,
                static_cast<unsigned long long>(total));
  return std::string(line);
}

constexpr VisitorEntry kMixedEntry{
    "mixed",
    "mixed pixels at silhouettes flagged (a range between a near and a far neighbour along the "
    "lattice, seed 000 4.1); writes layer `mixed`",
    kMixedParameters, MakeMixedPixelVisitor, CountFlagged};

}  // namespace

const VisitorEntry& MixedPixelVisitorEntry() {
  return kMixedEntry;
}

}  // namespace asbuilt
