#include "tests/support/e57_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace asbuilt::testing {
namespace {

constexpr std::uint64_t kPayload = 1020;

// A bitwise CRC-32C, deliberately independent of the reader's table / SSE4.2 implementation.
std::uint32_t Crc32cBitwise(const std::uint8_t* p, std::size_t n) {
  std::uint32_t c = 0xFFFFFFFF;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k)
      c = (c & 1) ? (c >> 1) ^ 0x82F63B78 : c >> 1;
  }
  return ~c;
}

std::uint64_t Physical(std::uint64_t logical) {
  return logical / kPayload * 1024 + logical % kPayload;
}

// Logical bytes to a file of checksummed pages.
class PagedWriter {
 public:
  explicit PagedWriter(const std::string& path) : path_(path) {
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0) throw std::runtime_error(path + ": cannot create");
    page_.assign(1024, 0);
  }
  ~PagedWriter() {
    if (fd_ >= 0) ::close(fd_);
  }
  std::uint64_t logical() const { return pages_ * kPayload + fill_; }
  void Write(const void* data, std::size_t size) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    while (size > 0) {
      const std::size_t take = std::min<std::size_t>(size, kPayload - fill_);
      std::memcpy(page_.data() + fill_, p, take);
      fill_ += take;
      p += take;
      size -= take;
      if (fill_ == kPayload) Flush();
    }
  }
  void Zeros(std::size_t n) {
    const std::vector<std::uint8_t> zeros(n, 0);
    Write(zeros.data(), n);
  }
  void Align4() { Zeros((4 - logical() % 4) % 4); }
  // Pads the last page and writes it; returns the file length.
  std::uint64_t Finish() {
    if (fill_ > 0) {
      std::fill(page_.begin() + static_cast<std::ptrdiff_t>(fill_), page_.end(), 0);
      fill_ = kPayload;
      Flush();
    }
    return pages_ * 1024;
  }
  // Overwrites bytes already written (re-checksumming their pages).
  void Patch(std::uint64_t logical_offset, const void* data, std::size_t size) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    for (std::size_t i = 0; i < size; ++i) {
      const std::uint64_t l = logical_offset + i;
      const std::uint64_t page = l / kPayload;
      if (page == pages_) {
        page_[l % kPayload] = p[i];
        continue;
      }
      std::uint8_t buffer[1024];
      if (::pread(fd_, buffer, 1024, static_cast<off_t>(page * 1024)) != 1024)
        throw std::runtime_error(path_ + ": read back");
      buffer[l % kPayload] = p[i];
      Seal(buffer);
      if (::pwrite(fd_, buffer, 1024, static_cast<off_t>(page * 1024)) != 1024)
        throw std::runtime_error(path_ + ": write");
    }
  }

 private:
  static void Seal(std::uint8_t* page) {
    const std::uint32_t crc = Crc32cBitwise(page, kPayload);
    for (int i = 0; i < 4; ++i)
      page[kPayload + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(crc >> (24 - 8 * i));
  }
  void Flush() {
    Seal(page_.data());
    if (::pwrite(fd_, page_.data(), 1024, static_cast<off_t>(pages_ * 1024)) != 1024)
      throw std::runtime_error(path_ + ": write");
    ++pages_;
    fill_ = 0;
  }

  std::string path_;
  int fd_ = -1;
  std::vector<std::uint8_t> page_;
  std::size_t fill_ = 0;
  std::uint64_t pages_ = 0;
};

template <typename T>
void PutLe(std::vector<std::uint8_t>& out, T value) {
  for (std::size_t i = 0; i < sizeof(T); ++i)
    out.push_back(static_cast<std::uint8_t>(static_cast<std::uint64_t>(value) >> (8 * i)));
}

// One bytestream: a continuous little-endian bit stream.
struct Stream {
  enum Kind { kFloat32, kFloat64, kInteger } kind = kInteger;
  std::int64_t minimum = 0;
  unsigned bits = 0;
  std::vector<std::uint8_t> bytes;  // pending; the last one may be partial
  std::uint64_t bit = 0;            // bits pending in `bytes`
  void Float32(double v) {
    const auto u = std::bit_cast<std::uint32_t>(static_cast<float>(v));
    PutLe(bytes, u);
    bit += 32;
  }
  void Float64(double v) {
    PutLe(bytes, std::bit_cast<std::uint64_t>(v));
    bit += 64;
  }
  void Integer(std::int64_t v) {
    std::uint64_t u = static_cast<std::uint64_t>(v) - static_cast<std::uint64_t>(minimum);
    for (unsigned left = bits; left > 0;) {
      if (bit % 8 == 0) bytes.push_back(0);
      const unsigned at = static_cast<unsigned>(bit % 8), take = std::min(8 - at, left);
      bytes.back() = static_cast<std::uint8_t>(bytes.back() | ((u & ((1u << take) - 1)) << at));
      u >>= take;
      bit += take;
      left -= take;
    }
  }
  void Value(double v) {
    if (kind == kFloat32)
      Float32(v);
    else if (kind == kFloat64)
      Float64(v);
    else
      Integer(static_cast<std::int64_t>(std::llround(v)));
  }
  // Takes the complete bytes (all of them when `final`).
  std::vector<std::uint8_t> Take(bool final) {
    const std::size_t whole = final ? bytes.size() : static_cast<std::size_t>(bit / 8);
    std::vector<std::uint8_t> out(bytes.begin(),
                                  bytes.begin() + static_cast<std::ptrdiff_t>(whole));
    bytes.erase(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(whole));
    bit -= std::min<std::uint64_t>(bit, whole * 8);
    if (final) bit = 0;
    return out;
  }
};

