#include "engine/ingest/pipeline/scan_stats.hpp"

#include <algorithm>

namespace asbuilt {

void ExtendBox(std::array<double, 6>& box, bool has, double x, double y, double z) {
  if (!has) {
    box = {x, y, z, x, y, z};
    return;
  }
  box[0] = std::min(box[0], x);
  box[1] = std::min(box[1], y);
  box[2] = std::min(box[2], z);
  box[3] = std::max(box[3], x);
  box[4] = std::max(box[4], y);
  box[5] = std::max(box[5], z);
}

void AddStoredPoint(ScanStats& stats, const std::int64_t q[3], std::uint16_t intensity,
                    double quantum, const std::array<double, 16>& m) {
  const double x = static_cast<double>(q[0]) * quantum, y = static_cast<double>(q[1]) * quantum,
               z = static_cast<double>(q[2]) * quantum;
  const bool has = stats.points > 0;
  ExtendBox(stats.bbox_scanner, has, x, y, z);
  ExtendBox(stats.bbox_world, has, m[0] * x + m[1] * y + m[2] * z + m[3],
            m[4] * x + m[5] * y + m[6] * z + m[7], m[8] * x + m[9] * y + m[10] * z + m[11]);
  const float stored = static_cast<float>(intensity) / 65535.0f;
  stats.intensity_min = has ? std::min(stats.intensity_min, stored) : stored;
  stats.intensity_max = has ? std::max(stats.intensity_max, stored) : stored;
  stats.has_bbox = true;
  ++stats.points;
}

void AddInvalid(ScanStats& stats, std::string_view reason, std::uint64_t count) {
  if (count == 0) return;
  for (InvalidCount& invalid : stats.invalid)
    if (invalid.reason == reason) {
      invalid.count += count;
      return;
    }
  stats.invalid.push_back({std::string(reason), count});
}

std::uint64_t InvalidTotal(const ScanStats& stats) {
  std::uint64_t total = 0;
  for (const InvalidCount& invalid : stats.invalid)
    total += invalid.count;
  return total;
}

void MergeStats(ScanStats& into, const ScanStats& run) {
  into.no_return += run.no_return;
  into.stacked += run.stacked;
  into.records += run.records;
  into.dropped_collisions += run.dropped_collisions;
  for (const InvalidCount& invalid : run.invalid)
    AddInvalid(into, invalid.reason, invalid.count);
  if (run.points > 0) {
    const bool has = into.points > 0;
    for (std::array<double, 6>* box : {&into.bbox_scanner, &into.bbox_world}) {
      const std::array<double, 6>& other =
          box == &into.bbox_scanner ? run.bbox_scanner : run.bbox_world;
      ExtendBox(*box, has, other[0], other[1], other[2]);
      ExtendBox(*box, true, other[3], other[4], other[5]);
    }
    into.intensity_min = has ? std::min(into.intensity_min, run.intensity_min) : run.intensity_min;
    into.intensity_max = has ? std::max(into.intensity_max, run.intensity_max) : run.intensity_max;
    into.points += run.points;
    into.has_bbox = true;
  }
}

}  // namespace asbuilt
