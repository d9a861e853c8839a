#include "engine/imaging/cell_window.hpp"

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "engine/tiles/decoded_points.hpp"
#include "engine/tiles/layer_writer.hpp"
#include "engine/tiles/tile_decode.hpp"
#include "engine/tiles/well_known_layers.hpp"
#include "storage/layer_tile.hpp"

namespace asbuilt {

// A resident tile: its dense channels (parallel to the window's channels; shared with the cache
// when there is one) and its decoded points (keep_points; null for a tile without returns).
struct CellWindow::Slot {
  std::uint32_t width = 0, height = 0;
  std::vector<std::shared_ptr<const std::vector<float>>> channels;  // cells × components each
  std::shared_ptr<const DecodedPoints> points;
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

// A channel kept in a value layer: the layer, the layer's channel, its components and type, and
// the command that writes it. whole_or_nothing: the producer writes the layer in one pass after a
// global step (detect's labels), so a partial layer is not to be read; a resumable producer's
// missing tiles are read as no value.
struct LayerChannelSource {
  CellChannel channel;
  std::string_view layer, layer_channel;
  int components;
  bool uint32;
  std::string_view command;
  bool whole_or_nothing;
};

constexpr LayerChannelSource kLayerChannels[] = {
    {CellChannel::kNormal, layers::kNormals, channels::kNormal, 3, false, "normals", false},
    {CellChannel::kConfidence, layers::kNormals, channels::kConfidence, 1, false, "normals", false},
    {CellChannel::kLabel, layers::kLabels, channels::kPrimitive, 1, true, "detect", true},
    {CellChannel::kDistance, layers::kDistance, channels::kDistance, 1, false, "distance", false},
    {CellChannel::kRegion, layers::kRegions, channels::kRegion, 1, true, "segment", true},
};

const LayerChannelSource* SourceOf(CellChannel channel) {
  for (const LayerChannelSource& source : kLayerChannels)
    if (source.channel == channel) return &source;
  return nullptr;
}

// A tile's decoded cells in the shared cache: each channel some window built (by CellChannel),
// and the points once a window kept them. Immutable: a window that builds more channels of a
// tile caches a new entry sharing the arrays of the old.
class CellTileEntry final : public CachedTile {
 public:
  std::array<std::shared_ptr<const std::vector<float>>, kCellChannelCount> channels;
  bool has_points = false;  // points built (null: the tile has no returns)
  std::shared_ptr<const DecodedPoints> points;
  std::size_t MemoryBytes() const override {
    std::size_t bytes = sizeof(*this);
    for (const auto& c : channels)
      if (c) bytes += c->capacity() * sizeof(float);
    return bytes + (points ? points->MemoryBytes() : 0);
  }
};

std::size_t ChannelSlot(CellChannel channel) {
  return static_cast<std::size_t>(channel);
}

}  // namespace

struct CellWindow::OpenLayer {
  const LayerChannelSource* source = nullptr;
  LayerInfo info;
};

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
  std::vector<OpenLayer> layers;
  for (const CellChannel c : options.channels) {
    const LayerChannelSource* source = SourceOf(c);
    if (!source) continue;
    const bool open = std::any_of(layers.begin(), layers.end(), [&](const OpenLayer& l) {
      return l.source->layer == source->layer;
    });
    if (open) continue;
    ASBUILT_ASSIGN_OR_RETURN(
        const LayerInfo info,
        reader->RequireLayer(source->layer, LayerKind::kValues,
                             "run asbuilt " + std::string(source->command) + " first"));
    if (source->whole_or_nothing) {
      ASBUILT_ASSIGN_OR_RETURN(const bool complete, LayerComplete(reader->snapshot(), scan,
                                                                  source->layer, source->command));
      if (!complete)
        return Status::BadInput(
            "scan " + std::to_string(scan.id) + ": layer '" + std::string(source->layer) +
            "' was not written to the end; rerun asbuilt " + std::string(source->command));
    }
    layers.push_back({source, info});
  }
  std::unique_ptr<CellWindow> window(new CellWindow(std::move(reader), std::move(options)));
  window->layers_ = std::move(layers);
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

