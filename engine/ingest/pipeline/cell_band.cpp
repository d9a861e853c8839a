#include "engine/ingest/pipeline/cell_band.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cstring>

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
// `aa`, `ab`: the points' attribute records of `attribute_bytes` each.
bool Displaces(const std::int64_t* qa, std::uint16_t ia, const std::uint8_t* ca,
               const std::uint8_t* aa, const std::int64_t* qb, std::uint16_t ib,
               const std::uint8_t* cb, const std::uint8_t* ab, bool colour,
               std::uint32_t attribute_bytes) {
  const double ra = Range2(qa), rb = Range2(qb);
  if (ra != rb) return ra < rb;
  for (int k = 0; k < 3; ++k)
    if (qa[k] != qb[k]) return qa[k] < qb[k];
  if (ia != ib) return ia < ib;
  if (colour && !std::equal(ca, ca + 3, cb))
    return std::lexicographical_compare(ca, ca + 3, cb, cb + 3);
  return attribute_bytes > 0 && std::memcmp(aa, ab, attribute_bytes) < 0;
}

}  // namespace

CellBand::CellBand(std::uint32_t first_column, std::uint32_t width, std::uint32_t first_row,
                   std::uint32_t height, bool colour, std::uint32_t attribute_bytes)
    : first_column_(first_column),
      width_(width),
      first_row_(first_row),
      height_(height),
      colour_(colour),
      attribute_bytes_(attribute_bytes) {
  const std::size_t cells = std::size_t{width} * height;
  q_.assign(3 * cells, 0);
  intensity_.assign(cells, 0);
  rgb_.assign(colour ? 3 * cells : 0, 0);
  occupied_.assign(cells, 0);
  attributes_.assign(std::size_t{attribute_bytes} * cells, 0);
}

void CellBand::Set(std::uint32_t column, std::uint32_t row, const std::int64_t q[3],
                   std::uint16_t intensity, const std::uint8_t* rgb,
                   const std::uint8_t* attributes) {
  const std::size_t cell = Index(column, row);
  std::copy_n(q, 3, &q_[3 * cell]);
  intensity_[cell] = intensity;
  if (colour_) std::copy_n(rgb, 3, &rgb_[3 * cell]);
  if (attribute_bytes_)
    std::memcpy(&attributes_[std::size_t{attribute_bytes_} * cell], attributes, attribute_bytes_);
  occupied_[cell] = 1;
}

void CellBand::SetRun(std::uint32_t column, std::uint32_t row, std::size_t n, const std::int64_t* q,
                      const std::uint16_t* intensity, const std::uint8_t* rgb,
                      const std::uint8_t* occupied, const std::uint8_t* attributes) {
  // Column-major cells are consecutive in the band's arrays: the run is four copies (five with
  // attributes).
  const std::size_t cell = Index(column, row);
  std::memcpy(&q_[3 * cell], q, 3 * n * sizeof(std::int64_t));
  std::memcpy(&intensity_[cell], intensity, n * sizeof(std::uint16_t));
  std::memcpy(&occupied_[cell], occupied, n);
  if (colour_) std::memcpy(&rgb_[3 * cell], rgb, 3 * n);
  const std::size_t a = attribute_bytes_;
  if (a) std::memcpy(&attributes_[a * cell], attributes, a * n);
}

