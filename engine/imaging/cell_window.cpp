#include "engine/imaging/cell_window.hpp"

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "engine/tiles/layer_writer.hpp"
#include "engine/tiles/tile_decode.hpp"
#include "engine/tiles/well_known_layers.hpp"
#include "storage/layer_tile.hpp"

namespace asbuilt {

struct CellWindow::Slot {
  std::uint32_t width = 0, height = 0;
  std::vector<std::vector<float>> channels;  // per channel: cells × components
  PointTile points;                          // when keep_points
  std::vector<std::int32_t> index;           // cell → point, −1 without a return (keep_points)
  std::uint64_t bytes = 0;
};

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// ln(I), I = q/65535 ∈ (0, 1], with q = 0 read as the smallest step: a table of the 65536 values,
// built once, instead of a logarithm per point.
float LogIntensity(std::uint16_t q) {
  static const std::vector<float> table = [] {
    std::vector<float> t(65536);
    for (std::size_t i = 0; i < t.size(); ++i)
      t[i] = static_cast<float>(std::log(std::max<double>(static_cast<double>(i), 1.0) / 65535.0));
    return t;
  }();
  return table[q];
}

}  // namespace

int ChannelComponents(CellChannel channel) {
  return channel == CellChannel::kNormal || channel == CellChannel::kPosition ||
                 channel == CellChannel::kColour
             ? 3
             : 1;
}

Result<Sampling> ParseSampling(std::string_view name) {
  if (name == "nearest") return Sampling::kNearest;
  if (name == "bilinear") return Sampling::kBilinear;
  return Status::InvalidArgument("sampling '" + std::string(name) + "' is not nearest or bilinear");
}

CellWindow::CellWindow(std::unique_ptr<ScanReader> reader, CellWindowOptions options)
    : scan_(reader->scan()),
      options_(std::move(options)),
      grid_(reader->grid()),
      reader_(std::move(reader)) {}

CellWindow::~CellWindow() = default;

Result<std::unique_ptr<CellWindow>> CellWindow::Open(const TileStore& store, const ScanInfo& scan,
                                                     CellWindowOptions options) {
  if (options.surface_guard && std::find(options.channels.begin(), options.channels.end(),
                                         CellChannel::kRange) == options.channels.end())
    options.channels.push_back(CellChannel::kRange);
  ASBUILT_ASSIGN_OR_RETURN(std::unique_ptr<ScanReader> reader,
                           ScanReader::Open(store, scan, {.recent = 0}));
  bool needs_normals = false;
  for (CellChannel c : options.channels)
    needs_normals |= c == CellChannel::kNormal || c == CellChannel::kConfidence;
  LayerInfo normals;
  if (needs_normals) {
    ASBUILT_ASSIGN_OR_RETURN(normals, reader->RequireLayer(layers::kNormals, LayerKind::kValues,
                                                           "run asbuilt normals first"));
  }
  const bool needs_labels = std::find(options.channels.begin(), options.channels.end(),
                                      CellChannel::kLabel) != options.channels.end();
  LayerInfo labels;
  if (needs_labels) {
    ASBUILT_ASSIGN_OR_RETURN(labels, reader->RequireLayer(layers::kLabels, LayerKind::kValues,
                                                          "run asbuilt detect first"));
    // detect writes the layer whole after its global pass; an incomplete one is not to be read.
    ASBUILT_ASSIGN_OR_RETURN(const bool complete,
                             LayerComplete(reader->snapshot(), scan, layers::kLabels, "detect"));
    if (!complete)
      return Status::BadInput("scan " + std::to_string(scan.id) +
                              ": layer 'labels' was not written to the end; rerun "
                              "asbuilt detect");
  }
  std::unique_ptr<CellWindow> window(new CellWindow(std::move(reader), std::move(options)));
  window->needs_normals_ = needs_normals;
  window->normals_layer_ = normals;
  window->needs_labels_ = needs_labels;
  window->labels_layer_ = labels;
  const auto range = std::find(window->options_.channels.begin(), window->options_.channels.end(),
                               CellChannel::kRange);
  window->has_range_ = range != window->options_.channels.end();
  window->range_channel_ = static_cast<std::size_t>(range - window->options_.channels.begin());
  if (auto lattice = ScanLattice::FromScan(scan); lattice.ok()) window->lattice_ = *lattice;
  return window;
}