  // The shared cache's entries; a tile whose entry holds all this window builds is not decoded.
  std::vector<TileHandle> entries(missing.size());
  std::vector<TileCoord> decode;
  std::vector<TileHandle> decode_entries;
  for (std::size_t i = 0; i < missing.size(); ++i) {
    const TileCoord t = missing[i];
    std::unique_ptr<Slot> slot;
    if (options_.shared_cache) {
      entries[i] =
          options_.shared_cache->Find({scan_.id, kPointsLayer, t.row, t.col}, kCellWindowForm);
      slot = SlotFromEntry(t, entries[i].get(), per_cell);
    }
    if (slot) {
      resident_bytes_ += slot->bytes;
      rows_[t.row - first_row_][t.col] = std::move(slot);
      ++tiles_from_cache_;
    } else {
      decode.push_back(t);
      decode_entries.push_back(std::move(entries[i]));
    }
  }
  std::vector<std::unique_ptr<Slot>> loaded;
  ASBUILT_RETURN_IF_ERROR(Decode(decode, decode_entries, per_cell, loaded));
  for (std::size_t i = 0; i < decode.size(); ++i) {
    resident_bytes_ += loaded[i]->bytes;
    rows_[decode[i].row - first_row_][decode[i].col] = std::move(loaded[i]);
  }
  tiles_read_ += missing.size();
  peak_bytes_ = std::max(peak_bytes_, resident_bytes_);
  return Status::Ok();
}

std::unique_ptr<CellWindow::Slot> CellWindow::SlotFromEntry(TileCoord t, const CachedTile* cached,
                                                            std::size_t per_cell) const {
  const auto* entry = static_cast<const CellTileEntry*>(cached);
  if (!entry || (options_.keep_points && !entry->has_points)) return nullptr;
  auto slot = std::make_unique<Slot>();
  for (const CellChannel c : options_.channels) {
    if (!entry->channels[ChannelSlot(c)]) return nullptr;
    slot->channels.push_back(entry->channels[ChannelSlot(c)]);
  }
  slot->width = grid_.TileWidth(t);
  slot->height = grid_.TileHeight(t);
  if (options_.keep_points) slot->points = entry->points;
  slot->bytes = std::size_t{slot->width} * slot->height * per_cell;
  return slot;
}

Status CellWindow::Decode(std::span<const TileCoord> missing, std::span<const TileHandle> entries,
                          std::size_t per_cell, std::vector<std::unique_ptr<Slot>>& loaded) {
  loaded.clear();
  loaded.resize(missing.size());
  if (missing.empty()) return Status::Ok();
  // LMDB reads stay on this thread (a snapshot is used by one thread at a time); the spans stay
  // valid while the snapshot lives. Decoding and densifying run in parallel.
  std::vector<std::optional<std::span<const std::uint8_t>>> blobs(missing.size());
  // layer_blobs[l][i]: layers_[l]'s tile missing[i].
  std::vector<std::vector<std::optional<std::span<const std::uint8_t>>>> layer_blobs(
      layers_.size(), std::vector<std::optional<std::span<const std::uint8_t>>>(missing.size()));
  for (std::size_t i = 0; i < missing.size(); ++i) {
    ASBUILT_ASSIGN_OR_RETURN(blobs[i], reader_->Blob(kPointsLayer, missing[i]));
    if (!blobs[i]) continue;
    for (std::size_t l = 0; l < layers_.size(); ++l) {
      const OpenLayer& layer = layers_[l];
      ASBUILT_ASSIGN_OR_RETURN(layer_blobs[l][i], reader_->Blob(layer.info.id, missing[i]));
      if (!layer_blobs[l][i])
        return Status::NotFound(
            "layer '" + std::string(layer.source->layer) + "' has no " +
            DescribeTileKey({scan_.id, layer.info.id, missing[i].row, missing[i].col}) +
            " (rerun asbuilt " + std::string(layer.source->command) + " --scan " +
            std::to_string(scan_.id) + ")");
    }
  }
  std::vector<Status> failures(missing.size());
  const auto build = [&](std::size_t i) {
    std::vector<std::optional<std::span<const std::uint8_t>>> layers(layers_.size());
    for (std::size_t l = 0; l < layers_.size(); ++l)
      layers[l] = layer_blobs[l][i];
    auto slot = BuildSlot(missing[i], blobs[i], layers,
                          static_cast<const CellTileEntry*>(entries[i].get()), per_cell);
    if (slot.ok())
      loaded[i] = std::move(slot).value();
    else
      failures[i] = slot.status();
  };
  const int threads =
      options_.threads ? static_cast<int>(options_.threads) : oneapi::tbb::task_arena::automatic;
  oneapi::tbb::task_arena arena(threads);
  arena.execute([&] {
    oneapi::tbb::parallel_for(std::size_t{0}, missing.size(), [&](std::size_t i) { build(i); });
  });
  for (const Status& failure : failures)
    if (!failure.ok()) return failure;
  if (options_.shared_cache) {
    const std::uint64_t txn = reader_->snapshot().txn_id();
    for (std::size_t i = 0; i < missing.size(); ++i) {
      // What the old entry held, and what this window built.
      auto entry = std::make_shared<CellTileEntry>();
      if (const auto* old = static_cast<const CellTileEntry*>(entries[i].get())) *entry = *old;
      for (std::size_t ch = 0; ch < options_.channels.size(); ++ch)
        entry->channels[ChannelSlot(options_.channels[ch])] = loaded[i]->channels[ch];
      if (options_.keep_points) {
        entry->has_points = true;
        entry->points = loaded[i]->points;
      }
      const TileCoord t = missing[i];
      options_.shared_cache->Insert({scan_.id, kPointsLayer, t.row, t.col}, std::move(entry), txn,
                                    kCellWindowForm);
    }
  }
  return Status::Ok();
}

