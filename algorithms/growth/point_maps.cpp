#include "algorithms/growth/point_maps.hpp"

#include <algorithm>
#include <cstring>

#include "storage/blob_codec.hpp"

namespace asbuilt {

PointMaps::PointMaps(std::uint32_t tiles, std::uint64_t budget_bytes)
    : tiles_(tiles), budget_(budget_bytes) {}

void PointMaps::Ensure(const SurfaceTile& t) {
  // Room first for what this tile brings in (unpacked or new), so the peak stays in the budget.
  TileMaps& m = tiles_[t.index];
  const std::uint64_t incoming =
      m.packed.empty() ? 8 * (std::max(m.label.size(), t.size()) - m.label.size()) : 8 * m.points;
  if (resident_bytes_ + packed_bytes_ + incoming > budget_) Trim(t.index, incoming);
  Resident(t.index);
  m.used = ++tick_;
  if (m.label.size() != t.size()) {
    if (m.label.empty()) resident_.push_back(t.index);
    resident_bytes_ += 8 * (std::uint64_t{t.size()} - m.label.size());
    m.label.assign(t.size(), 0);
    m.stamp.assign(t.size(), 0);
  }
  peak_bytes_ = std::max(peak_bytes_, resident_bytes_ + packed_bytes_);
}

// Packs the least recently used tiles (not `keep`) until the resident and packed bytes, with the
// `incoming` ones, are within three quarters of the budget: a trim packs a batch, not one tile
// per Ensure.
void PointMaps::Trim(std::uint32_t keep, std::uint64_t incoming) {
  std::sort(resident_.begin(), resident_.end(),
            [&](std::uint32_t a, std::uint32_t b) { return tiles_[a].used < tiles_[b].used; });
  std::size_t k = 0;
  for (; k < resident_.size() && resident_bytes_ + packed_bytes_ + incoming > budget_ / 4 * 3; ++k)
    if (resident_[k] != keep) Pack(resident_[k]);
  std::erase_if(resident_, [&](std::uint32_t t) { return tiles_[t].label.empty(); });
}

void PointMaps::Pack(std::uint32_t t) {
  TileMaps& m = tiles_[t];
  const std::size_t n = m.label.size();
  if (n == 0) return;
  std::vector<std::uint8_t> raw(8 * n);
  std::memcpy(raw.data(), m.label.data(), 4 * n);
  std::memcpy(raw.data() + 4 * n, m.stamp.data(), 4 * n);
  m.packed = EncodeBlob(raw, kTileZstdLevel);
  m.points = n;
  packed_bytes_ += m.packed.size();
  resident_bytes_ -= 8 * n;
  std::vector<std::uint32_t>().swap(m.label);
  std::vector<std::uint32_t>().swap(m.stamp);
  ++packs_;
}

void PointMaps::Unpack(std::uint32_t t) const {
  TileMaps& m = tiles_[t];
  std::vector<std::uint8_t> raw;
  const Status decoded = DecodeBlob(m.packed, raw);
  packed_bytes_ -= m.packed.size();
  std::vector<std::uint8_t>().swap(m.packed);
  const std::size_t n = m.points;
  m.label.assign(n, 0);
  m.stamp.assign(n, 0);
  if (!decoded.ok() || raw.size() != 8 * n) {
    // Our own bytes in memory: only a fault gets here. Latched; the caller reports it.
    if (status_.ok())
      status_ = Status::Internal("packed label maps of tile " + std::to_string(t) +
                                 " do not unpack: " + decoded.ToString());
  } else {
    std::memcpy(m.label.data(), raw.data(), 4 * n);
    std::memcpy(m.stamp.data(), raw.data() + 4 * n, 4 * n);
  }
  resident_.push_back(t);
  resident_bytes_ += 8 * n;
  peak_bytes_ = std::max(peak_bytes_, resident_bytes_ + packed_bytes_);
}

void PointMaps::TakeLabels(std::uint32_t t, std::vector<std::uint32_t>& out) {
  TileMaps& m = Resident(t);
  resident_bytes_ -= 8 * m.label.size();
  out = std::move(m.label);
  m.label = {};
  std::vector<std::uint32_t>().swap(m.stamp);
  std::erase(resident_, t);
}

}  // namespace asbuilt
