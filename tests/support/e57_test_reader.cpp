#include "tests/support/e57_test_reader.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <pugixml.hpp>
#include <stdexcept>

namespace asbuilt::testing {
namespace {

void Require(bool ok, const std::string& rule) {
  if (!ok) throw std::runtime_error("E57 rule broken: " + rule);
}

template <typename T>
T At(const std::vector<std::uint8_t>& bytes, std::uint64_t offset) {
  Require(offset + sizeof(T) <= bytes.size(), "a read stays inside the data");
  T v;
  std::memcpy(&v, bytes.data() + offset, sizeof v);
  return v;
}

// CRC-32C bit by bit (Castagnoli, reflected 0x82F63B78, initial and final xor 0xFFFFFFFF).
std::uint32_t Crc(const std::uint8_t* p, std::size_t n) {
  std::uint32_t c = 0xFFFFFFFF;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k)
      c = (c & 1) ? (c >> 1) ^ 0x82F63B78 : c >> 1;
  }
  return ~c;
}

std::uint64_t Logical(std::uint64_t physical) {
  Require(physical % 1024 < 1020, "a physical offset points into a page's payload");
  return physical / 1024 * 1020 + physical % 1024;
}

// A number element's value; `otherwise` where the element is absent (optional children default).
double Number(const pugi::xml_node& node, double otherwise = 0) {
  const std::string text = node.child_value();
  return text.empty() ? otherwise : std::stod(text);
}

std::string Text(const pugi::xml_node& node) {
  std::string out;
  for (pugi::xml_node c : node.children())
    if (c.type() == pugi::node_cdata || c.type() == pugi::node_pcdata) out += c.value();
  return out;
}

E57TestField Prototype(const pugi::xml_node& node) {
  E57TestField f;
  f.name = node.name();
  f.type = node.attribute("type").value();
  Require(f.type == "Integer" || f.type == "ScaledInteger" || f.type == "Float",
          "prototype fields are numbers");
  f.single = std::string(node.attribute("precision").value()) == "single";
  f.minimum = node.attribute("minimum").as_double();
  f.maximum = node.attribute("maximum").as_double();
  if (f.type == "ScaledInteger") {
    f.scale = node.attribute("scale").as_double(1.0);
    f.offset = node.attribute("offset").as_double(0.0);
  }
  return f;
}

// The bit streams of a CompressedVector section, one per prototype field (§9.9-9.11).
std::vector<std::vector<std::uint8_t>> Streams(const std::vector<std::uint8_t>& logical,
                                               const E57TestData3D& scan) {
  const std::uint64_t start = Logical(scan.file_offset);
  Require(At<std::uint8_t>(logical, start) == 1, "a CompressedVector section has id 1");
  for (int i = 1; i < 8; ++i)
    Require(At<std::uint8_t>(logical, start + static_cast<std::uint64_t>(i)) == 0,
            "reserved bytes are zero");
  const auto length = At<std::uint64_t>(logical, start + 8);
  Require(length % 4 == 0 && length >= 32, "the section's logical length is a multiple of 4");
  std::uint64_t at = Logical(At<std::uint64_t>(logical, start + 16));
  Require(at >= start + 32 && at <= start + length, "the first data packet is in the section");
  std::vector<std::vector<std::uint8_t>> streams(scan.prototype.size());
  while (at < start + length) {
    const auto type = At<std::uint8_t>(logical, at);
    const std::uint64_t size = At<std::uint16_t>(logical, at + 2) + 1u;
    Require(size % 4 == 0, "a packet's length is a multiple of 4");
    Require(at + size <= start + length, "a packet stays inside its section");
    if (type == 1) {
      const auto count = At<std::uint16_t>(logical, at + 4);
      Require(count == scan.prototype.size(), "a data packet has a buffer per field");
      std::uint64_t data = at + 6 + 2u * count;
      for (std::size_t i = 0; i < count; ++i) {
        const std::uint64_t n = At<std::uint16_t>(logical, at + 6 + 2 * i);
        Require(data + n <= at + size, "buffers lie inside their packet");
        streams[i].insert(streams[i].end(), logical.begin() + static_cast<std::ptrdiff_t>(data),
                          logical.begin() + static_cast<std::ptrdiff_t>(data + n));
        data += n;
      }
    } else {
      Require(type == 0 || type == 2, "packets are index, data or empty packets");
    }
    at += size;
  }
  return streams;
}

// Every record of one field by the bit-pack codec (§9.11).
std::vector<double> Decode(const std::vector<std::uint8_t>& stream, const E57TestField& f,
                           std::uint64_t records) {
  std::vector<double> out;
  if (f.type == "Float") {
    const std::size_t size = f.single ? 4 : 8;
    Require(stream.size() >= records * size, "a Float stream holds every record");
    for (std::uint64_t i = 0; i < records; ++i)
      out.push_back(f.single ? At<float>(stream, i * 4) : At<double>(stream, i * 8));
    return out;
  }
  const auto range = static_cast<std::uint64_t>(std::llround(f.maximum - f.minimum));
  const int bits = std::bit_width(range);
  Require(stream.size() * 8 >= records * static_cast<std::uint64_t>(bits),
          "an integer stream holds every record");
  for (std::uint64_t i = 0, bit = 0; i < records; ++i, bit += static_cast<std::uint64_t>(bits)) {
    std::uint64_t v = 0;
    for (int k = 0; k < bits; ++k) {
      const std::uint64_t b = bit + static_cast<std::uint64_t>(k);
      v |= std::uint64_t{(stream[b / 8] >> (b % 8)) & 1u} << k;
    }
    Require(v <= range, "a value lies within its field's minimum and maximum");
    const double raw = f.minimum + static_cast<double>(v);
    out.push_back(f.type == "ScaledInteger" ? raw * f.scale + f.offset : raw);
  }
  return out;
}