Result<std::unique_ptr<CellWindow::Slot>> CellWindow::BuildSlot(
    TileCoord t, std::optional<std::span<const std::uint8_t>> blob,
    std::span<const std::optional<std::span<const std::uint8_t>>> layer_blobs,
    const CachedTile* cached, std::size_t per_cell) const {
  const auto* have = static_cast<const CellTileEntry*>(cached);
  auto slot = std::make_unique<Slot>();
  slot->width = grid_.TileWidth(t);
  slot->height = grid_.TileHeight(t);
  slot->bytes = std::size_t{slot->width} * slot->height * per_cell;
  const std::size_t cells = std::size_t{slot->width} * slot->height;
  // The channels to build: those the cache's entry lacks.
  const std::size_t n = options_.channels.size();
  std::vector<std::vector<float>> built(n);
  slot->channels.resize(n);
  for (std::size_t ch = 0; ch < n; ++ch) {
    const CellChannel c = options_.channels[ch];
    if (have && have->channels[ChannelSlot(c)])
      slot->channels[ch] = have->channels[ChannelSlot(c)];
    else
      built[ch].assign(cells * static_cast<std::size_t>(ChannelComponents(c)), kNaN);
  }
  const bool want_points = options_.keep_points && !(have && have->has_points);
  if (options_.keep_points && !want_points) slot->points = have->points;
  const bool any = want_points || std::any_of(built.begin(), built.end(),
                                              [](const auto& b) { return !b.empty(); });
  if (blob && any) {  // a tile with no returns at all is not stored
    ASBUILT_ASSIGN_OR_RETURN(PointTile tile,
                             DecodePointsAt(*blob, {scan_.id, kPointsLayer, t.row, t.col}, grid_));
    ASBUILT_RETURN_IF_ERROR(FillChannels(t, tile, layer_blobs, built));
    if (want_points) slot->points = std::make_shared<const DecodedPoints>(std::move(tile));
  }
  for (std::size_t ch = 0; ch < n; ++ch)
    if (!slot->channels[ch])
      slot->channels[ch] = std::make_shared<const std::vector<float>>(std::move(built[ch]));
  return slot;
}