std::size_t CellWindow::channel_index(CellChannel channel) const {
  const auto it = std::find(options_.channels.begin(), options_.channels.end(), channel);
  assert(it != options_.channels.end());
  return static_cast<std::size_t>(it - options_.channels.begin());
}

Status CellWindow::KeepTileRows(std::uint32_t first, std::uint32_t last) {
  std::vector<TileCoord> tiles;
  last = std::min<std::uint32_t>(last, grid_.tile_rows() - 1u);
  for (std::uint32_t r = first; r <= last; ++r)
    for (std::uint32_t c = 0; c < grid_.tile_cols(); ++c)
      tiles.push_back({static_cast<std::uint16_t>(r), static_cast<std::uint16_t>(c)});
  return Keep(tiles);
}

Status CellWindow::Keep(std::span<const TileCoord> tiles) {
  if (tiles.empty()) {
    rows_.clear();
    resident_bytes_ = 0;
    return Status::Ok();
  }
  std::uint32_t lo = tiles[0].row, hi = tiles[0].row;
  for (const TileCoord& t : tiles) {
    lo = std::min<std::uint32_t>(lo, t.row);
    hi = std::max<std::uint32_t>(hi, t.row);
  }
  std::vector<std::vector<std::unique_ptr<Slot>>> next(hi - lo + 1);
  for (auto& row : next)
    row.resize(grid_.tile_cols());
  std::vector<TileCoord> missing;
  for (const TileCoord& t : tiles) {
    auto& target = next[t.row - lo][t.col];
    if (target) continue;
    if (t.row >= first_row_ && t.row < first_row_ + rows_.size() &&
        rows_[t.row - first_row_][t.col])
      target = std::move(rows_[t.row - first_row_][t.col]);
    else if (std::find(missing.begin(), missing.end(), t) == missing.end())
      missing.push_back(t);
  }
  rows_ = std::move(next);
  first_row_ = lo;
  resident_bytes_ = 0;
  for (const auto& row : rows_)
    for (const auto& slot : row)
      if (slot) resident_bytes_ += slot->bytes;
  if (missing.empty()) return Status::Ok();

  std::size_t per_cell = 0;
  for (CellChannel c : options_.channels)
    per_cell += 4u * static_cast<std::size_t>(ChannelComponents(c));
  if (options_.keep_points) per_cell += 28;
  std::uint64_t incoming = 0;
  for (const TileCoord& t : missing)
    incoming += std::uint64_t{grid_.TileWidth(t)} * grid_.TileHeight(t) * per_cell;
  if (resident_bytes_ + incoming > options_.budget_bytes)
    return Status::Unsupported("sampling needs " +
                               std::to_string((resident_bytes_ + incoming) >> 20) +
                               " MiB of decoded tiles at once, more than the memory budget of " +
                               std::to_string(options_.budget_bytes >> 20) +
                               " MiB (raise --memory or render a smaller view)");

  // LMDB reads stay on this thread (a snapshot is used by one thread at a time); the spans stay
  // valid while the snapshot lives. Decoding and densifying run in parallel.
  std::vector<std::optional<std::span<const std::uint8_t>>> blobs(missing.size()),
      layer_blobs(missing.size()), label_blobs(missing.size());
  for (std::size_t i = 0; i < missing.size(); ++i) {
    ASBUILT_ASSIGN_OR_RETURN(blobs[i], reader_->Blob(kPointsLayer, missing[i]));
    if (needs_normals_ && blobs[i]) {
      ASBUILT_ASSIGN_OR_RETURN(layer_blobs[i], reader_->Blob(normals_layer_.id, missing[i]));
      if (!layer_blobs[i])
        return Status::NotFound(
            "layer 'normals' has no " +
            DescribeTileKey({scan_.id, normals_layer_.id, missing[i].row, missing[i].col}) +
            " (run asbuilt normals --scan " + std::to_string(scan_.id) + ")");
    }
    if (needs_labels_ && blobs[i]) {
      ASBUILT_ASSIGN_OR_RETURN(label_blobs[i], reader_->Blob(labels_layer_.id, missing[i]));
      if (!label_blobs[i])
        return Status::NotFound(
            "layer 'labels' has no " +
            DescribeTileKey({scan_.id, labels_layer_.id, missing[i].row, missing[i].col}) +
            " (rerun asbuilt detect --scan " + std::to_string(scan_.id) + ")");
    }
  }
  std::vector<std::unique_ptr<Slot>> loaded(missing.size());
  std::vector<Status> failures(missing.size());
  const auto build = [&](std::size_t i) {
    const TileCoord t = missing[i];
    auto slot = std::make_unique<Slot>();
    slot->width = grid_.TileWidth(t);
    slot->height = grid_.TileHeight(t);
    const std::size_t cells = std::size_t{slot->width} * slot->height;
    for (CellChannel c : options_.channels)
      slot->channels.emplace_back(cells * static_cast<std::size_t>(ChannelComponents(c)), kNaN);
    if (options_.keep_points) slot->index.assign(cells, -1);
    if (blobs[i]) {  // a tile with no returns at all is not stored
      auto tile = DecodePointsAt(*blobs[i], {scan_.id, kPointsLayer, t.row, t.col}, grid_);
      if (!tile.ok()) {
        failures[i] = tile.status();
        return;
      }
      const float* normal = nullptr;
      const float* confidence = nullptr;
      LayerTile layer;
      if (needs_normals_) {
        auto decoded = DecodeValuesAt(*layer_blobs[i], {scan_.id, normals_layer_.id, t.row, t.col},
                                      grid_, static_cast<std::uint32_t>(tile->size()));
        if (!decoded.ok()) {
          failures[i] = decoded.status();
          return;
        }
        layer = std::move(decoded).value();
        auto n = FloatChannel(layer, channels::kNormal, 3);
        auto k = FloatChannel(layer, channels::kConfidence, 1);
        if (!n.ok() || !k.ok()) {
          failures[i] = n.ok() ? k.status() : n.status();
          return;
        }
        normal = (*n)->data();
        confidence = (*k)->data();
      }
      const std::uint32_t* label = nullptr;
      LayerTile label_layer;
      if (needs_labels_) {
        auto decoded = DecodeValuesAt(*label_blobs[i], {scan_.id, labels_layer_.id, t.row, t.col},
                                      grid_, static_cast<std::uint32_t>(tile->size()));
        if (!decoded.ok()) {
          failures[i] = decoded.status();
          return;
        }
        label_layer = std::move(decoded).value();
        auto l = Uint32Channel(label_layer, channels::kPrimitive, 1);
        if (!l.ok()) {
          failures[i] = l.status();
          return;
        }
        label = (*l)->data();
      }
      // Channel by channel, so each loop is a plain scatter the compiler can keep tight; each
      // backwards, so that a cell ends up with its first (nearest) point, not one stacked behind.
      const std::size_t count = tile->size();
      const std::uint32_t* at = tile->cells.data();
      for (std::size_t ch = 0; ch < options_.channels.size(); ++ch) {
        float* out = slot->channels[ch].data();
        switch (options_.channels[ch]) {
          case CellChannel::kLogIntensity:
            for (std::size_t p = count; p-- > 0;)
              out[at[p]] = LogIntensity(tile->intensity[p]);
            break;
          case CellChannel::kRange:
            for (std::size_t p = count; p-- > 0;) {
              if (!tile->range.empty()) {
                out[at[p]] = tile->range[p];
                continue;
              }
              const auto q = tile->Position(p);
              out[at[p]] = static_cast<float>(std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]));
            }
            break;
          case CellChannel::kNormal:
            for (std::size_t p = count; p-- > 0;)
              if (normal[3 * p] != 0 || normal[3 * p + 1] != 0 || normal[3 * p + 2] != 0)
                std::copy(normal + 3 * p, normal + 3 * p + 3, out + 3 * std::size_t{at[p]});
            break;
          case CellChannel::kConfidence:
            for (std::size_t p = count; p-- > 0;)
              out[at[p]] = confidence[p];
            break;
          case CellChannel::kPosition:
            for (std::size_t p = count; p-- > 0;) {
              const auto q = tile->Position(p);
              for (std::size_t k = 0; k < 3; ++k)
                out[3 * std::size_t{at[p]} + k] = static_cast<float>(q[k]);
            }
            break;
          case CellChannel::kLabel:
            for (std::size_t p = count; p-- > 0;)
              out[at[p]] = static_cast<float>(label[p]);
            break;
          case CellChannel::kColour:
            if (tile->rgb.empty()) break;
            for (std::size_t p = count; p-- > 0;)
              for (std::size_t k = 0; k < 3; ++k)
                out[3 * std::size_t{at[p]} + k] = tile->rgb[3 * p + k];
            break;
        }
      }
      if (options_.keep_points)
        for (std::size_t p = count; p-- > 0;)
          slot->index[at[p]] = static_cast<std::int32_t>(p);
      if (options_.keep_points) slot->points = std::move(tile).value();
    }
    slot->bytes = cells * per_cell;
    loaded[i] = std::move(slot);
  };
  const int threads =
      options_.threads ? static_cast<int>(options_.threads) : oneapi::tbb::task_arena::automatic;
  oneapi::tbb::task_arena arena(threads);
  arena.execute([&] {
    oneapi::tbb::parallel_for(std::size_t{0}, missing.size(), [&](std::size_t i) { build(i); });
  });
  for (const Status& failure : failures)
    if (!failure.ok()) return failure;
  for (std::size_t i = 0; i < missing.size(); ++i) {
    resident_bytes_ += loaded[i]->bytes;
    rows_[missing[i].row - first_row_][missing[i].col] = std::move(loaded[i]);
  }
  tiles_read_ += missing.size();
  peak_bytes_ = std::max(peak_bytes_, resident_bytes_);
  return Status::Ok();
}