unsigned BitsFor(std::int64_t minimum, std::int64_t maximum) {
  return static_cast<unsigned>(
      std::bit_width(static_cast<std::uint64_t>(maximum) - static_cast<std::uint64_t>(minimum)));
}

std::string Number(double v) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

struct Field {
  std::string name, xml;
  Stream stream;
  std::function<double(const E57TestPoint&)> value;
};

std::vector<Field> FieldsOf(const E57TestScan& scan) {
  std::vector<Field> fields;
  auto integer = [&](const std::string& name, std::int64_t min, std::int64_t max,
                     std::function<double(const E57TestPoint&)> value) {
    Field f;
    f.name = name;
    f.xml = "<" + name + " type=\"Integer\" minimum=\"" + std::to_string(min) + "\" maximum=\"" +
            std::to_string(max) + "\"/>";
    f.stream.kind = Stream::kInteger;
    f.stream.minimum = min;
    f.stream.bits = BitsFor(min, max);
    f.value = std::move(value);
    fields.push_back(std::move(f));
  };
  const bool spherical = scan.coordinates == E57Coordinates::kSpherical;
  const char* names[3] = {"cartesianX", "cartesianY", "cartesianZ"};
  const char* spherical_names[3] = {"sphericalRange", "sphericalAzimuth", "sphericalElevation"};
  for (int k = 0; k < 3; ++k) {
    Field f;
    f.name = spherical ? spherical_names[k] : names[k];
    f.value = [k](const E57TestPoint& p) { return k == 0 ? p.a : k == 1 ? p.b : p.c; };
    switch (scan.coordinates) {
      case E57Coordinates::kFloat:
        f.xml = "<" + f.name + " type=\"Float\" precision=\"single\"/>";
        f.stream.kind = Stream::kFloat32;
        break;
      case E57Coordinates::kDouble:
        f.xml = "<" + f.name + " type=\"Float\"/>";
        f.stream.kind = Stream::kFloat64;
        break;
      case E57Coordinates::kSpherical:
        f.xml = "<" + f.name + " type=\"Float\"" + (k == 0 ? "" : " precision=\"single\"") + "/>";
        f.stream.kind = k == 0 ? Stream::kFloat64 : Stream::kFloat32;
        break;
      case E57Coordinates::kScaledInteger: {
        f.xml = "<" + f.name + " type=\"ScaledInteger\" minimum=\"" +
                std::to_string(-scan.raw_limit) + "\" maximum=\"" + std::to_string(scan.raw_limit) +
                "\" scale=\"" + Number(scan.scale) + "\"/>";
        f.stream.kind = Stream::kInteger;
        f.stream.minimum = -scan.raw_limit;
        f.stream.bits = BitsFor(-scan.raw_limit, scan.raw_limit);
        const double scale = scan.scale;
        f.value = [k, scale](const E57TestPoint& p) {
          return (k == 0 ? p.a : k == 1 ? p.b : p.c) / scale;
        };
        break;
      }
    }
    fields.push_back(std::move(f));
  }
  if (scan.invalid_state)
    integer(spherical ? "sphericalInvalidState" : "cartesianInvalidState", 0, 2,
            [](const E57TestPoint& p) { return p.invalid; });
  if (scan.intensity) {
    if (scan.float_intensity) {
      Field f;
      f.name = "intensity";
      f.xml = "<intensity type=\"Float\" precision=\"single\"/>";
      f.stream.kind = Stream::kFloat32;
      f.value = [](const E57TestPoint& p) { return p.intensity; };
      fields.push_back(std::move(f));
    } else {
      integer("intensity", 0, scan.intensity_max,
              [](const E57TestPoint& p) { return p.intensity; });
    }
  }
  if (scan.colour) {
    const char* colour[3] = {"colorRed", "colorGreen", "colorBlue"};
    for (std::size_t k = 0; k < 3; ++k)
      integer(colour[k], 0, 255, [k](const E57TestPoint& p) { return p.rgb[k]; });
  }
  if (scan.returns) {
    integer("returnIndex", 0, 3, [](const E57TestPoint& p) { return p.return_index; });
    integer("returnCount", 1, 4, [](const E57TestPoint& p) { return p.return_count; });
    Field f;
    f.name = "timeStamp";
    f.xml = "<timeStamp type=\"Float\"/>";
    f.stream.kind = Stream::kFloat64;
    f.value = [](const E57TestPoint& p) { return p.time_stamp; };
    fields.push_back(std::move(f));
  }
  if (scan.rows > 0) {
    integer("rowIndex", 0, scan.rows - 1,
            [](const E57TestPoint& p) { return static_cast<double>(p.row); });
    integer("columnIndex", 0, scan.columns - 1,
            [](const E57TestPoint& p) { return static_cast<double>(p.column); });
  }
  return fields;
}

