#include "engine/ingest/formats/las_format.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <optional>

#include "engine/ingest/formats/record_chunker.hpp"

namespace asbuilt {
namespace {

// LAS is little-endian; the loads below assume a little-endian host.
static_assert(std::endian::native == std::endian::little);

template <typename T>
T Load(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// The fields of a point data format: its minimum record length and where the colour is.
struct PointFormat {
  std::uint16_t length;
  int rgb;  // byte offset of red, green, blue (u16 each), or -1
};
constexpr PointFormat kFormats[11] = {{20, -1}, {28, -1}, {26, 20}, {34, 28}, {57, -1}, {63, 28},
                                      {30, -1}, {36, 30}, {38, 30}, {59, -1}, {67, 30}};

// One attribute taken from a record: `bytes` bytes at `from` copied to the attribute record at
// `to`, or (mask != 0) the bits (byte at `from` >> shift) & mask as one byte.
struct LasField {
  std::uint16_t from = 0;
  std::uint8_t bytes = 1, shift = 0, mask = 0;
  std::uint32_t to = 0;
};

// The extra-bytes data types of LAS 1.4 §2.5.8 table 24 (1..10; 11..30 are arrays of 2 or 3).
ChannelType ExtraBytesType(unsigned base) {
  constexpr ChannelType kTypes[10] = {
      ChannelType::kUint8,   ChannelType::kInt8,   ChannelType::kUint16, ChannelType::kInt16,
      ChannelType::kUint32,  ChannelType::kInt32,  ChannelType::kUint64, ChannelType::kInt64,
      ChannelType::kFloat32, ChannelType::kFloat64};
  return kTypes[base - 1];
}

// An extra-bytes descriptor of the VLR (LASF_Spec, 4): its name, type and components.
struct ExtraBytes {
  std::string name;
  std::uint8_t data_type = 0, options = 0;
};

class LasReader final : public PointReader {
 public:
  LasReader(ByteSource source, std::string name, bool origin_given)
      : source_(std::move(source)), name_(std::move(name)), origin_given_(origin_given) {}

  Status Init() {
    Layout layout;
    ASBUILT_RETURN_IF_ERROR(ReadHeader(layout));
    ASBUILT_RETURN_IF_ERROR(CheckRecords(layout));
    ASBUILT_RETURN_IF_ERROR(CheckVlrs(layout));
    header_.points = layout.count;
    header_.has_intensity = true;
    header_.has_colour = kFormats[format_].rgb >= 0;
    header_.invalid_reason = "invalid";
    DeclareAttributes();
    ASBUILT_RETURN_IF_ERROR(SetViewpoint(layout));
    RecordChunker::Body body;
    body.name = name_;
    body.offset = layout.data_offset;
    body.count = layout.count;
    body.record_bytes = record_length_;
    body.what = "the point records";
    ASBUILT_ASSIGN_OR_RETURN(RecordChunker chunker,
                             RecordChunker::OfBytes(std::move(source_), std::move(body)));
    chunker_.emplace(std::move(chunker));
    ASBUILT_RETURN_IF_ERROR(DecideColourDepth());
    return Rewind();
  }

  Status Rewind() override { return chunker_->Rewind(); }

  std::uint64_t data_bytes() const override { return header_.points * record_length_; }
  std::uint64_t data_offset() const override { return chunker_->data_offset(); }
  std::vector<std::string> notes() const override { return notes_; }

  Result<bool> ReadChunk(RawChunk& chunk, std::size_t max_bytes) override {
    return chunker_->Next(chunk, max_bytes);
  }

  Status ParseChunk(const RawChunk& chunk, PointBatch& out) const override {
    out.Clear();
    const auto n = static_cast<std::size_t>(chunk.count);
    out.xyz.resize(3 * n);
    out.intensity.resize(n);
    out.valid.resize(n);
    if (header_.has_colour) out.rgb.resize(3 * n);
    const int rgb = kFormats[format_].rgb;
    const std::size_t a = header_.attributes.record_bytes();
    out.attributes.resize(a * n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto* p =
          reinterpret_cast<const std::uint8_t*>(chunk.bytes.data()) + i * record_length_;
      std::uint8_t* attributes = out.attributes.data() + a * i;
      for (const LasField& f : fields_)
        if (f.mask)
          attributes[f.to] = static_cast<std::uint8_t>((p[f.from] >> f.shift) & f.mask);
        else
          std::memcpy(attributes + f.to, p + f.from, f.bytes);
      if (format_ < 6) attributes[flags_at_] = LegacyFlags(p[15]);
      for (int k = 0; k < 3; ++k)
        out.xyz[3 * i + static_cast<std::size_t>(k)] =
            static_cast<double>(Load<std::int32_t>(p + 4 * k)) * scale_[k] + offset_[k];
      out.intensity[i] = static_cast<float>(Load<std::uint16_t>(p + 12)) / 65535.0f;
      // Withheld points are stored: their flag is in the attributes.
      out.valid[i] = 1;
      if (rgb >= 0)
        for (int k = 0; k < 3; ++k) {
          const std::uint16_t level = Load<std::uint16_t>(p + rgb + 2 * k);
          out.rgb[3 * i + static_cast<std::size_t>(k)] =
              // Clamped: a later point may break the 8-bit guess made from the first 65536.
              static_cast<std::uint8_t>(eight_bit_colour_ ? std::min<std::uint16_t>(level, 255)
                                                          : level >> 8);
        }
    }
    return Status::Ok();
  }

 private:
  // What the header says where the points are.
  struct Layout {
    std::uint16_t header_size = 0;
    std::uint32_t data_offset = 0, vlrs = 0;
    std::uint64_t count = 0;
    double bounds[6] = {};  // max x, min x, max y, min y, max z, min z
  };

  // The flags of formats 0-5 (byte 15 bits 5, 6, 7) as formats 6-10 number them (synthetic 1,
  // key-point 2, withheld 4), so both land in one `classification_flags`.
  static std::uint8_t LegacyFlags(std::uint8_t byte) { return (byte >> 5) & 0x07; }

  // A bit field or a byte copy of the record kept as attribute `name`.
  void Keep(const char* name, ChannelType type, std::uint16_t from, std::uint8_t shift,
            std::uint8_t mask, const char* source, std::uint8_t components = 1) {
    const std::uint32_t to = header_.attributes.record_bytes();
    if (!header_.attributes.Add(name, type, components, std::string("LAS ") + source)) {
      header_.not_kept.push_back(std::string("LAS ") + source + ": no room in the attributes");
      return;
    }
    fields_.push_back(
        {from, static_cast<std::uint8_t>(ChannelTypeBytes(type) * components), shift, mask, to});
  }

  // Every field of the point format (LAS 1.4 §2.6) and the extra bytes, as attributes.
  void DeclareAttributes() {
    const bool legacy = format_ < 6;
    if (legacy) {
      Keep("return_number", ChannelType::kUint8, 14, 0, 0x07, "return number (byte 14 bits 0-2)");
      Keep("number_of_returns", ChannelType::kUint8, 14, 3, 0x07, "number of returns (bits 3-5)");
      Keep("scan_direction", ChannelType::kUint8, 14, 6, 0x01, "scan direction flag (bit 6)");
      Keep("edge_of_flight_line", ChannelType::kUint8, 14, 7, 0x01, "edge of flight line (bit 7)");
      Keep("classification", ChannelType::kUint8, 15, 0, 0x1F, "classification (byte 15 bits 0-4)");
      flags_at_ = header_.attributes.record_bytes();
      header_.attributes.Add("classification_flags", ChannelType::kUint8, 1,
                             "LAS synthetic, key-point, withheld (byte 15 bits 5-7: 1, 2, 4)");
      Keep("scan_angle_rank", ChannelType::kInt8, 16, 0, 0, "scan angle rank (degrees)");
      Keep("user_data", ChannelType::kUint8, 17, 0, 0, "user data");
      Keep("point_source_id", ChannelType::kUint16, 18, 0, 0, "point source id");
      if (format_ == 1 || format_ >= 3)
        Keep("gps_time", ChannelType::kFloat64, 20, 0, 0, "GPS time");
    } else {
      Keep("return_number", ChannelType::kUint8, 14, 0, 0x0F, "return number (byte 14 bits 0-3)");
      Keep("number_of_returns", ChannelType::kUint8, 14, 4, 0x0F, "number of returns (bits 4-7)");
      Keep("classification_flags", ChannelType::kUint8, 15, 0, 0x0F,
           "synthetic, key-point, withheld, overlap (byte 15 bits 0-3)");
      Keep("scanner_channel", ChannelType::kUint8, 15, 4, 0x03, "scanner channel (bits 4-5)");
      Keep("scan_direction", ChannelType::kUint8, 15, 6, 0x01, "scan direction flag (bit 6)");
      Keep("edge_of_flight_line", ChannelType::kUint8, 15, 7, 0x01, "edge of flight line (bit 7)");
      Keep("classification", ChannelType::kUint8, 16, 0, 0, "classification");
      Keep("user_data", ChannelType::kUint8, 17, 0, 0, "user data");
      Keep("scan_angle", ChannelType::kInt16, 18, 0, 0, "scan angle (0.006 degrees)");
      Keep("point_source_id", ChannelType::kUint16, 20, 0, 0, "point source id");
      Keep("gps_time", ChannelType::kFloat64, 22, 0, 0, "GPS time");
      if (format_ == 8 || format_ == 10) Keep("nir", ChannelType::kUint16, 36, 0, 0, "NIR");
    }
    if (format_ == 4 || format_ == 5 || format_ == 9 || format_ == 10) {
      const std::uint16_t at = format_ == 4 ? 28 : format_ == 5 ? 34 : format_ == 9 ? 30 : 38;
      Keep("wave_packet_index", ChannelType::kUint8, at, 0, 0, "wave packet descriptor index");
      Keep("wave_offset", ChannelType::kUint64, at + 1, 0, 0, "byte offset to waveform data");
      Keep("wave_size", ChannelType::kUint32, at + 9, 0, 0, "waveform packet size");
      Keep("wave_location", ChannelType::kFloat32, at + 13, 0, 0, "return point waveform location");
      Keep("wave_xyz", ChannelType::kFloat32, at + 17, 0, 0, "waveform x(t) y(t) z(t)", 3);
    }
    DeclareExtraBytes();
  }

  // The bytes past the format's fields: the extra-bytes VLR's fields by name and type; bytes it
  // does not describe as `extra_bytes` (uint8, 16 a channel).
  void DeclareExtraBytes() {
    std::uint16_t at = kFormats[format_].length;
    for (const ExtraBytes& e : extra_bytes_) {
      const unsigned dt = e.data_type;
      const ChannelType type = dt == 0 ? ChannelType::kUint8 : ExtraBytesType((dt - 1) % 10 + 1);
      const auto components = static_cast<std::uint8_t>(dt == 0 ? e.options : (dt - 1) / 10 + 1);
      const std::size_t bytes = ChannelTypeBytes(type) * components;
      if (components == 0 || at + bytes > record_length_) break;
      const std::string source =
          "extra bytes '" + e.name + "' (data type " + std::to_string(dt) + ")";
      Keep(e.name.c_str(), type, at, 0, 0, source.c_str(), components);
      at = static_cast<std::uint16_t>(at + bytes);
    }
    for (int k = 0; at < record_length_; ++k) {
      const auto n = static_cast<std::uint8_t>(std::min<int>(16, record_length_ - at));
      const std::string name = "extra_bytes" + (k ? "_" + std::to_string(k) : std::string());
      Keep(name.c_str(), ChannelType::kUint8, at, 0, 0,
           ("extra bytes at " + std::to_string(at) + " (no descriptor)").c_str(), n);
      at = static_cast<std::uint16_t>(at + n);
    }
  }

  // The fixed header (and 1.4's 64-bit count): version, sizes, point format, scale and offset.
  Status ReadHeader(Layout& layout) {
    std::string raw;
    if (source_.size() < 227)
      return Status::BadInput(name_ + ": byte 0: " + std::to_string(source_.size()) +
                              " bytes cannot hold a LAS header (227 bytes at least)");
    ASBUILT_RETURN_IF_ERROR(source_.Read(227, raw, "the LAS header"));
    const auto* h = reinterpret_cast<const std::uint8_t*>(raw.data());
    if (std::memcmp(h, "LASF", 4) != 0)
      return Status::BadInput(name_ + ": byte 0: not a LAS file (no LASF signature)");
    const unsigned major = h[24], minor = h[25];
    if (major != 1 || minor > 4)
      return Status::Unsupported(name_ + ": byte 24: LAS version " + std::to_string(major) + "." +
                                 std::to_string(minor) + " (this build reads 1.0 to 1.4)");
    layout.header_size = Load<std::uint16_t>(h + 94);
    layout.data_offset = Load<std::uint32_t>(h + 96);
    layout.vlrs = Load<std::uint32_t>(h + 100);
    const std::uint8_t format_id = h[104];
    record_length_ = Load<std::uint16_t>(h + 105);
    layout.count = Load<std::uint32_t>(h + 107);
    const std::uint16_t minimum_header = minor <= 2 ? 227 : minor == 3 ? 235 : 375;
    if (layout.header_size < minimum_header)
      return Status::BadInput(name_ + ": byte 94: header size " +
                              std::to_string(layout.header_size) + " is below the " +
                              std::to_string(minimum_header) + " bytes of a LAS 1." +
                              std::to_string(minor) + " header");
    ASBUILT_RETURN_IF_ERROR(SetFormat(format_id));
    for (int k = 0; k < 3; ++k) {
      scale_[k] = Load<double>(h + 131 + 8 * k);
      offset_[k] = Load<double>(h + 155 + 8 * k);
      if (!std::isfinite(scale_[k]) || scale_[k] == 0 || !std::isfinite(offset_[k]))
        return Status::BadInput(name_ + ": byte " + std::to_string(131 + 8 * k) +
                                ": scale and offset must be finite and the scale non-zero");
    }
    for (int i = 0; i < 6; ++i)
      layout.bounds[i] = Load<double>(h + 179 + 8 * i);
    if (minor < 4) return Status::Ok();
    std::string wide;
    ASBUILT_RETURN_IF_ERROR(source_.Read(375 - 227, wide, "the LAS 1.4 header"));
    const auto* w = reinterpret_cast<const std::uint8_t*>(wide.data());
    const std::uint64_t count64 = Load<std::uint64_t>(w + 247 - 227);
    if (layout.count != 0 && count64 != layout.count)
      return Status::BadInput(name_ + ": byte 247: the 64-bit point count " +
                              std::to_string(count64) + " disagrees with the legacy count " +
                              std::to_string(layout.count) + " at byte 107");
    layout.count = count64;
    return Status::Ok();
  }

  // The point data format: known, uncompressed, its records long enough.
  Status SetFormat(std::uint8_t format_id) {
    if (format_id & 0xC0)
      return Status::Unsupported(name_ + ": byte 104: point data format " +
                                 std::to_string(format_id) +
                                 " has the compression bit set: LAZ must be decompressed first "
                                 "(for example with laszip or pdal translate)");
    if (format_id > 10)
      return Status::BadInput(name_ + ": byte 104: unknown point data format " +
                              std::to_string(format_id));
    format_ = format_id;
    if (record_length_ < kFormats[format_].length)
      return Status::BadInput(name_ + ": byte 105: a point record of " +
                              std::to_string(record_length_) + " bytes is shorter than format " +
                              std::to_string(format_id) + "'s " +
                              std::to_string(kFormats[format_].length));
    return Status::Ok();
  }

  // The point records lie past the header and inside the file.
  Status CheckRecords(const Layout& layout) const {
    if (layout.data_offset < layout.header_size)
      return Status::BadInput(name_ + ": byte 96: the point data offset " +
                              std::to_string(layout.data_offset) + " lies inside the " +
                              std::to_string(layout.header_size) + "-byte header");
    const std::uint64_t end = layout.data_offset + layout.count * record_length_;
    if (layout.count > source_.size() / record_length_ || end > source_.size())
      return Status::BadInput(name_ + ": byte 107: the header declares " +
                              std::to_string(layout.count) + " points of " +
                              std::to_string(record_length_) + " bytes from byte " +
                              std::to_string(layout.data_offset) + ", more than the file's " +
                              std::to_string(source_.size()) + " bytes hold");
    return Status::Ok();
  }

  // The variable length records end before the points; a LASzip one means compressed points
  // whatever the format id says.
  Status CheckVlrs(const Layout& layout) {
    ASBUILT_RETURN_IF_ERROR(source_.Seek(layout.header_size));
    for (std::uint32_t i = 0; i < layout.vlrs; ++i) {
      const std::uint64_t at = source_.offset();
      if (at + 54 > layout.data_offset)
        return Status::BadInput(name_ + ": byte " + std::to_string(at) +
                                ": variable length record " + std::to_string(i) + " of " +
                                std::to_string(layout.vlrs) + " runs into the point data at byte " +
                                std::to_string(layout.data_offset));
      std::string vlr;
      ASBUILT_RETURN_IF_ERROR(source_.Read(54, vlr, "a variable length record header"));
      const auto* v = reinterpret_cast<const std::uint8_t*>(vlr.data());
      const std::string user(reinterpret_cast<const char*>(v + 2),
                             strnlen(reinterpret_cast<const char*>(v + 2), 16));
      const std::uint16_t record = Load<std::uint16_t>(v + 18);
      const std::uint16_t length = Load<std::uint16_t>(v + 20);
      if (user == "laszip encoded" || record == 22204) {
        // The format byte decides (SetFormat refused a compressed one): a decompressor that
        // cleared the compression bit but kept the record leaves plain records behind it.
        notes_.push_back(name_ + ": byte " + std::to_string(at) +
                         ": a stray LASzip record (\"laszip encoded\" " + std::to_string(record) +
                         ") although the point data format byte says uncompressed: read as "
                         "uncompressed");
      }
      if (source_.offset() + length > layout.data_offset)
        return Status::BadInput(name_ + ": byte " + std::to_string(at) +
                                ": variable length record " + std::to_string(i) +
                                " runs into the point data");
      if (user == "LASF_Spec" && record == 4) {
        ASBUILT_RETURN_IF_ERROR(ReadExtraBytes(length, at));
        continue;
      }
      ASBUILT_RETURN_IF_ERROR(source_.Skip(length, "a variable length record"));
    }
    return Status::Ok();
  }

  // The descriptors of the extra-bytes VLR (LAS 1.4 §2.5.8: 192 bytes each).
  Status ReadExtraBytes(std::uint16_t length, std::uint64_t at) {
    std::string raw;
    ASBUILT_RETURN_IF_ERROR(source_.Read(length, raw, "the extra bytes record"));
    if (length % 192 != 0)
      return Status::BadInput(name_ + ": byte " + std::to_string(at) +
                              ": an extra bytes record of " + std::to_string(length) +
                              " bytes is no multiple of 192");
    for (std::size_t k = 0; k < length / 192u; ++k) {
      const char* d = raw.data() + 192 * k;
      ExtraBytes e;
      e.data_type = static_cast<std::uint8_t>(d[2]);
      e.options = static_cast<std::uint8_t>(d[3]);
      e.name.assign(d + 4, strnlen(d + 4, 32));
      if (e.data_type > 30)
        return Status::BadInput(name_ + ": byte " + std::to_string(at + 54 + 192 * k + 2) +
                                ": extra bytes '" + e.name + "' of unknown data type " +
                                std::to_string(e.data_type));
      if (e.name.empty()) e.name = "extra_" + std::to_string(k);
      extra_bytes_.push_back(std::move(e));
    }
    return Status::Ok();
  }

  // LAS has no scanner position: the viewpoint is the centre of the header's bounding box, which
  // must be a box unless --origin is given.
  Status SetViewpoint(const Layout& layout) {
    if (layout.count == 0) return Status::Ok();
    const double* bounds = layout.bounds;
    const bool ordered = bounds[1] <= bounds[0] && bounds[3] <= bounds[2] && bounds[5] <= bounds[4];
    const bool box =
        ordered && std::all_of(bounds, bounds + 6, [](double b) { return std::isfinite(b); });
    if (!box && !origin_given_)
      return Status::BadInput(name_ +
                              ": byte 179: the header's bounds are not a box (give "
                              "--origin to bin the points around a chosen point)");
    if (!box) return Status::Ok();
    std::array<double, 16> pose{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    pose[3] = (bounds[0] + bounds[1]) / 2;
    pose[7] = (bounds[2] + bounds[3]) / 2;
    pose[11] = (bounds[4] + bounds[5]) / 2;
    header_.viewpoint = pose;
    header_.viewpoint_from_bounds = true;
    return Status::Ok();
  }

  // 8-bit colour when every one of the first 65536 points has all channels in 0..255.
  Status DecideColourDepth() {
    const int rgb = kFormats[format_].rgb;
    if (rgb < 0 || header_.points == 0) return Status::Ok();
    const std::uint64_t n = std::min<std::uint64_t>(header_.points, 65536);
    std::string bytes;
    ASBUILT_RETURN_IF_ERROR(chunker_->bytes()->Read(static_cast<std::size_t>(n * record_length_),
                                                    bytes, "the point records"));
    eight_bit_colour_ = true;
    for (std::uint64_t i = 0; i < n && eight_bit_colour_; ++i)
      for (int k = 0; k < 3; ++k)
        if (Load<std::uint16_t>(reinterpret_cast<const std::uint8_t*>(bytes.data()) +
                                i * record_length_ + rgb + 2 * k) > 255)
          eight_bit_colour_ = false;
    return Status::Ok();
  }

  ByteSource source_;  // the header's; then the chunker's
  std::optional<RecordChunker> chunker_;
  std::string name_;
  bool origin_given_ = false;
  std::uint8_t format_ = 0;
  std::uint16_t record_length_ = 0;
  double scale_[3] = {1, 1, 1}, offset_[3] = {0, 0, 0};
  bool eight_bit_colour_ = false;
  std::vector<ExtraBytes> extra_bytes_;
  std::vector<std::string> notes_;  // notes(): what the user should know
  std::vector<LasField> fields_;    // the attributes taken from each record
  std::uint32_t flags_at_ = 0;      // formats 0-5: where classification_flags goes
};

}  // namespace

Result<std::unique_ptr<PointReader>> OpenLasReader(const std::string& path, const std::string& name,
                                                   bool origin_given) {
  ASBUILT_ASSIGN_OR_RETURN(ByteSource source, ByteSource::Open(path, name));
  auto reader = std::make_unique<LasReader>(std::move(source), name, origin_given);
  ASBUILT_RETURN_IF_ERROR(reader->Init());
  return std::unique_ptr<PointReader>(std::move(reader));
}

}  // namespace asbuilt
