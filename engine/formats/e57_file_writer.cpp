#include "engine/formats/e57_file_writer.hpp"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <ctime>
#include <limits>
#include <random>

#include "storage/image_blob.hpp"

namespace asbuilt {
namespace {

static_assert(std::endian::native == std::endian::little, "E57 is written as host bytes");

constexpr std::uint64_t kHeaderBytes = 48;  // §6: the file header
constexpr std::size_t kMaxPacket = 65536;   // §9.9-9.11: packetLogicalLengthMinus1 is 16 bits
constexpr double kMargin = 1.0;             // metres around the expected box

template <typename T>
void Put(std::uint8_t* at, T value) {
  std::memcpy(at, &value, sizeof value);
}

std::string Number(double v) {
  char text[32];
  return std::string(text, std::to_chars(text, text + sizeof text, v).ptr);
}

// A String element's text: CDATA, with "]]>" split across two sections.
std::string Cdata(const std::string& text) {
  std::string out = "<![CDATA[";
  for (std::size_t at = 0; at < text.size(); ++at) {
    if (text.compare(at, 3, "]]>") == 0) {
      out += "]]]]><![CDATA[>";
      at += 2;
    } else {
      out += text[at];
    }
  }
  return out + "]]>";
}

std::string Element(const std::string& name, const char* type, const std::string& value) {
  return "<" + name + " type=\"" + type + "\">" + value + "</" + name + ">";
}

std::string Structure(const std::string& name, const std::string& children) {
  return "<" + name + " type=\"Structure\">" + children + "</" + name + ">";
}

// The rotation of a row-major world ← scanner matrix as a unit quaternion w x y z.
std::array<double, 4> Quaternion(const std::array<double, 16>& m) {
  const double r00 = m[0], r01 = m[1], r02 = m[2], r10 = m[4], r11 = m[5], r12 = m[6], r20 = m[8],
               r21 = m[9], r22 = m[10];
  const double trace = r00 + r11 + r22;
  std::array<double, 4> q;
  if (trace > 0) {
    const double s = 2 * std::sqrt(1 + trace);
    q = {s / 4, (r21 - r12) / s, (r02 - r20) / s, (r10 - r01) / s};
  } else if (r00 > r11 && r00 > r22) {
    const double s = 2 * std::sqrt(1 + r00 - r11 - r22);
    q = {(r21 - r12) / s, s / 4, (r01 + r10) / s, (r02 + r20) / s};
  } else if (r11 > r22) {
    const double s = 2 * std::sqrt(1 + r11 - r00 - r22);
    q = {(r02 - r20) / s, (r01 + r10) / s, s / 4, (r12 + r21) / s};
  } else {
    const double s = 2 * std::sqrt(1 + r22 - r00 - r11);
    q = {(r10 - r01) / s, (r02 + r20) / s, (r12 + r21) / s, s / 4};
  }
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (double& v : q)
    v /= n;
  if (q[0] < 0)
    for (double& v : q)
      v = -v;
  return q;
}

// Bytes of the word a libE57Format bit-pack decoder reads a field of `bits` in.
std::size_t WordBytes(int bits) {
  return bits == 0 ? 1 : bits <= 8 ? 1 : bits <= 16 ? 2 : bits <= 32 ? 4 : 8;
}

}  // namespace

std::string NewE57Guid() {
  std::random_device device;
  std::mt19937_64 random((std::uint64_t{device()} << 32) ^ device());
  std::uint8_t b[16];
  for (int i = 0; i < 16; i += 8) {
    const std::uint64_t v = random();
    std::memcpy(b + i, &v, 8);
  }
  b[6] = static_cast<std::uint8_t>((b[6] & 0x0F) | 0x40);  // version 4
  b[8] = static_cast<std::uint8_t>((b[8] & 0x3F) | 0x80);  // variant 10
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out = "{";
  for (int i = 0; i < 16; ++i) {
    if (i == 4 || i == 6 || i == 8 || i == 10) out += '-';
    out += kHex[b[i] >> 4];
    out += kHex[b[i] & 15];
  }
  return out + "}";
}

void E57FileWriter::Field::Push(std::int64_t value) {
  std::uint64_t v = static_cast<std::uint64_t>(value) - static_cast<std::uint64_t>(minimum);
  for (int left = bits; left > 0;) {  // at most 56 bits at a time into the pending word
    const int n = std::min(left, 56);
    pending |= (v & ((std::uint64_t{1} << n) - 1)) << pending_bits;
    pending_bits += n;
    v >>= n;
    left -= n;
    for (; pending_bits >= 8; pending_bits -= 8, pending >>= 8)
      bytes.push_back(static_cast<std::uint8_t>(pending));
  }
}

E57FileWriter::E57FileWriter(OutputFile& out) : out_(out), pages_(out), guid_(NewE57Guid()) {}

Status E57FileWriter::Begin() {
  if (!out_.seekable())
    return Status::Unsupported(
        (out_.is_stdout() ? std::string("standard output") : out_.path()) +
        ": E57 completes its header and section lengths at the end and needs a regular file");
  pages_.Keep(0);
  const std::uint8_t header[kHeaderBytes] = {};
  return pages_.Write(header, sizeof header);
}

void E57FileWriter::AddIntegerField(const std::string& name, std::int64_t minimum,
                                    std::int64_t maximum, const std::string& extra) {
  Field f;
  f.name = name;
  f.minimum = minimum;
  f.bits =
      std::bit_width(static_cast<std::uint64_t>(maximum) - static_cast<std::uint64_t>(minimum));
  f.prototype = "<" + name + " type=\"" + (extra.empty() ? "Integer" : "ScaledInteger") +
                "\" minimum=\"" + std::to_string(minimum) + "\" maximum=\"" +
                std::to_string(maximum) + "\"" + extra + "/>";
  fields_.push_back(std::move(f));
}

Status E57FileWriter::BeginScan(const E57ScanFields& scan) {
  scan_ = scan;
  if (scan_.guid.empty()) scan_.guid = NewE57Guid();
  fields_.clear();
  records_ = in_packet_ = 0;
  for (int k = 0; k < 3; ++k) {
    box_.lo[k] = std::numeric_limits<double>::infinity();
    box_.hi[k] = -box_.lo[k];
  }
  // One raw range for the three axes: the expected box plus the margin, in quanta.
  double lo = std::min({scan_.bounds[0], scan_.bounds[1], scan_.bounds[2]}) - kMargin;
  double hi = std::max({scan_.bounds[3], scan_.bounds[4], scan_.bounds[5]}) + kMargin;
  if (!(scan_.quantum > 0 && hi >= lo && (hi - lo) / scan_.quantum < 0x1p52 &&
        std::max(std::abs(lo), std::abs(hi)) / scan_.quantum < 0x1p62))
    return Status::InvalidArgument(out_.path() + ": scan '" + scan_.name +
                                   "': its box does not fit 52-bit integers of quantum " +
                                   Number(scan_.quantum));
  raw_min_ = static_cast<std::int64_t>(std::floor(lo / scan_.quantum));
  raw_max_ = static_cast<std::int64_t>(std::ceil(hi / scan_.quantum));
  const std::string scale = " scale=\"" + Number(scan_.quantum) + "\" offset=\"0\"";
  for (const char* axis : {"cartesianX", "cartesianY", "cartesianZ"})
    AddIntegerField(axis, raw_min_, raw_max_, scale);
  AddIntegerField("intensity", 0, 65535);
  if (scan_.colour)
    for (const char* c : {"colorRed", "colorGreen", "colorBlue"})
      AddIntegerField(c, 0, 255);
  if (scan_.rows > 0 && scan_.columns > 0) {
    AddIntegerField("rowIndex", 0, scan_.rows - 1);
    AddIntegerField("columnIndex", 0, scan_.columns - 1);
  }
  for (const E57ExtraField& e : scan_.extra) {
    if (!e.is_double) {
      AddIntegerField(e.name, e.minimum, e.maximum);
      continue;
    }
    Field f;  // the IEEE bits of each double, 64 a record (§9.5: Float streams are not packed)
    f.name = e.name;
    f.bits = 64;
    f.prototype = "<" + e.name + " type=\"Float\"/>";
    fields_.push_back(std::move(f));
  }
  // Records per packet: a multiple of 64 whose streams fit a packet with their word padding.
  int record_bits = 0;
  for (const Field& f : fields_)
    record_bits += f.bits;
  const std::size_t overhead = 6 + 2 * fields_.size() + 8 * fields_.size() + 4;
  packet_records_ =
      std::max<std::uint64_t>(64, (kMaxPacket - overhead) * 8 /
                                      static_cast<std::size_t>(std::max(record_bits, 1)) / 64 * 64);
  // The section starts on a page of its own, so its header's page is kept for the patch.
  ASBUILT_RETURN_IF_ERROR(pages_.PadToPage());
  section_start_ = pages_.logical();
  pages_.Keep(section_start_);
  const std::uint8_t header[32] = {1};  // section id 1, then lengths patched at EndScan
  ASBUILT_RETURN_IF_ERROR(pages_.Write(header, sizeof header));
  data_start_ = pages_.logical();
  return Status::Ok();
}

Status E57FileWriter::Point(const E57Point& p) {
  std::int64_t raw[3];
  for (int k = 0; k < 3; ++k) {
    const double r = std::round(p.position[k] / scan_.quantum);
    if (!(r >= static_cast<double>(raw_min_) && r <= static_cast<double>(raw_max_)))
      return Status::InvalidArgument(out_.path() + ": scan '" + scan_.name + "' point " +
                                     std::to_string(records_) +
                                     " lies outside the coordinate range its prototype declares");
    raw[k] = static_cast<std::int64_t>(r);
    box_.lo[k] = std::min(box_.lo[k], r * scan_.quantum);
    box_.hi[k] = std::max(box_.hi[k], r * scan_.quantum);
  }
  std::size_t f = 0;
  for (int k = 0; k < 3; ++k)
    fields_[f++].Push(raw[k]);
  fields_[f++].Push(p.intensity);
  if (scan_.colour)
    for (int k = 0; k < 3; ++k)
      fields_[f++].Push(p.rgb[static_cast<std::size_t>(k)]);
  if (scan_.rows > 0 && scan_.columns > 0) {
    if (p.row >= scan_.rows || p.column >= scan_.columns)
      return Status::InvalidArgument(out_.path() + ": scan '" + scan_.name + "' cell (" +
                                     std::to_string(p.column) + ", " + std::to_string(p.row) +
                                     ") is outside its lattice");
    fields_[f++].Push(p.row);
    fields_[f++].Push(p.column);
  }
  for (std::size_t k = 0; k < scan_.extra.size(); ++k)
    fields_[f++].Push(p.extra[k]);
  ++records_;
  if (++in_packet_ == packet_records_) return WritePacket(false);
  return Status::Ok();
}

// One data packet (§9.9-9.11) of the records since the last; `last` pads each stream to its word.
Status E57FileWriter::WritePacket(bool last) {
  std::size_t length = 6 + 2 * fields_.size();
  for (Field& f : fields_) {
    if (last && f.pending_bits > 0) {
      f.bytes.push_back(static_cast<std::uint8_t>(f.pending));
      f.pending = 0;
      f.pending_bits = 0;
    }
    if (last)
      f.bytes.resize((f.bytes.size() + WordBytes(f.bits) - 1) / WordBytes(f.bits) *
                     WordBytes(f.bits));
    length += f.bytes.size();
  }
  length = (length + 3) / 4 * 4;
  if (length > kMaxPacket)
    return Status::Internal(out_.path() + ": an E57 packet of " + std::to_string(length) +
                            " bytes");
  std::vector<std::uint8_t> packet(length, 0);
  packet[0] = 1;  // data packet
  Put<std::uint16_t>(&packet[2], static_cast<std::uint16_t>(length - 1));
  Put<std::uint16_t>(&packet[4], static_cast<std::uint16_t>(fields_.size()));
  std::size_t at = 6 + 2 * fields_.size();
  for (std::size_t i = 0; i < fields_.size(); ++i) {
    std::vector<std::uint8_t>& bytes = fields_[i].bytes;
    Put<std::uint16_t>(&packet[6 + 2 * i], static_cast<std::uint16_t>(bytes.size()));
    std::copy(bytes.begin(), bytes.end(), packet.begin() + static_cast<std::ptrdiff_t>(at));
    at += bytes.size();
    bytes.clear();
  }
  in_packet_ = 0;
  return pages_.Write(packet.data(), packet.size());
}

Status E57FileWriter::EndScan() {
  if (in_packet_ > 0) ASBUILT_RETURN_IF_ERROR(WritePacket(true));
  std::uint8_t lengths[24];
  Put<std::uint64_t>(lengths, pages_.logical() - section_start_);
  Put<std::uint64_t>(lengths + 8, E57PageWriter::ToPhysical(data_start_));
  Put<std::uint64_t>(lengths + 16, 0);  // no index packet
  ASBUILT_RETURN_IF_ERROR(pages_.Patch(section_start_ + 8, lengths, sizeof lengths));
  scans_xml_.push_back(ScanXml());
  return Status::Ok();
}

std::string E57FileWriter::ScanXml() const {
  const auto& m = scan_.pose;
  const std::array<double, 4> q = Quaternion(m);
  std::string x = Element("guid", "String", Cdata(scan_.guid)) +
                  Element("name", "String", Cdata(scan_.name)) +
                  Element("description", "String", Cdata(scan_.description));
  x += Structure("pose", Structure("rotation", Element("w", "Float", Number(q[0])) +
                                                   Element("x", "Float", Number(q[1])) +
                                                   Element("y", "Float", Number(q[2])) +
                                                   Element("z", "Float", Number(q[3]))) +
                             Structure("translation", Element("x", "Float", Number(m[3])) +
                                                          Element("y", "Float", Number(m[7])) +
                                                          Element("z", "Float", Number(m[11]))));
  if (scan_.rows > 0 && scan_.columns > 0) {
    auto integer = [](const char* name, std::int64_t v) {
      return Element(name, "Integer", std::to_string(v));
    };
    x += Structure("indexBounds", integer("rowMinimum", 0) + integer("rowMaximum", scan_.rows - 1) +
                                      integer("columnMinimum", 0) +
                                      integer("columnMaximum", scan_.columns - 1) +
                                      integer("returnMinimum", 0) + integer("returnMaximum", 0));
  }
  if (records_ > 0) {
    std::string bounds;
    for (int k = 0; k < 3; ++k) {
      const std::string axis(1, static_cast<char>('x' + k));
      bounds += Element(axis + "Minimum", "Float", Number(box_.lo[k])) +
                Element(axis + "Maximum", "Float", Number(box_.hi[k]));
    }
    x += Structure("cartesianBounds", bounds);
  }
  x += Structure("intensityLimits", Element("intensityMinimum", "Integer", "0") +
                                        Element("intensityMaximum", "Integer", "65535"));
  if (scan_.colour) {
    std::string limits;
    for (const char* c : {"Red", "Green", "Blue"})
      limits += Element(std::string("color") + c + "Minimum", "Integer", "0") +
                Element(std::string("color") + c + "Maximum", "Integer", "255");
    x += Structure("colorLimits", limits);
  }
  std::string prototype;
  for (const Field& f : fields_)
    prototype += f.prototype;
  x += "<points type=\"CompressedVector\" fileOffset=\"" +
       std::to_string(E57PageWriter::ToPhysical(section_start_)) + "\" recordCount=\"" +
       std::to_string(records_) + "\">" + Structure("prototype", prototype) +
       "<codecs type=\"Vector\" allowHeterogeneousChildren=\"1\"></codecs></points>";
  return Structure("vectorChild", x);
}

Status E57FileWriter::BeginImage(const E57ImageFields& image, std::uint64_t bytes) {
  const std::string& kind = image.representation;
  if (kind != "pinhole" && kind != "spherical" && kind != "cylindrical" &&
      kind != "visualReference")
    return Status::InvalidArgument(out_.path() + ": image '" + image.name +
                                   "': unknown representation '" + kind + "'");
  if (image.encoding != "jpeg" && image.encoding != "png")
    return Status::InvalidArgument(out_.path() + ": image '" + image.name +
                                   "': E57 holds jpeg or png images, not '" + image.encoding + "'");
  image_ = image;
  if (image_.guid.empty()) image_.guid = NewE57Guid();
  if (image_.associated_scan_guid.empty()) image_.associated_scan_guid = scan_.guid;
  image_bytes_ = bytes;
  image_given_ = 0;
  ASBUILT_RETURN_IF_ERROR(pages_.PadTo(4));
  image_start_ = pages_.logical();
  std::uint8_t header[16] = {0};  // section id 0 (a blob), reserved, the section's length
  Put<std::uint64_t>(header + 8, 16 + bytes);
  return pages_.Write(header, sizeof header);
}

Status E57FileWriter::ImageBytes(std::span<const std::uint8_t> bytes) {
  image_given_ += bytes.size();
  return pages_.Write(bytes.data(), bytes.size());
}

Status E57FileWriter::EndImage() {
  if (image_given_ != image_bytes_)
    return Status::InvalidArgument(out_.path() + ": image '" + image_.name +
                                   "': " + std::to_string(image_given_) + " bytes given of the " +
                                   std::to_string(image_bytes_) + " declared");
  images_xml_.push_back(ImageXml());
  return Status::Ok();
}

std::string E57FileWriter::ImageXml() const {
  std::string x =
      Element("guid", "String", Cdata(image_.guid)) + Element("name", "String", Cdata(image_.name));
  if (!image_.associated_scan_guid.empty())
    x += Element("associatedData3DGuid", "String", Cdata(image_.associated_scan_guid));
  if (image_.pose.size() == 7) {
    const auto& p = image_.pose;
    x += Structure("pose", Structure("rotation", Element("w", "Float", Number(p[0])) +
                                                     Element("x", "Float", Number(p[1])) +
                                                     Element("y", "Float", Number(p[2])) +
                                                     Element("z", "Float", Number(p[3]))) +
                               Structure("translation", Element("x", "Float", Number(p[4])) +
                                                            Element("y", "Float", Number(p[5])) +
                                                            Element("z", "Float", Number(p[6]))));
  }
  std::string r = "<" + image_.encoding + "Image type=\"Blob\" fileOffset=\"" +
                  std::to_string(E57PageWriter::ToPhysical(image_start_)) + "\" length=\"" +
                  std::to_string(image_bytes_) + "\"/>" +
                  Element("imageWidth", "Integer", std::to_string(image_.width)) +
                  Element("imageHeight", "Integer", std::to_string(image_.height));
  for (const auto& [name, value] : image_.parameters)
    r += Element(name, "Float", Number(value));
  return Structure("vectorChild", x + Structure(image_.representation + "Representation", r));
}

Status WriteScanImages(const ReadSnapshot& snapshot, const ScanInfo& scan, E57FileWriter& writer) {
  for (std::size_t k = 0; k < scan.images.size(); ++k) {
    const SourceImage& image = scan.images[k];
    if (!image.stored) continue;
    E57ImageFields fields;
    fields.name = image.name;
    fields.guid = image.guid;
    fields.pose = image.pose;
    fields.representation = image.representation;
    fields.encoding = image.encoding;
    fields.width = image.width;
    fields.height = image.height;
    fields.parameters = image.parameters;
    ASBUILT_RETURN_IF_ERROR(writer.BeginImage(fields, image.bytes));
    ASBUILT_RETURN_IF_ERROR(ForEachImageChunk(
        snapshot, scan.id, static_cast<std::uint16_t>(k), image.bytes,
        [&](std::span<const std::uint8_t> bytes) { return writer.ImageBytes(bytes); }));
    ASBUILT_RETURN_IF_ERROR(writer.EndImage());
  }
  return Status::Ok();
}

Status WriteScanImages(const TileStore& store, const ScanInfo& scan, E57FileWriter& writer) {
  if (std::none_of(scan.images.begin(), scan.images.end(),
                   [](const SourceImage& image) { return image.stored; }))
    return Status::Ok();
  ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, store.Snapshot());
  return WriteScanImages(snapshot, scan, writer);
}