Status CellWindow::FillChannels(
    TileCoord t, const PointTile& tile,
    std::span<const std::optional<std::span<const std::uint8_t>>> layer_blobs,
    std::vector<std::vector<float>>& built) const {
  // The layers' tiles a channel to build reads, decoded once each, and each one's values.
  std::vector<LayerTile> layer_tiles(layers_.size());
  std::vector<const float*> layer_floats(options_.channels.size(), nullptr);
  std::vector<const std::uint32_t*> layer_ids(options_.channels.size(), nullptr);
  std::vector<bool> decoded(layers_.size(), false);
  for (std::size_t ch = 0; ch < options_.channels.size(); ++ch) {
    const LayerChannelSource* source = SourceOf(options_.channels[ch]);
    if (!source || built[ch].empty()) continue;
    const auto l = static_cast<std::size_t>(
        std::find_if(layers_.begin(), layers_.end(),
                     [&](const OpenLayer& o) { return o.source->layer == source->layer; }) -
        layers_.begin());
    if (!decoded[l]) {
      ASBUILT_ASSIGN_OR_RETURN(
          layer_tiles[l],
          DecodeValuesAt(*layer_blobs[l], {scan_.id, layers_[l].info.id, t.row, t.col}, grid_,
                         static_cast<std::uint32_t>(tile.size())));
      decoded[l] = true;
    }
    if (source->uint32) {
      ASBUILT_ASSIGN_OR_RETURN(
          const auto* values,
          Uint32Channel(layer_tiles[l], source->layer_channel, source->components));
      layer_ids[ch] = values->data();
    } else {
      ASBUILT_ASSIGN_OR_RETURN(
          const auto* values,
          FloatChannel(layer_tiles[l], source->layer_channel, source->components));
      layer_floats[ch] = values->data();
    }
  }
  // Channel by channel, so each loop is a plain scatter the compiler can keep tight; each
  // backwards, so that a cell ends up with its first (nearest) point, not one stacked behind.
  const std::size_t count = tile.size();
  const std::uint32_t* at = tile.cells.data();
  for (std::size_t ch = 0; ch < options_.channels.size(); ++ch) {
    if (built[ch].empty()) continue;
    float* out = built[ch].data();
    switch (options_.channels[ch]) {
      case CellChannel::kLogIntensity:
        for (std::size_t p = count; p-- > 0;)
          out[at[p]] = LogIntensity(tile.intensity[p]);
        break;
      case CellChannel::kRange:
        for (std::size_t p = count; p-- > 0;) {
          if (!tile.range.empty()) {
            out[at[p]] = tile.range[p];
            continue;
          }
          const auto q = tile.Position(p);
          out[at[p]] = static_cast<float>(std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]));
        }
        break;
      case CellChannel::kNormal: {
        const float* normal = layer_floats[ch];
        for (std::size_t p = count; p-- > 0;)
          if (normal[3 * p] != 0 || normal[3 * p + 1] != 0 || normal[3 * p + 2] != 0)
            std::copy(normal + 3 * p, normal + 3 * p + 3, out + 3 * std::size_t{at[p]});
        break;
      }
      case CellChannel::kConfidence:
      case CellChannel::kDistance:
        for (std::size_t p = count; p-- > 0;)
          out[at[p]] = layer_floats[ch][p];
        break;
      case CellChannel::kPosition:
        for (std::size_t p = count; p-- > 0;) {
          const auto q = tile.Position(p);
          for (std::size_t k = 0; k < 3; ++k)
            out[3 * std::size_t{at[p]} + k] = static_cast<float>(q[k]);
        }
        break;
      case CellChannel::kLabel:
      case CellChannel::kRegion:
        for (std::size_t p = count; p-- > 0;)
          out[at[p]] = static_cast<float>(layer_ids[ch][p]);
        break;
      case CellChannel::kColour:
        if (tile.rgb.empty()) break;
        for (std::size_t p = count; p-- > 0;)
          for (std::size_t k = 0; k < 3; ++k)
            out[3 * std::size_t{at[p]} + k] = tile.rgb[3 * p + k];
        break;
    }
  }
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
  const float* v = slot->channels[channel]->data() +
                   index * static_cast<std::size_t>(ChannelComponents(options_.channels[channel]));
  return std::isnan(v[0]) ? nullptr : v;
}

const float* CellWindow::RowValues(std::uint32_t row, std::uint32_t tile_col,
                                   std::size_t channel) const {
  const std::uint32_t t = grid_.tile_size();
  const Slot* slot = SlotOf(row / t, tile_col);
  if (!slot) return nullptr;
  return slot->channels[channel]->data() +
         std::size_t{row % t} * slot->width *
             static_cast<std::size_t>(ChannelComponents(options_.channels[channel]));
}

std::optional<CellPoint> CellWindow::Point(CellCoord cell) const {
  assert(options_.keep_points);
  const std::uint32_t t = grid_.tile_size();
  const Slot* slot = SlotOf(cell.row / t, cell.column / t);
  assert(slot && "CellWindow::Point on a tile that is not resident");
  if (!slot->points) return std::nullopt;  // a tile without returns
  const std::int32_t i = slot->points->PointAt(cell.row % t * slot->width + cell.column % t);
  if (i < 0) return std::nullopt;
  const std::size_t p = static_cast<std::size_t>(i);
  const PointTile& points = slot->points->tile();
  CellPoint point;
  point.cell = cell;
  const auto position = points.Position(p);
  point.position = {position[0], position[1], position[2]};
  point.range = points.range.empty()
                    ? std::sqrt(position[0] * position[0] + position[1] * position[1] +
                                position[2] * position[2])
                    : double{points.range[p]};
  point.intensity = static_cast<float>(points.intensity[p]) / 65535.0f;
  point.flags = points.flags[p];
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
