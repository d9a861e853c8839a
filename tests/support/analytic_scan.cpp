#include "tests/support/analytic_scan.hpp"

#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <stdexcept>

#include "engine/ingest/ingest.hpp"
#include "engine/tiles/scan_reader.hpp"
#include "engine/tiles/well_known_layers.hpp"
#include "index/tile_grid.hpp"
#include "storage/point_tile.hpp"
#include "tests/support/ptx_fixture.hpp"

namespace asbuilt::testing {
namespace {

constexpr double kFloorZ = -1.5, kWallRadius = 6.0;
constexpr double kPipeX = -3.0, kPipeRadius = 0.4, kPipeHalfLength = 2.5;

// Nearest hit along unit direction d: range and surface.
std::pair<double, int> Cast(const std::array<double, 3>& d) {
  double best = INFINITY;
  int surface = kNoSurface;
  if (d[2] < 0) {
    best = kFloorZ / d[2];
    surface = kFloor;
  }
  const double horizontal = std::hypot(d[0], d[1]);
  if (horizontal > 0 && kWallRadius / horizontal < best) {
    best = kWallRadius / horizontal;
    surface = kWall;
  }
  // Pipe: (t·dx − X)² + (t·dz)² = R², |t·dy| ≤ half length.
  const double a = d[0] * d[0] + d[2] * d[2];
  const double b = -2 * kPipeX * d[0];
  const double c = kPipeX * kPipeX - kPipeRadius * kPipeRadius;
  const double disc = b * b - 4 * a * c;
  if (a > 0 && disc >= 0) {
    const double t = (-b - std::sqrt(disc)) / (2 * a);
    if (t > 0 && t < best && std::abs(t * d[1]) <= kPipeHalfLength) {
      best = t;
      surface = kPipe;
    }
  }
  return {best, surface};
}

}  // namespace

std::vector<AnalyticCell> MakeAnalyticScan(const AnalyticScanSpec& spec) {
  std::mt19937_64 rng(spec.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const std::uint32_t columns = spec.columns, rows = spec.rows;
  std::vector<AnalyticCell> cells(std::size_t{columns} * rows);
  std::vector<std::array<double, 3>> directions(cells.size());
  std::vector<double> ranges(cells.size());
  for (std::uint32_t c = 0; c < columns; ++c) {
    const double azimuth = -std::numbers::pi + 2 * std::numbers::pi * (c + 0.5) / columns;
    for (std::uint32_t r = 0; r < rows; ++r) {
      const double zenith =
          spec.zenith_min + (spec.zenith_max - spec.zenith_min) * (r + 0.5) / rows;
      const std::array<double, 3> d{std::cos(azimuth) * std::sin(zenith),
                                    std::sin(azimuth) * std::sin(zenith), std::cos(zenith)};
      const auto [range, surface] = Cast(d);
      const std::size_t i = std::size_t{c} * rows + r;
      directions[i] = d;
      ranges[i] = range;
      cells[i].surface = surface;
      cells[i].returned = surface != kNoSurface;
      for (int k = 0; k < 3; ++k)
        cells[i].truth[k] = range * d[k];
    }
  }
  for (std::uint32_t c = 0; c < columns; ++c)
    for (std::uint32_t r = 0; r < rows; ++r) {
      const std::size_t i = std::size_t{c} * rows + r;
      AnalyticCell& cell = cells[i];
      if (!cell.returned) continue;
      double range = ranges[i];
      // Depth edge: a 4-neighbour (azimuth wraps) on another surface more than 0.5 m away (the
      // pipe's silhouette; the crease where the wall meets the floor is continuous).
      double gap = 0;
      const std::size_t neighbours[4] = {std::size_t{(c + 1) % columns} * rows + r,
                                         std::size_t{(c + columns - 1) % columns} * rows + r,
                                         r > 0 ? i - 1 : i, r + 1 < rows ? i + 1 : i};
      for (std::size_t n : neighbours)
        if (cells[n].returned && cells[n].surface != cell.surface &&
            std::abs(ranges[n] - ranges[i]) > std::abs(gap))
          gap = ranges[n] - ranges[i];
      const double draw = unit(rng), weight = unit(rng), uniform = unit(rng), noise = gauss(rng);
      if (std::abs(gap) > 0.5 && draw < spec.mixed_probability) {
        cell.mixed = true;
        range += weight * gap;
      } else if (draw < spec.outlier_probability) {
        cell.outlier = true;
        range = 0.6 + 9.4 * uniform;
      }
      if (!cell.outlier) range += spec.noise * noise;
      for (int k = 0; k < 3; ++k)
        cell.measured[k] = range * directions[i][k];
    }
  return cells;
}

void IngestAnalyticScan(const std::string& ptx, const std::string& archive,
                        const AnalyticScanSpec& spec, const std::vector<AnalyticCell>& cells,
                        std::uint32_t tile) {
  PtxScanSpec ptx_spec;
  ptx_spec.columns = spec.columns;
  ptx_spec.rows = spec.rows;
  std::vector<PtxPoint> points(cells.size());
  for (std::size_t i = 0; i < cells.size(); ++i) {
    points[i].returned = cells[i].returned;
    points[i].x = cells[i].measured[0];
    points[i].y = cells[i].measured[1];
    points[i].z = cells[i].measured[2];
    points[i].intensity = 0.5f;
  }
  {
    std::ofstream out(ptx, std::ios::binary);
    out << PtxText(ptx_spec, points);
    if (!out) throw std::runtime_error("cannot write " + ptx);
  }
  IngestOptions options;
  options.archive = archive;
  options.files = {ptx};
  options.tile_size = tile;
  options.progress = ProgressMode::kNone;
  options.memory_bytes = 64u << 20;
  auto report = Ingest(options, nullptr);
  if (!report.ok()) throw std::runtime_error(report.status().ToString());
}

double DistanceToSurfaces(const std::array<double, 3>& p) {
  const double floor = std::abs(p[2] - kFloorZ);
  const double wall = std::abs(std::hypot(p[0], p[1]) - kWallRadius);
  double pipe = INFINITY;
  if (std::abs(p[1]) <= kPipeHalfLength)
    pipe = std::abs(std::hypot(p[0] - kPipeX, p[2]) - kPipeRadius);
  return std::min({floor, wall, pipe});
}

std::array<double, 3> TrueNormal(int surface, const std::array<double, 3>& p) {
  if (surface == kFloor) return {0, 0, 1};
  if (surface == kWall) {
    const double h = std::hypot(p[0], p[1]);
    return {-p[0] / h, -p[1] / h, 0};
  }
  const double h = std::hypot(p[0] - kPipeX, p[2]);
  return {(p[0] - kPipeX) / h, 0, p[2] / h};
}

LayerCells ReadLayerCells(const std::string& archive, std::string_view layer_name,
                          std::string_view channel) {
  auto store = std::move(OpenArchive(archive, {.read_only = true}).value());
  const ScanInfo scan = ReadScans(*store).value().at(0);
  auto reader = std::move(ScanReader::Open(*store, scan, {}).value());
  const auto layer_info = reader->FindLayer(layer_name).value();
  if (!layer_info) throw std::runtime_error("no layer " + std::string(layer_name));
  const TileGrid& grid = reader->grid();
  LayerCells out;
  const std::size_t cells = std::size_t{scan.columns} * scan.rows;
  out.present.assign(cells, false);
  out.points.resize(cells);
  out.point_flags.resize(cells);
  out.flags.resize(cells);
  for (std::uint16_t tr = 0; tr < grid.tile_rows(); ++tr)
    for (std::uint16_t tc = 0; tc < grid.tile_cols(); ++tc) {
      const std::optional<PointTile> points = reader->ReadPoints({tr, tc}).value();
      if (!points) continue;
      const LayerTile layer =
          reader->ReadValues(*layer_info, {tr, tc}, static_cast<std::uint32_t>(points->size()))
              .value();
      const LayerChannel* values = layer.Find(channel);
      if (!values) throw std::runtime_error("missing channel " + std::string(channel));
      out.components = values->components;
      if (out.values.empty()) out.values.assign(cells * out.components, 0.0f);
      // Any element type, as float (labels are uint32).
      const std::vector<float> floats = std::visit(
          [](const auto& v) { return std::vector<float>(v.begin(), v.end()); }, values->values);
      const LayerChannel* flags = layer.Find(channels::kFlags);
      for (std::size_t i = 0; i < points->size(); ++i) {
        const CellCoord cell = grid.CellAt({tr, tc}, points->cells[i]);
        const std::size_t at = std::size_t{cell.column} * scan.rows + cell.row;
        out.present[at] = true;
        out.points[at] = points->Position(i);
        out.point_flags[at] = points->flags[i];
        for (std::uint32_t k = 0; k < out.components; ++k)
          out.values[at * out.components + k] = floats[i * out.components + k];
        if (flags) out.flags[at] = std::get<std::vector<std::uint8_t>>(flags->values)[i];
      }
    }
  return out;
}

}  // namespace asbuilt::testing