Status E57FileWriter::Finish() {
  // GPS seconds: the Unix time from 1980-01-06 plus the 18 leap seconds since.
  const double gps = static_cast<double>(std::time(nullptr)) - 315964800.0 + 18.0;
  std::string xml =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<e57Root type=\"Structure\" xmlns=\"http://www.astm.org/COMMIT/E57/2010-e57-v1.0\">" +
      Element("formatName", "String", Cdata("ASTM E57 3D Imaging Data File")) +
      Element("guid", "String", Cdata(guid_)) + Element("versionMajor", "Integer", "1") +
      Element("versionMinor", "Integer", "0") +
      Element("e57LibraryVersion", "String", Cdata("asbuilt")) +
      Element("coordinateMetadata", "String", Cdata("")) +
      Structure("creationDateTime", Element("dateTimeValue", "Float", Number(gps)) +
                                        Element("isAtomicClockReferenced", "Integer", "0")) +
      "<data3D type=\"Vector\" allowHeterogeneousChildren=\"1\">";
  for (const std::string& scan : scans_xml_)
    xml += scan;
  xml += "</data3D><images2D type=\"Vector\" allowHeterogeneousChildren=\"1\">";
  for (const std::string& image : images_xml_)
    xml += image;
  xml += "</images2D></e57Root>\n";
  ASBUILT_RETURN_IF_ERROR(pages_.PadTo(4));
  const std::uint64_t xml_start = pages_.logical();
  ASBUILT_RETURN_IF_ERROR(pages_.Write(xml.data(), xml.size()));
  ASBUILT_RETURN_IF_ERROR(pages_.Finish());
  std::uint8_t header[kHeaderBytes] = {};
  std::memcpy(header, "ASTM-E57", 8);
  Put<std::uint32_t>(header + 8, 1);   // majorVersion
  Put<std::uint32_t>(header + 12, 0);  // minorVersion
  Put<std::uint64_t>(header + 16, pages_.physical_length());
  Put<std::uint64_t>(header + 24, E57PageWriter::ToPhysical(xml_start));
  Put<std::uint64_t>(header + 32, xml.size());
  Put<std::uint64_t>(header + 40, kE57WritePageSize);
  return pages_.Patch(0, header, sizeof header);
}

}  // namespace asbuilt