// The compressed vector section of a scan; returns its physical offset.
std::uint64_t WriteSection(PagedWriter& out, const E57TestScan& scan, std::vector<Field>& fields) {
  out.Align4();
  const std::uint64_t start = out.logical();
  out.Zeros(32);
  const std::uint64_t data = out.logical();
  const std::size_t streams = fields.size();
  std::uint64_t packet_index = 0;
  auto packet = [&](bool final) {
    std::vector<std::vector<std::uint8_t>> buffers(streams);
    for (std::size_t s = 0; s < streams; ++s)
      if (final || !scan.one_stream_per_packet || packet_index % streams == s)
        buffers[s] = fields[s].stream.Take(final);
    ++packet_index;
    std::vector<std::uint8_t> bytes;
    bytes.push_back(1);
    bytes.push_back(0);
    PutLe<std::uint16_t>(bytes, 0);
    PutLe<std::uint16_t>(bytes, static_cast<std::uint16_t>(streams));
    for (const auto& b : buffers) {
      if (b.size() > 0xFFFF) throw std::runtime_error("bytestream buffer too large");
      PutLe<std::uint16_t>(bytes, static_cast<std::uint16_t>(b.size()));
    }
    for (const auto& b : buffers)
      bytes.insert(bytes.end(), b.begin(), b.end());
    while (bytes.size() % 4)
      bytes.push_back(0);
    if (bytes.size() > 65536) throw std::runtime_error("data packet too large");
    const auto length_minus_1 = static_cast<std::uint16_t>(bytes.size() - 1);
    bytes[2] = static_cast<std::uint8_t>(length_minus_1);
    bytes[3] = static_cast<std::uint8_t>(length_minus_1 >> 8);
    out.Write(bytes.data(), bytes.size());
  };
  for (std::uint64_t i = 0; i < scan.records;) {
    const std::uint64_t end = std::min<std::uint64_t>(scan.records, i + scan.packet_records);
    for (; i < end; ++i) {
      const E57TestPoint p = scan.point(i);
      for (Field& f : fields)
        f.stream.Value(f.value(p));
    }
    packet(i == scan.records);
  }
  if (scan.records == 0) packet(true);
  std::vector<std::uint8_t> header;
  header.push_back(1);
  header.resize(8, 0);
  PutLe<std::uint64_t>(header, out.logical() - start);
  PutLe<std::uint64_t>(header, Physical(data));
  PutLe<std::uint64_t>(header, 0);
  out.Patch(start, header.data(), header.size());
  return Physical(start);
}

}  // namespace

