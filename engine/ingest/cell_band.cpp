#include "engine/ingest/cell_band.hpp"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <limits>

#include "engine/ingest/scan_stats.hpp"

namespace asbuilt {
namespace {

double Range2(const std::int64_t* q) {
  const auto x = static_cast<double>(q[0]), y = static_cast<double>(q[1]),
             z = static_cast<double>(q[2]);
  return x * x + y * y + z * z;
}

// States of a cell's occupied byte while offers run concurrently.
constexpr std::uint8_t kEmpty = 0, kFull = 1, kLocked = 2;

// Whether point a (q, intensity, rgb) displaces point b: nearer, or at equal distance the smaller
// data (a total order on the points, so the winner never depends on the order of the offers).
bool Displaces(const std::int64_t* qa, std::uint16_t ia, const std::uint8_t* ca,
               const std::int64_t* qb, std::uint16_t ib, const std::uint8_t* cb, bool colour) {
  const double ra = Range2(qa), rb = Range2(qb);
  if (ra != rb) return ra < rb;
  for (int k = 0; k < 3; ++k)
    if (qa[k] != qb[k]) return qa[k] < qb[k];
  if (ia != ib) return ia < ib;
  return colour && std::lexicographical_compare(ca, ca + 3, cb, cb + 3);
}

}  // namespace

CellBand::CellBand(std::uint32_t first_column, std::uint32_t width, std::uint32_t first_row,
                   std::uint32_t height, bool colour)
    : first_column_(first_column),
      width_(width),
      first_row_(first_row),
      height_(height),
      colour_(colour) {
  const std::size_t cells = std::size_t{width} * height;
  q_.assign(3 * cells, 0);
  intensity_.assign(cells, 0);
  rgb_.assign(colour ? 3 * cells : 0, 0);
  occupied_.assign(cells, 0);
}

void CellBand::Set(std::uint32_t column, std::uint32_t row, const std::int64_t q[3],
                   std::uint16_t intensity, const std::uint8_t* rgb) {
  const std::size_t cell = Index(column, row);
  std::copy_n(q, 3, &q_[3 * cell]);
  intensity_[cell] = intensity;
  if (colour_) std::copy_n(rgb, 3, &rgb_[3 * cell]);
  occupied_[cell] = 1;
}

bool CellBand::Offer(std::uint32_t column, std::uint32_t row, const std::int64_t q[3],
                     std::uint16_t intensity, const std::uint8_t* rgb) {
  const std::size_t cell = Index(column, row);
  std::atomic_ref<std::uint8_t> state(occupied_[cell]);
  std::uint8_t was = state.load(std::memory_order_relaxed);
  while (was == kLocked || !state.compare_exchange_weak(was, kLocked, std::memory_order_acquire,
                                                        std::memory_order_relaxed))
    was = state.load(std::memory_order_relaxed);
  const bool collision = was == kFull;
  if (!collision || Displaces(q, intensity, rgb, &q_[3 * cell], intensity_[cell],
                              colour_ ? &rgb_[3 * cell] : nullptr, colour_)) {
    std::copy_n(q, 3, &q_[3 * cell]);
    intensity_[cell] = intensity;
    if (colour_) std::copy_n(rgb, 3, &rgb_[3 * cell]);
  }
  state.store(kFull, std::memory_order_release);
  return collision;
}

Status CellBand::Emit(std::uint32_t column_begin, std::uint32_t column_end, std::uint32_t scan_id,
                      std::uint32_t tile_size, double quantum, const std::array<double, 16>& pose,
                      ScanStats& stats, std::vector<PointTile>& tiles) const {
  const auto& m = pose;
  for (std::uint32_t row0 = first_row_; row0 < first_row_ + height_; row0 += tile_size) {
    const std::uint32_t height = std::min(tile_size, first_row_ + height_ - row0);
    for (std::uint32_t col0 = column_begin; col0 < column_end; col0 += tile_size) {
      const std::uint32_t width = std::min(tile_size, column_end - col0);
      PointTile out;
      out.header = {{scan_id, kPointsLayer, static_cast<std::uint16_t>(row0 / tile_size),
                     static_cast<std::uint16_t>(col0 / tile_size)},
                    static_cast<std::uint16_t>(width),
                    static_cast<std::uint16_t>(height)};
      out.quantum = quantum;
      // The columns are sized first and filled by index (AppendPoint's work without its
      // per-point growth checks); a point too far from the tile's first is left to AppendPoint
      // to report.
      std::size_t count = 0;
      for (std::uint32_t c = 0; c < width; ++c)
        for (std::uint32_t r = 0; r < height; ++r)
          count += occupied_[Index(col0 + c, row0 + r)] != 0;
      if (count == 0) continue;
      out.cells.resize(count);
      out.x.resize(count);
      out.y.resize(count);
      out.z.resize(count);
      out.intensity.resize(count);
      out.flags.assign(count, 0);
      if (colour_) out.rgb.resize(3 * count);
      constexpr std::int64_t kMax = std::numeric_limits<std::int32_t>::max();
      std::size_t k = 0;
      for (std::uint32_t r = 0; r < height; ++r) {
        for (std::uint32_t c = 0; c < width; ++c) {
          const std::size_t cell = Index(col0 + c, row0 + r);
          if (!occupied_[cell]) continue;
          const std::int64_t* q = &q_[3 * cell];
          if (k == 0) out.origin = {q[0], q[1], q[2]};
          const std::int64_t d[3] = {q[0] - out.origin[0], q[1] - out.origin[1],
                                     q[2] - out.origin[2]};
          if (std::max({std::abs(d[0]), std::abs(d[1]), std::abs(d[2])}) > kMax)
            return AppendPoint(out, q, r * width + c, 0, nullptr);  // its error
          out.cells[k] = r * width + c;
          out.x[k] = static_cast<std::int32_t>(d[0]);
          out.y[k] = static_cast<std::int32_t>(d[1]);
          out.z[k] = static_cast<std::int32_t>(d[2]);
          out.intensity[k] = intensity_[cell];
          if (colour_) std::memcpy(&out.rgb[3 * k], &rgb_[3 * cell], 3);
          ++k;
          AddStoredPoint(stats, q, intensity_[cell], quantum, m);
        }
      }
      tiles.push_back(std::move(out));
    }
  }
  return Status::Ok();
}

}  // namespace asbuilt
