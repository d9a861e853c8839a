// LasFileWriter: points out as LAS 1.4 (ASPRS LAS Specification 1.4 R15), streamed to an
// OutputFile in constant memory.
//
// Owns the layout:
// - the 375-byte public header block of version 1.4 (§2.4), then an Extra Bytes VLR (§2.5.8)
//   when the points carry extra bytes (else no VLR), the point data right after; System Identifier
//   "EXTRACTION" (§2.4 table 3); Global Encoding bit 4 (WKT) set, as point formats 6-10 require
//   (§2.5: no CRS record is written, the archive knows none);
// - point data record format 6, or 7 when the points have colour (§2.6.6 / §2.6.7: 30 / 36
//   bytes): X Y Z int32 = round((coordinate − offset) / scale), intensity u16, return number and
//   number of returns (4 bits each), classification flags, classification, user data, scan
//   angle (0.006°), point source id, GPS time, then red green blue u16;
// - scale and offset (ChooseLasScale): one scale for the three axes, the archive's quantum
//   (x10 until the expected box fits int32), offsets the box's centre in whole metres, so every
//   coordinate on the quantum's lattice round-trips within half a quantum;
// - the counts and bounds: written as zero first and patched by Finish from what was written
//   (the 64-bit point count and points by return of §2.4; the legacy counts stay zero, as §2.4
//   requires for point formats 6 and over; bounds are the written records' extents).
// Per-point fields beyond xyz, intensity and colour come in LasPoint with the standard's
// defaults (return 1 of 1, classification 0 "never classified", GPS time 0), filled from a
// scan's `attributes` layer by point_file_writer.hpp (return 0, which older files hold, is
// written as read); the scan's other attributes as extra bytes (NIR and waveforms among them:
// formats 6 and 7 only).
// Thread-safety: one thread at a time (it writes to one OutputFile).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/formats/output_file.hpp"

namespace asbuilt {

inline constexpr std::uint16_t kLasHeaderSize = 375;  // §2.4, version 1.4

struct LasScale {
  std::array<double, 3> scale{}, offset{};
};

// The scale and offsets for points in `bounds` (xmin ymin zmin xmax ymax zmax) on a lattice of
// step `quantum`.
LasScale ChooseLasScale(double quantum, const std::array<double, 6>& bounds);

// A field of the extra bytes after each record (§2.5.8 Extra Bytes VLR, LASF_Spec 4): its name
// (at most 32 bytes), data type (table 24: 1 u8 ... 10 double, 11-30 arrays of 2 or 3) and size.
struct LasExtraBytes {
  std::string name;
  std::uint8_t data_type = 1;
  std::uint8_t bytes = 1;
};

struct LasFields {
  bool colour = false;                     // format 7 (red green blue) instead of 6
  std::vector<LasExtraBytes> extra_bytes;  // described by one Extra Bytes VLR
  double quantum = 1e-4;                   // the coordinates' step
  std::array<double, 6> bounds{};          // the box the points are expected in (the scale's range)
  bool standard_gps_time = false;          // Global Encoding bit 0: adjusted standard GPS time
};

// One record; fields the scan does not have keep their defaults.
struct LasPoint {
  double position[3] = {0, 0, 0};
  std::uint16_t intensity = 0;
  std::array<std::uint16_t, 3> rgb{0, 0, 0};
  std::uint8_t return_number = 1, number_of_returns = 1;  // 1..15
  std::uint8_t classification = 0;
  std::uint8_t classification_flags = 0;  // synthetic 1, key-point 2, withheld 4, overlap 8
  std::uint8_t scanner_channel = 0;       // 0..3
  std::uint8_t scan_direction = 0, edge_of_flight_line = 0;  // 0 or 1
  std::uint8_t user_data = 0;
  std::int16_t scan_angle = 0;  // units of 0.006°
  std::uint16_t point_source_id = 0;
  double gps_time = 0;
};

class LasFileWriter {
 public:
  // REQUIRES: `out` outlives the writer.
  LasFileWriter(OutputFile& out, const LasFields& fields);

  // The header (counts and bounds to be patched). kUnsupported when `out` cannot be patched
  // (standard output, a pipe). REQUIRES: called once, before any Point.
  Status Begin();
  // kInvalidArgument naming the file when the point lies outside the int32 range of the scale
  // (the expected box was wrong) or a return number is over 15.
  // `extra`: the record's extra bytes (LasFields::extra_bytes' sizes, in order).
  Status Point(const LasPoint& point, const std::uint8_t* extra = nullptr);
  // Patches the counts and bounds into the header. REQUIRES: Begin succeeded.
  Status Finish();

  const LasScale& scale() const { return scale_; }
  std::uint64_t count() const { return count_; }

 private:
  OutputFile& out_;
  LasFields fields_;
  LasScale scale_;
  std::uint64_t count_ = 0;
  std::array<std::uint64_t, 15> by_return_{};
  std::array<std::int32_t, 3> min_{}, max_{};
  std::size_t extra_ = 0;             // bytes of extra bytes a record
  std::vector<std::uint8_t> record_;  // one record
};

}  // namespace asbuilt
