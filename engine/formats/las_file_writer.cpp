#include "engine/formats/las_file_writer.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <ctime>
#include <limits>

namespace asbuilt {
namespace {

static_assert(std::endian::native == std::endian::little, "LAS is written as host bytes");

// Field offsets of the 1.4 public header block (§2.4, table 2).
constexpr std::size_t kGlobalEncoding = 6, kVersion = 24, kSystem = 26, kSoftware = 58,
                      kCreationDay = 90, kHeaderSize = 94, kDataOffset = 96, kFormat = 104,
                      kRecordLength = 105, kScale = 131, kOffset = 155, kBounds = 179,
                      kPointCount = 247, kByReturn = 255;
constexpr std::uint16_t kWktBit = 1u << 4, kStandardGpsBit = 1u << 0;

template <typename T>
void Put(std::uint8_t* at, T value) {
  std::memcpy(at, &value, sizeof value);
}

void PutText(std::uint8_t* at, const char* text, std::size_t field) {
  std::memcpy(at, text, std::min(std::strlen(text), field));
}

}  // namespace

LasScale ChooseLasScale(double quantum, const std::array<double, 6>& bounds) {
  LasScale s;
  double half = 0;
  for (int k = 0; k < 3; ++k) {
    const double lo = bounds[k], hi = bounds[k + 3];
    s.offset[k] = std::isfinite(lo + hi) ? std::round((lo + hi) / 2) : 0.0;
    half = std::max({half, std::abs(hi - s.offset[k]), std::abs(lo - s.offset[k])});
  }
  if (!std::isfinite(half)) half = 0;  // no box: points are refused as they come
  // A metre of margin for points a little off the expected box (smoothed positions).
  double scale = quantum > 0 && std::isfinite(quantum) ? quantum : 1e-4;
  constexpr double kLimit = std::numeric_limits<std::int32_t>::max() - 1.0;
  while ((half + 1.0) / scale >= kLimit)
    scale *= 10;
  s.scale = {scale, scale, scale};
  return s;
}

LasFileWriter::LasFileWriter(OutputFile& out, const LasFields& fields)
    : out_(out), fields_(fields), scale_(ChooseLasScale(fields.quantum, fields.bounds)) {
  min_.fill(std::numeric_limits<std::int32_t>::max());
  max_.fill(std::numeric_limits<std::int32_t>::min());
  for (const LasExtraBytes& e : fields_.extra_bytes)
    extra_ += e.bytes;
}

namespace {

// The Extra Bytes VLR (§2.5.8): its 54-byte header and a 192-byte descriptor per field.
std::vector<std::uint8_t> ExtraBytesVlr(const std::vector<LasExtraBytes>& fields) {
  std::vector<std::uint8_t> v(54 + 192 * fields.size(), 0);
  std::memcpy(v.data() + 2, "LASF_Spec", 9);
  Put<std::uint16_t>(v.data() + 18, 4);
  Put<std::uint16_t>(v.data() + 20, static_cast<std::uint16_t>(192 * fields.size()));
  std::memcpy(v.data() + 22, "asbuilt attributes", 18);
  for (std::size_t i = 0; i < fields.size(); ++i) {
    std::uint8_t* d = v.data() + 54 + 192 * i;
    d[2] = fields[i].data_type;
    std::memcpy(d + 4, fields[i].name.data(), std::min<std::size_t>(32, fields[i].name.size()));
  }
  return v;
}

}  // namespace

Status LasFileWriter::Begin() {
  if (!out_.seekable())
    return Status::Unsupported(
        (out_.is_stdout() ? std::string("standard output") : out_.path()) +
        ": LAS completes its header's counts and bounds at the end and needs a regular file");
  std::uint8_t h[kLasHeaderSize] = {};
  std::memcpy(h, "LASF", 4);
  Put<std::uint16_t>(h + kGlobalEncoding,
                     kWktBit | (fields_.standard_gps_time ? kStandardGpsBit : 0));
  h[kVersion] = 1;
  h[kVersion + 1] = 4;
  PutText(h + kSystem, "EXTRACTION", 32);
  PutText(h + kSoftware, "asbuilt export-points", 32);
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  Put<std::uint16_t>(h + kCreationDay, static_cast<std::uint16_t>(utc.tm_yday + 1));
  Put<std::uint16_t>(h + kCreationDay + 2, static_cast<std::uint16_t>(utc.tm_year + 1900));
  const std::vector<std::uint8_t> vlr =
      extra_ ? ExtraBytesVlr(fields_.extra_bytes) : std::vector<std::uint8_t>();
  Put<std::uint16_t>(h + kHeaderSize, kLasHeaderSize);
  Put<std::uint32_t>(h + kDataOffset, static_cast<std::uint32_t>(kLasHeaderSize + vlr.size()));
  Put<std::uint32_t>(h + kDataOffset + 4, vlr.empty() ? 0 : 1);  // number of VLRs
  h[kFormat] = fields_.colour ? 7 : 6;
  Put<std::uint16_t>(h + kRecordLength,
                     static_cast<std::uint16_t>((fields_.colour ? 36 : 30) + extra_));
  for (int k = 0; k < 3; ++k) {
    Put<double>(h + kScale + 8 * k, scale_.scale[k]);
    Put<double>(h + kOffset + 8 * k, scale_.offset[k]);
  }
  ASBUILT_RETURN_IF_ERROR(out_.Write(h, sizeof h));
  return vlr.empty() ? Status::Ok() : out_.Write(vlr.data(), vlr.size());
}

Status LasFileWriter::Point(const LasPoint& p, const std::uint8_t* extra) {
  std::uint8_t r[36] = {};
  for (int k = 0; k < 3; ++k) {
    const double raw = std::round((p.position[k] - scale_.offset[k]) / scale_.scale[k]);
    if (!(raw >= std::numeric_limits<std::int32_t>::min() &&
          raw <= std::numeric_limits<std::int32_t>::max()))
      return Status::InvalidArgument(
          out_.path() + ": point " + std::to_string(count_) + " (" + std::to_string(p.position[0]) +
          ", " + std::to_string(p.position[1]) + ", " + std::to_string(p.position[2]) +
          ") is outside the range of the header's scale and offset");
    const auto v = static_cast<std::int32_t>(raw);
    min_[k] = std::min(min_[k], v);
    max_[k] = std::max(max_[k], v);
    Put<std::int32_t>(r + 4 * k, v);
  }
  // Return 0 is not valid LAS 1.4, but sources hold it (older writers): it is written as read
  // and counted under no return.
  if (p.return_number > 15 || p.number_of_returns > 15)
    return Status::InvalidArgument(out_.path() + ": point " + std::to_string(count_) + ": return " +
                                   std::to_string(p.return_number) + " of " +
                                   std::to_string(p.number_of_returns) + " is not within 0..15");
  Put<std::uint16_t>(r + 12, p.intensity);
  r[14] = static_cast<std::uint8_t>(p.return_number | (p.number_of_returns << 4));
  r[15] = static_cast<std::uint8_t>(
      (p.classification_flags & 0x0F) | ((p.scanner_channel & 0x03) << 4) |
      ((p.scan_direction & 1) << 6) | ((p.edge_of_flight_line & 1) << 7));
  r[16] = p.classification;
  r[17] = p.user_data;
  Put<std::int16_t>(r + 18, p.scan_angle);
  Put<std::uint16_t>(r + 20, p.point_source_id);
  Put<double>(r + 22, p.gps_time);
  if (fields_.colour)
    for (int k = 0; k < 3; ++k)
      Put<std::uint16_t>(r + 30 + 2 * k, p.rgb[static_cast<std::size_t>(k)]);
  ++count_;
  if (p.return_number > 0) ++by_return_[p.return_number - 1u];
  const std::size_t core = fields_.colour ? 36 : 30;
  if (!extra_) return out_.Write(r, core);
  record_.assign(r, r + core);
  record_.insert(record_.end(), extra, extra + extra_);
  return out_.Write(record_.data(), record_.size());
}

Status LasFileWriter::Finish() {
  std::uint8_t counts[8 + 15 * 8];
  Put<std::uint64_t>(counts, count_);
  for (std::size_t i = 0; i < 15; ++i)
    Put<std::uint64_t>(counts + 8 + 8 * i, by_return_[i]);
  ASBUILT_RETURN_IF_ERROR(out_.Patch(kPointCount, counts, sizeof counts));
  static_assert(kByReturn == kPointCount + 8);
  // Max X, Min X, Max Y, Min Y, Max Z, Min Z (§2.4).
  double bounds[6] = {};
  for (int k = 0; count_ > 0 && k < 3; ++k) {
    bounds[2 * k] = max_[k] * scale_.scale[k] + scale_.offset[k];
    bounds[2 * k + 1] = min_[k] * scale_.scale[k] + scale_.offset[k];
  }
  return out_.Patch(kBounds, bounds, sizeof bounds);
}

}  // namespace asbuilt