const CellWindow::Slot* CellWindow::SlotOf(std::uint32_t tile_row, std::uint32_t tile_col) const {
  if (tile_row < first_row_ || tile_row >= first_row_ + rows_.size()) return nullptr;
  return rows_[tile_row - first_row_][tile_col].get();
}

const float* CellWindow::Values(CellCoord cell, std::size_t channel) const {
  const std::uint32_t t = grid_.tile_size();
  const Slot* slot = SlotOf(cell.row / t, cell.column / t);
  assert(slot && "CellWindow::Values on a tile that is not resident");
  const std::size_t index = std::size_t{cell.row % t} * slot->width + cell.column % t;
  const float* v = slot->channels[channel].data() +
                   index * static_cast<std::size_t>(ChannelComponents(options_.channels[channel]));
  return std::isnan(v[0]) ? nullptr : v;
}

const float* CellWindow::RowValues(std::uint32_t row, std::uint32_t tile_col,
                                   std::size_t channel) const {
  const std::uint32_t t = grid_.tile_size();
  const Slot* slot = SlotOf(row / t, tile_col);
  if (!slot) return nullptr;
  return slot->channels[channel].data() +
         std::size_t{row % t} * slot->width *
             static_cast<std::size_t>(ChannelComponents(options_.channels[channel]));
}

