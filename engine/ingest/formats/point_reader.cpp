#include "engine/ingest/formats/point_reader.hpp"

namespace asbuilt {

void PointBatch::Clear() {
  xyz.clear();
  intensity.clear();
  rgb.clear();
  valid.clear();
  grid_column.clear();
  grid_row.clear();
  attributes.clear();
  with_colour = 0;
  first_index = end_offset = first_line = end_line = 0;
  // q, levels and cells keep their size: the pass resizes them, and a batch of about the same
  // size then neither reallocates nor zero-fills them again.
  clamped = 0;
  records.clear();
  record_offsets.clear();
}

std::array<double, 16> PoseFromQuaternion(double w, double x, double y, double z,
                                          const std::array<double, 3>& t) {
  return {1 - 2 * (y * y + z * z),
          2 * (x * y - z * w),
          2 * (x * z + y * w),
          t[0],
          2 * (x * y + z * w),
          1 - 2 * (x * x + z * z),
          2 * (y * z - x * w),
          t[1],
          2 * (x * z - y * w),
          2 * (y * z + x * w),
          1 - 2 * (x * x + y * y),
          t[2],
          0,
          0,
          0,
          1};
}

}  // namespace asbuilt