E57TestData3D Data3D(const pugi::xml_node& node, const std::vector<std::uint8_t>& logical) {
  E57TestData3D s;
  Require(std::string(node.attribute("type").value()) == "Structure", "a data3D is a Structure");
  s.guid = Text(node.child("guid"));
  Require(!s.guid.empty(), "a data3D has a guid");
  s.name = Text(node.child("name"));
  if (pugi::xml_node pose = node.child("pose")) {
    s.has_pose = true;
    const char* q[4] = {"w", "x", "y", "z"};
    for (int i = 0; i < 4; ++i)
      s.rotation[static_cast<std::size_t>(i)] =
          Number(pose.child("rotation").child(q[i]), i == 0 ? 1 : 0);
    for (int i = 0; i < 3; ++i)
      s.translation[static_cast<std::size_t>(i)] =
          Number(pose.child("translation").child(q[i + 1]));
  }
  if (pugi::xml_node b = node.child("indexBounds"))
    s.index_bounds = {{std::llround(Number(b.child("rowMinimum"))),
                       std::llround(Number(b.child("rowMaximum"))),
                       std::llround(Number(b.child("columnMinimum"))),
                       std::llround(Number(b.child("columnMaximum")))}};
  if (pugi::xml_node b = node.child("cartesianBounds"))
    s.cartesian_bounds = {{Number(b.child("xMinimum")), Number(b.child("xMaximum")),
                           Number(b.child("yMinimum")), Number(b.child("yMaximum")),
                           Number(b.child("zMinimum")), Number(b.child("zMaximum"))}};
  if (pugi::xml_node b = node.child("intensityLimits"))
    s.intensity_limits = {
        {Number(b.child("intensityMinimum")), Number(b.child("intensityMaximum"))}};
  if (pugi::xml_node b = node.child("colorLimits"))
    s.colour_limits = {{Number(b.child("colorRedMinimum")), Number(b.child("colorRedMaximum")),
                        Number(b.child("colorGreenMinimum")), Number(b.child("colorGreenMaximum")),
                        Number(b.child("colorBlueMinimum")), Number(b.child("colorBlueMaximum"))}};
  const pugi::xml_node points = node.child("points");
  Require(std::string(points.attribute("type").value()) == "CompressedVector",
          "points is a CompressedVector");
  s.file_offset = points.attribute("fileOffset").as_ullong();
  s.record_count = points.attribute("recordCount").as_ullong();
  for (pugi::xml_node f : points.child("prototype").children())
    s.prototype.push_back(Prototype(f));
  Require(!s.prototype.empty(), "a prototype has fields");
  const auto streams = Streams(logical, s);
  for (std::size_t i = 0; i < s.prototype.size(); ++i)
    s.values[s.prototype[i].name] = Decode(streams[i], s.prototype[i], s.record_count);
  return s;
}

}  // namespace

E57TestFile ReadE57ForTest(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in),
                                        std::istreambuf_iterator<char>()};
  Require(bytes.size() % 1024 == 0 && !bytes.empty(), "the file is whole 1024-byte pages");
  E57TestFile f;
  f.pages = bytes.size() / 1024;
  std::vector<std::uint8_t> logical;
  for (std::uint64_t page = 0; page < f.pages; ++page) {
    const std::uint8_t* p = bytes.data() + page * 1024;
    const std::uint32_t stored = std::uint32_t{p[1020]} << 24 | std::uint32_t{p[1021]} << 16 |
                                 std::uint32_t{p[1022]} << 8 | p[1023];
    Require(Crc(p, 1020) == stored, "page " + std::to_string(page) + "'s CRC-32C matches");
    logical.insert(logical.end(), p, p + 1020);
  }
  Require(std::memcmp(bytes.data(), "ASTM-E57", 8) == 0, "the signature is ASTM-E57");
  f.major = At<std::uint32_t>(logical, 8);
  f.minor = At<std::uint32_t>(logical, 12);
  f.physical_length = At<std::uint64_t>(logical, 16);
  f.xml_offset = At<std::uint64_t>(logical, 24);
  f.xml_length = At<std::uint64_t>(logical, 32);
  f.page_size = At<std::uint64_t>(logical, 40);
  Require(f.major == 1 && f.page_size == 1024, "version 1 with 1024-byte pages");
  Require(f.physical_length == bytes.size(), "the header's length is the file's");
  const std::uint64_t xml = Logical(f.xml_offset);
  Require(xml + f.xml_length <= logical.size(), "the XML section is inside the file");
  pugi::xml_document doc;
  Require(doc.load_buffer(logical.data() + xml, f.xml_length), "the XML section parses");
  const pugi::xml_node root = doc.child("e57Root");
  Require(root && std::string(root.attribute("type").value()) == "Structure",
          "the root is an e57Root Structure");
  f.format_name = Text(root.child("formatName"));
  f.guid = Text(root.child("guid"));
  Require(f.format_name == "ASTM E57 3D Imaging Data File", "formatName names the standard");
  Require(std::stoll(root.child_value("versionMajor")) == 1, "versionMajor is 1");
  const pugi::xml_node data3d = root.child("data3D");
  Require(std::string(data3d.attribute("type").value()) == "Vector", "data3D is a Vector");
  for (pugi::xml_node scan : data3d.children())
    f.scans.push_back(Data3D(scan, logical));
  return f;
}

}  // namespace asbuilt::testing