std::optional<CellPoint> CellWindow::Point(CellCoord cell) const {
  assert(options_.keep_points);
  const std::uint32_t t = grid_.tile_size();
  const Slot* slot = SlotOf(cell.row / t, cell.column / t);
  assert(slot && "CellWindow::Point on a tile that is not resident");
  const std::int32_t i = slot->index[std::size_t{cell.row % t} * slot->width + cell.column % t];
  if (i < 0) return std::nullopt;
  const std::size_t p = static_cast<std::size_t>(i);
  CellPoint point;
  point.cell = cell;
  const auto position = slot->points.Position(p);
  point.position = {position[0], position[1], position[2]};
  point.range = slot->points.range.empty()
                    ? std::sqrt(position[0] * position[0] + position[1] * position[1] +
                                position[2] * position[2])
                    : double{slot->points.range[p]};
  point.intensity = static_cast<float>(slot->points.intensity[p]) / 65535.0f;
  point.flags = slot->points.flags[p];
  return point;
}

namespace {

// The integer cell with the azimuth wrap, or none outside the grid.
std::optional<CellCoord> WrappedCell(const TileGrid& grid, std::int64_t column, std::int64_t row) {
  if (row < 0 || row >= std::int64_t{grid.rows()}) return std::nullopt;
  const std::int64_t n = grid.columns();
  if (grid.azimuth_wraps()) {
    column %= n;
    if (column < 0) column += n;
  } else if (column < 0 || column >= n) {
    return std::nullopt;
  }
  return CellCoord{static_cast<std::uint32_t>(column), static_cast<std::uint32_t>(row)};
}

}  // namespace