bool CellBand::Offer(std::uint32_t column, std::uint32_t row, const std::int64_t q[3],
                     std::uint16_t intensity, const std::uint8_t* rgb,
                     const std::uint8_t* attributes, StackedRun& stacked) {
  const std::size_t cell = Index(column, row);
  const std::size_t a = attribute_bytes_;
  std::atomic_ref<std::uint8_t> state(occupied_[cell]);
  std::uint8_t was = state.load(std::memory_order_relaxed);
  while (was == kLocked || !state.compare_exchange_weak(was, kLocked, std::memory_order_acquire,
                                                        std::memory_order_relaxed))
    was = state.load(std::memory_order_relaxed);
  const bool collision = was == kFull;
  const std::uint8_t* held_rgb = colour_ ? &rgb_[3 * cell] : nullptr;
  std::uint8_t* held_attributes = attributes_.data() + a * cell;
  if (collision) {
    StackedPoint& behind = stacked.points.emplace_back();
    behind.column = column;
    behind.row = row;
    const bool displaces = Displaces(q, intensity, rgb, attributes, &q_[3 * cell], intensity_[cell],
                                     held_rgb, held_attributes, colour_, a);
    const std::int64_t* loser_q = displaces ? &q_[3 * cell] : q;
    std::copy_n(loser_q, 3, behind.q);
    behind.intensity = displaces ? intensity_[cell] : intensity;
    if (colour_) std::copy_n(displaces ? held_rgb : rgb, 3, behind.rgb);
    if (a) {
      behind.attributes = static_cast<std::uint32_t>(stacked.attributes.size() / a);
      const std::uint8_t* loser = displaces ? held_attributes : attributes;
      stacked.attributes.insert(stacked.attributes.end(), loser, loser + a);
    }
    if (!displaces) {
      state.store(kFull, std::memory_order_release);
      return true;
    }
  }
  std::copy_n(q, 3, &q_[3 * cell]);
  intensity_[cell] = intensity;
  if (colour_) std::copy_n(rgb, 3, &rgb_[3 * cell]);
  if (a) std::memcpy(held_attributes, attributes, a);
  state.store(kFull, std::memory_order_release);
  return collision;
}

void CellBand::AddStacked(StackedRun&& stacked) {
  if (stacked.points.empty()) return;
  const std::lock_guard lock(stacked_mutex_);
  if (attribute_bytes_) {
    // The run's record indices follow the band's records.
    const auto base = static_cast<std::uint32_t>(stacked_attributes_.size() / attribute_bytes_);
    for (StackedPoint& p : stacked.points)
      p.attributes += base;
    stacked_attributes_.insert(stacked_attributes_.end(), stacked.attributes.begin(),
                               stacked.attributes.end());
  }
  if (stacked_.empty()) {
    stacked_ = std::move(stacked.points);
  } else {
    stacked_.insert(stacked_.end(), stacked.points.begin(), stacked.points.end());
  }
  stacked_sorted_ = false;
}

std::span<const StackedPoint> CellBand::StackedIn(std::uint32_t first_column,
                                                  std::uint32_t first_row,
                                                  std::uint32_t tile) const {
  // Relative to the band, whose first column and row are multiples of the tile size.
  const auto key = [&](const StackedPoint& p) {
    const std::uint32_t c = p.column - first_column_, r = p.row - first_row_;
    return std::array<std::uint32_t, 4>{c / tile, r / tile, r % tile, c % tile};
  };
  {
    const std::lock_guard lock(stacked_mutex_);
    if (!stacked_sorted_) {
      std::sort(stacked_.begin(), stacked_.end(),
                [&](const StackedPoint& a, const StackedPoint& b) {
                  const auto ka = key(a), kb = key(b);
                  if (ka != kb) return ka < kb;
                  return Displaces(a.q, a.intensity, a.rgb, attributes(a), b.q, b.intensity, b.rgb,
                                   attributes(b), colour_, attribute_bytes_);
                });
      stacked_sorted_ = true;
    }
  }
  const std::uint32_t tc = (first_column - first_column_) / tile,
                      tr = (first_row - first_row_) / tile;
  const auto begin =
      std::partition_point(stacked_.begin(), stacked_.end(), [&](const StackedPoint& p) {
        const auto k = key(p);
        return k[0] < tc || (k[0] == tc && k[1] < tr);
      });
  const auto end = std::partition_point(begin, stacked_.end(), [&](const StackedPoint& p) {
    const auto k = key(p);
    return k[0] == tc && k[1] == tr;
  });
  return {begin, end};
}

}  // namespace asbuilt