void WriteE57File(const std::string& path, const std::vector<E57TestScan>& scans,
                  const std::vector<E57TestImage>& images) {
  PagedWriter out(path);
  out.Zeros(48);
  std::string data3d, images2d;
  for (std::size_t s = 0; s < scans.size(); ++s) {
    const E57TestScan& scan = scans[s];
    std::vector<Field> fields = FieldsOf(scan);
    const std::uint64_t offset = WriteSection(out, scan, fields);
    const std::string guid = scan.guid.empty() ? "{scan-" + std::to_string(s) + "}" : scan.guid;
    data3d += "<vectorChild type=\"Structure\"><guid type=\"String\"><![CDATA[" + guid +
              "]]></guid><name type=\"String\"><![CDATA[" + scan.name + "]]></name>";
    if (scan.pose)
      data3d += "<pose type=\"Structure\"><rotation type=\"Structure\"><w type=\"Float\">" +
                Number(scan.rotation[0]) + "</w><x type=\"Float\">" + Number(scan.rotation[1]) +
                "</x><y type=\"Float\">" + Number(scan.rotation[2]) + "</y><z type=\"Float\">" +
                Number(scan.rotation[3]) +
                "</z></rotation><translation type=\"Structure\"><x type=\"Float\">" +
                Number(scan.translation[0]) + "</x><y type=\"Float\">" +
                Number(scan.translation[1]) + "</y><z type=\"Float\">" +
                Number(scan.translation[2]) + "</z></translation></pose>";
    if (scan.intensity && !scan.float_intensity)
      data3d +=
          "<intensityLimits type=\"Structure\"><intensityMinimum type=\"Integer\"/>"
          "<intensityMaximum type=\"Integer\">" +
          std::to_string(scan.intensity_max) + "</intensityMaximum></intensityLimits>";
    if (scan.rows > 0 && scan.index_bounds)
      data3d +=
          "<indexBounds type=\"Structure\"><rowMinimum type=\"Integer\"/><rowMaximum "
          "type=\"Integer\">" +
          std::to_string(scan.rows - 1) +
          "</rowMaximum><columnMinimum type=\"Integer\"/><columnMaximum type=\"Integer\">" +
          std::to_string(scan.columns - 1) + "</columnMaximum></indexBounds>";
    data3d += "<points type=\"CompressedVector\" fileOffset=\"" + std::to_string(offset) +
              "\" recordCount=\"" + std::to_string(scan.records) +
              "\"><prototype type=\"Structure\">";
    for (const Field& f : fields)
      data3d += f.xml;
    data3d +=
        "</prototype><codecs type=\"Vector\" allowHeterogeneousChildren=\"1\"/></points>"
        "</vectorChild>";
  }
  for (const E57TestImage& image : images) {
    out.Align4();
    const std::uint64_t start = out.logical();
    std::vector<std::uint8_t> header;
    header.push_back(image.section_id);
    header.resize(8, 0);
    PutLe<std::uint64_t>(header, 16 + image.bytes.size());
    out.Write(header.data(), header.size());
    out.Write(image.bytes.data(), image.bytes.size());
    images2d += "<vectorChild type=\"Structure\"><guid type=\"String\"><![CDATA[" + image.guid +
                "]]></guid><name type=\"String\"><![CDATA[" + image.name + "]]></name>";
    if (image.pose.size() == 7) {
      auto f = [&](const char* name, double v) {
        return "<" + std::string(name) + " type=\"Float\">" + Number(v) + "</" + name + ">";
      };
      const auto& p = image.pose;
      images2d += "<pose type=\"Structure\"><rotation type=\"Structure\">" + f("w", p[0]) +
                  f("x", p[1]) + f("y", p[2]) + f("z", p[3]) +
                  "</rotation><translation type=\"Structure\">" + f("x", p[4]) + f("y", p[5]) +
                  f("z", p[6]) + "</translation></pose>";
    }
    if (!image.associated_scan_guid.empty())
      images2d += "<associatedData3DGuid type=\"String\"><![CDATA[" + image.associated_scan_guid +
                  "]]></associatedData3DGuid>";
    images2d += "<" + image.representation + "Representation type=\"Structure\"><" +
                image.encoding + "Image type=\"Blob\" fileOffset=\"" +
                std::to_string(Physical(start)) + "\" length=\"" +
                std::to_string(image.bytes.size()) + "\"/><imageWidth type=\"Integer\">" +
                std::to_string(image.width) + "</imageWidth><imageHeight type=\"Integer\">" +
                std::to_string(image.height) + "</imageHeight>";
    for (const auto& [name, value] : image.parameters)
      images2d += "<" + name + " type=\"Float\">" + Number(value) + "</" + name + ">";
    images2d += "</" + image.representation + "Representation></vectorChild>";
  }
  const std::string xml =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<e57Root type=\"Structure\" "
      "xmlns=\"http://www.astm.org/COMMIT/E57/2010-e57-v1.0\">\n<formatName "
      "type=\"String\"><![CDATA[ASTM E57 3D Imaging Data File]]></formatName>\n<guid "
      "type=\"String\"><![CDATA[{asbuilt-test}]]></guid>\n<versionMajor "
      "type=\"Integer\">1</versionMajor>\n<versionMinor type=\"Integer\"/>\n<data3D "
      "type=\"Vector\" allowHeterogeneousChildren=\"1\">" +
      data3d + "</data3D>\n<images2D type=\"Vector\" allowHeterogeneousChildren=\"1\">" + images2d +
      "</images2D>\n</e57Root>\n";
  out.Align4();
  const std::uint64_t xml_start = out.logical();
  out.Write(xml.data(), xml.size());
  const std::uint64_t length = out.Finish();
  std::vector<std::uint8_t> header;
  for (char c : std::string("ASTM-E57"))
    header.push_back(static_cast<std::uint8_t>(c));
  PutLe<std::uint32_t>(header, 1);
  PutLe<std::uint32_t>(header, 0);
  PutLe<std::uint64_t>(header, length);
  PutLe<std::uint64_t>(header, Physical(xml_start));
  PutLe<std::uint64_t>(header, xml.size());
  PutLe<std::uint64_t>(header, 1024);
  out.Patch(0, header.data(), header.size());
}

}  // namespace asbuilt::testing