void CellWindow::TilesFor(CellPos cell, Sampling sampling, std::vector<TileCoord>& tiles) const {
  if (!std::isfinite(cell.column) || !std::isfinite(cell.row)) return;
  const auto add = [&](std::int64_t c, std::int64_t r) {
    if (const auto coord = WrappedCell(grid_, c, r)) tiles.push_back(grid_.TileOf(*coord));
  };
  if (sampling == Sampling::kNearest) {
    add(static_cast<std::int64_t>(std::floor(cell.column + 0.5)),
        static_cast<std::int64_t>(std::floor(cell.row + 0.5)));
    return;
  }
  const auto c0 = static_cast<std::int64_t>(std::floor(cell.column));
  const auto r0 = static_cast<std::int64_t>(std::floor(cell.row));
  add(c0, r0);
  add(c0 + 1, r0);
  add(c0, r0 + 1);
  add(c0 + 1, r0 + 1);
}

bool CellWindow::Sample(CellPos cell, Sampling sampling, std::size_t channel, float* out) const {
  if (!std::isfinite(cell.column) || !std::isfinite(cell.row)) return false;
  const auto nearest = WrappedCell(grid_, static_cast<std::int64_t>(std::floor(cell.column + 0.5)),
                                   static_cast<std::int64_t>(std::floor(cell.row + 0.5)));
  if (!nearest) return false;
  const int components = ChannelComponents(options_.channels[channel]);
  const float* centre = Values(*nearest, channel);
  if (!centre) return false;
  if (sampling == Sampling::kNearest) {
    std::copy(centre, centre + components, out);
    return true;
  }
  const float* centre_range_value = has_range_ ? Values(*nearest, range_channel_) : nullptr;
  const double centre_range = centre_range_value ? *centre_range_value : 0;
  const double tolerance = std::max(0.05, 0.02 * centre_range);
  const double c0 = std::floor(cell.column), r0 = std::floor(cell.row);
  const double fx = cell.column - c0, fy = cell.row - r0;
  double sum[3] = {0, 0, 0}, weight = 0;
  for (int dy = 0; dy < 2; ++dy) {
    for (int dx = 0; dx < 2; ++dx) {
      const double w = (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy);
      if (w <= 0) continue;
      const auto coord = WrappedCell(grid_, static_cast<std::int64_t>(c0) + dx,
                                     static_cast<std::int64_t>(r0) + dy);
      if (!coord) continue;
      const float* v = Values(*coord, channel);
      if (!v) continue;
      if (centre_range_value) {  // the surface test (CellWindowOptions::surface_guard)
        const float* range = Values(*coord, range_channel_);
        if (!range || std::abs(*range - centre_range) > tolerance) continue;
      }
      for (int k = 0; k < components; ++k)
        sum[k] += w * v[k];
      weight += w;
    }
  }
  if (!(weight > 0)) {  // the nearest cell always qualifies; guard against rounding anyway
    std::copy(centre, centre + components, out);
    return true;
  }
  for (int k = 0; k < components; ++k)
    out[k] = static_cast<float>(sum[k] / weight);
  return true;
}

}  // namespace asbuilt
