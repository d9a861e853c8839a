#include "engine/formats/mesh_file_reader.hpp"

#include <bit>
#include <charconv>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>
#include <unordered_map>

namespace asbuilt {
namespace {

// Text split into whitespace-separated tokens, each with its line number; '#' starts a comment
// where the format has comments (OBJ, OFF).
class Tokens {
 public:
  Tokens(std::string_view text, bool comments) : text_(text), comments_(comments) {}

  // The next token on the current line, or nullopt at its end.
  std::optional<std::string_view> OnLine() {
    SkipBlanks();
    if (at_ >= text_.size() || text_[at_] == '\n') return std::nullopt;
    return Take();
  }
  // The first token of the next line that has one (nullopt at the end of the text); the rest of
  // the current line is left behind.
  std::optional<std::string_view> NextLine() {
    while (at_ < text_.size() && text_[at_] != '\n')
      ++at_;
    return Next();
  }
  // The next token on any line.
  std::optional<std::string_view> Next() {
    for (;;) {
      SkipBlanks();
      if (at_ >= text_.size()) return std::nullopt;
      if (text_[at_] != '\n') return Take();
      ++at_;
      ++line_;
    }
  }
  std::uint64_t line() const { return line_; }
  std::size_t offset() const { return at_; }

 private:
  void SkipBlanks() {
    while (at_ < text_.size()) {
      const char c = text_[at_];
      if (comments_ && c == '#') {
        while (at_ < text_.size() && text_[at_] != '\n')
          ++at_;
      } else if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
        ++at_;
      } else {
        return;
      }
    }
  }
  std::string_view Take() {
    const std::size_t start = at_;
    while (at_ < text_.size()) {
      const char c = text_[at_];
      if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v' ||
          (comments_ && c == '#'))
        break;
      ++at_;
    }
    return text_.substr(start, at_ - start);
  }

  std::string_view text_;
  bool comments_;
  std::size_t at_ = 0;
  std::uint64_t line_ = 1;
};

Status TextError(const std::string& name, std::uint64_t line, const std::string& what) {
  return Status::BadInput(name + ":" + std::to_string(line) + ": " + what);
}

Status HeaderError(const std::string& name, const std::string& what) {
  return Status::BadInput(name + ": PLY header: " + what);
}

Status BinaryError(const std::string& name, std::uint64_t offset, const std::string& what) {
  return Status::BadInput(name + ": at byte " + std::to_string(offset) + ": " + what);
}

std::optional<double> ToDouble(std::string_view token) {
  double value = 0;
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (error != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return value;
}

std::optional<std::int64_t> ToInteger(std::string_view token) {
  std::int64_t value = 0;
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (error != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return value;
}

std::string Quoted(std::string_view token) {
  return "'" + std::string(token.substr(0, 40)) + "'";
}

// Appends polygon `corners` as a fan of triangles, dropping those that repeat a vertex.
void AddPolygon(const std::vector<std::uint32_t>& corners, MeshFileData& mesh) {
  if (corners.size() > 3) ++mesh.polygons_fanned;
  for (std::size_t k = 1; k + 1 < corners.size(); ++k) {
    const std::array<std::uint32_t, 3> t{corners[0], corners[k], corners[k + 1]};
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      ++mesh.degenerate_dropped;
      continue;
    }
    mesh.triangles.push_back(t);
  }
}

Status ParseObj(std::string_view data, const std::string& name, MeshFileData& mesh) {
  Tokens tokens(data, true);
  std::vector<std::uint32_t> corners;
  for (auto word = tokens.Next(); word; word = tokens.NextLine()) {
    const std::uint64_t line = tokens.line();
    if (*word == "v") {
      std::array<double, 3> p{};
      for (double& c : p) {
        const auto token = tokens.OnLine();
        if (!token) return TextError(name, line, "a vertex needs x y z");
        const auto value = ToDouble(*token);
        if (!value) return TextError(name, line, Quoted(*token) + " is not a number");
        c = *value;
      }
      mesh.vertices.push_back(p);
    } else if (*word == "f") {
      corners.clear();
      while (const auto token = tokens.OnLine()) {
        const std::string_view index = token->substr(0, token->find('/'));  // v, v/t, v//n, v/t/n
        const auto value = ToInteger(index);
        if (!value || *value == 0)
          return TextError(name, line, Quoted(*token) + " is not a vertex number");
        const std::int64_t count = static_cast<std::int64_t>(mesh.vertices.size());
        const std::int64_t i = *value > 0 ? *value - 1 : count + *value;  // negative: relative
        if (i < 0 || i >= count)
          return TextError(name, line,
                           "vertex " + std::string(index) + " is not among the " +
                               std::to_string(count) + " vertices defined before it");
        corners.push_back(static_cast<std::uint32_t>(i));
      }
      if (corners.size() < 3)
        return TextError(name, line,
                         "a face needs 3 vertices, this one has " + std::to_string(corners.size()));
      AddPolygon(corners, mesh);
    } else if (*word != "vn" && *word != "vt" && *word != "vp" && *word != "o" && *word != "g" &&
               *word != "s" && *word != "usemtl" && *word != "mtllib") {
      ++mesh.elements_skipped;  // lines, points, free-form geometry: not triangles
    }
  }
  return Status::Ok();
}

Status ParseOff(std::string_view data, const std::string& name, MeshFileData& mesh) {
  Tokens tokens(data, true);
  const auto magic = tokens.Next();
  if (!magic || magic->size() < 3 || magic->substr(magic->size() - 3) != "OFF")
    return TextError(name, tokens.line(), "an OFF file starts with OFF");
  std::array<std::int64_t, 3> counts{};
  for (std::int64_t& c : counts) {
    const auto token = tokens.Next();
    if (!token) return TextError(name, tokens.line(), "the file ends before its counts");
    const auto value = ToInteger(*token);
    if (!value || *value < 0)
      return TextError(name, tokens.line(), Quoted(*token) + " is not a count");
    c = *value;
  }
  if (counts[0] > 0xffffffffll)
    return TextError(name, tokens.line(), "more vertices than 32-bit indices hold");
  mesh.vertices.reserve(static_cast<std::size_t>(std::min<std::int64_t>(counts[0], 1 << 24)));
  for (std::int64_t v = 0; v < counts[0]; ++v) {
    std::array<double, 3> p{};
    auto token = tokens.NextLine();
    for (int c = 0; c < 3; ++c) {
      if (c > 0) token = tokens.OnLine();
      if (!token)
        return TextError(name, tokens.line(),
                         "vertex " + std::to_string(v) + " of " + std::to_string(counts[0]) +
                             " needs x y z" + (c == 0 ? " (the file ends)" : ""));
      const auto value = ToDouble(*token);
      if (!value) return TextError(name, tokens.line(), Quoted(*token) + " is not a number");
      p[c] = *value;
    }
    mesh.vertices.push_back(p);
  }
  std::vector<std::uint32_t> corners;
  for (std::int64_t f = 0; f < counts[1]; ++f) {
    const auto first = tokens.NextLine();
    if (!first)
      return TextError(name, tokens.line(),
                       "the file ends after " + std::to_string(f) + " of its " +
                           std::to_string(counts[1]) + " faces");
    const auto n = ToInteger(*first);
    if (!n || *n < 3)
      return TextError(name, tokens.line(), Quoted(*first) + ": a face needs 3 or more corners");
    corners.clear();
    for (std::int64_t k = 0; k < *n; ++k) {
      const auto token = tokens.OnLine();
      if (!token)
        return TextError(name, tokens.line(),
                         "the face has fewer than its " + std::to_string(*n) + " corners");
      const auto i = ToInteger(*token);
      if (!i || *i < 0 || *i >= counts[0])
        return TextError(
            name, tokens.line(),
            Quoted(*token) + " is not a vertex index below " + std::to_string(counts[0]));
      corners.push_back(static_cast<std::uint32_t>(*i));
    }
    AddPolygon(corners, mesh);  // a colour after the corners is left on the line
  }
  return Status::Ok();
}

// ---- PLY ----

enum class PlyType { kI8, kU8, kI16, kU16, kI32, kU32, kF32, kF64 };

std::optional<PlyType> ParsePlyType(std::string_view s) {
  if (s == "char" || s == "int8") return PlyType::kI8;
  if (s == "uchar" || s == "uint8") return PlyType::kU8;
  if (s == "short" || s == "int16") return PlyType::kI16;
  if (s == "ushort" || s == "uint16") return PlyType::kU16;
  if (s == "int" || s == "int32") return PlyType::kI32;
  if (s == "uint" || s == "uint32") return PlyType::kU32;
  if (s == "float" || s == "float32") return PlyType::kF32;
  if (s == "double" || s == "float64") return PlyType::kF64;
  return std::nullopt;
}

std::size_t PlySize(PlyType t) {
  switch (t) {
    case PlyType::kI8:
    case PlyType::kU8:
      return 1;
    case PlyType::kI16:
    case PlyType::kU16:
      return 2;
    case PlyType::kI32:
    case PlyType::kU32:
    case PlyType::kF32:
      return 4;
    case PlyType::kF64:
      return 8;
  }
  return 1;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kF32;
  bool list = false;
  PlyType count_type = PlyType::kU8;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

enum class PlyEncoding { kAscii, kLittle, kBig };

// Reads the values of a PLY body, binary or ascii, and says where an error is.
class PlyValues {
 public:
  PlyValues(std::string_view body, std::size_t body_offset, PlyEncoding encoding,
            const std::string& name)
      : body_(body), base_(body_offset), encoding_(encoding), name_(name), tokens_(body, false) {}

  Result<double> Read(PlyType type, const char* what) {
    if (encoding_ == PlyEncoding::kAscii) {
      const auto token = tokens_.Next();
      if (!token) return Error(std::string("the file ends before ") + what);
      const auto value = ToDouble(*token);
      if (!value) return Error(Quoted(*token) + " is not a number (" + what + ")");
      return *value;
    }
    const std::size_t size = PlySize(type);
    if (at_ + size > body_.size()) return Error(std::string("the file ends before ") + what);
    unsigned char bytes[8];
    std::memcpy(bytes, body_.data() + at_, size);
    at_ += size;
    const bool swap = (encoding_ == PlyEncoding::kBig) != (std::endian::native == std::endian::big);
    if (swap)
      for (std::size_t i = 0; i < size / 2; ++i)
        std::swap(bytes[i], bytes[size - 1 - i]);
    return Decode(type, bytes);
  }
  Status Error(const std::string& what) const {
    if (encoding_ == PlyEncoding::kAscii)
      return TextError(name_, header_lines_ + tokens_.line(), what);
    return BinaryError(name_, base_ + at_, what);
  }
  void set_header_lines(std::uint64_t n) { header_lines_ = n; }

 private:
  static double Decode(PlyType type, const unsigned char* b) {
    switch (type) {
      case PlyType::kI8:
        return static_cast<double>(static_cast<std::int8_t>(b[0]));
      case PlyType::kU8:
        return b[0];
      case PlyType::kI16: {
        std::int16_t v;
        std::memcpy(&v, b, 2);
        return v;
      }
      case PlyType::kU16: {
        std::uint16_t v;
        std::memcpy(&v, b, 2);
        return v;
      }
      case PlyType::kI32: {
        std::int32_t v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case PlyType::kU32: {
        std::uint32_t v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case PlyType::kF32: {
        float v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case PlyType::kF64: {
        double v;
        std::memcpy(&v, b, 8);
        return v;
      }
    }
    return 0;
  }

  std::string_view body_;
  std::size_t base_;
  PlyEncoding encoding_;
  const std::string& name_;
  Tokens tokens_;
  std::size_t at_ = 0;
  std::uint64_t header_lines_ = 0;
};

struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::kAscii;
  std::vector<PlyElement> elements;
  std::size_t body_offset = 0;
  std::uint64_t lines = 0;
};

Result<PlyHeader> ParsePlyHeader(std::string_view data, const std::string& name) {
  PlyHeader header;
  std::size_t at = 0;
  bool format_seen = false;
  for (std::uint64_t line = 1;; ++line) {
    if (at >= data.size()) return TextError(name, line, "the header has no end_header");
    std::size_t end = data.find('\n', at);
    if (end == std::string_view::npos) end = data.size();
    std::string_view text = data.substr(at, end - at);
    if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
    at = end + 1;
    std::istringstream fields{std::string(text)};
    std::string word;
    fields >> word;
    if (line == 1) {
      if (word != "ply") return TextError(name, 1, "a PLY file starts with 'ply'");
      continue;
    }
    if (word == "end_header") {
      header.body_offset = std::min(at, data.size());
      header.lines = line;
      break;
    }
    if (word == "format") {
      std::string encoding;
      fields >> encoding;
      if (encoding == "ascii")
        header.encoding = PlyEncoding::kAscii;
      else if (encoding == "binary_little_endian")
        header.encoding = PlyEncoding::kLittle;
      else if (encoding == "binary_big_endian")
        header.encoding = PlyEncoding::kBig;
      else
        return TextError(name, line, "unknown format '" + encoding + "'");
      format_seen = true;
    } else if (word == "element") {
      PlyElement element;
      std::string count;
      fields >> element.name >> count;
      const auto n = ToInteger(count);
      if (element.name.empty() || !n || *n < 0)
        return TextError(name, line, "an element needs a name and a count");
      element.count = static_cast<std::uint64_t>(*n);
      header.elements.push_back(std::move(element));
    } else if (word == "property") {
      if (header.elements.empty()) return TextError(name, line, "a property before any element");
      PlyProperty property;
      std::string type;
      fields >> type;
      if (type == "list") {
        std::string count_type;
        fields >> count_type >> type;
        const auto ct = ParsePlyType(count_type);
        if (!ct) return TextError(name, line, "unknown list count type '" + count_type + "'");
        property.list = true;
        property.count_type = *ct;
      }
      const auto t = ParsePlyType(type);
      if (!t) return TextError(name, line, "unknown property type '" + type + "'");
      property.type = *t;
      fields >> property.name;
      header.elements.back().properties.push_back(std::move(property));
    } else if (word != "comment" && word != "obj_info" && !word.empty()) {
      return TextError(name, line, "unknown header line '" + std::string(text.substr(0, 40)) + "'");
    }
  }
  if (!format_seen) return HeaderError(name, "the header has no format line");
  return header;
}

int FindProperty(const PlyElement& e, std::initializer_list<const char*> names) {
  for (std::size_t i = 0; i < e.properties.size(); ++i)
    for (const char* n : names)
      if (e.properties[i].name == n) return static_cast<int>(i);
  return -1;
}

Status ParsePly(std::string_view data, const std::string& name, MeshFileData& mesh) {
  ASBUILT_ASSIGN_OR_RETURN(const PlyHeader header, ParsePlyHeader(data, name));
  mesh.binary = header.encoding != PlyEncoding::kAscii;
  PlyValues values(data.substr(header.body_offset), header.body_offset, header.encoding, name);
  values.set_header_lines(header.lines);
  std::vector<std::uint32_t> corners;
  bool vertices_seen = false;
  for (const PlyElement& e : header.elements) {
    const bool is_vertex = e.name == "vertex", is_face = e.name == "face";
    const int xyz[3] = {FindProperty(e, {"x"}), FindProperty(e, {"y"}), FindProperty(e, {"z"})};
    const int list = FindProperty(e, {"vertex_indices", "vertex_index"});
    if (is_vertex && (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0))
      return HeaderError(name, "the vertex element lacks x, y or z");
    if (is_face && (list < 0 || !e.properties[list].list))
      return HeaderError(name, "the face element lacks a list vertex_indices");
    if (is_vertex) {
      if (e.count > 0xffffffffull)
        return HeaderError(name, "more vertices than 32-bit indices hold");
      vertices_seen = true;
    }
    if (is_face && !vertices_seen)
      return HeaderError(name, "the face element comes before the vertices");
    if (!is_vertex && !is_face) mesh.elements_skipped += e.count;
    for (std::uint64_t r = 0; r < e.count; ++r) {
      std::array<double, 3> p{};
      corners.clear();
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const PlyProperty& prop = e.properties[k];
        if (!prop.list) {
          ASBUILT_ASSIGN_OR_RETURN(const double v, values.Read(prop.type, prop.name.c_str()));
          for (int c = 0; c < 3; ++c)
            if (is_vertex && xyz[c] == static_cast<int>(k)) p[c] = v;
          continue;
        }
        ASBUILT_ASSIGN_OR_RETURN(const double n, values.Read(prop.count_type, "a list count"));
        if (!(n >= 0) || n > 1e6 || n != static_cast<double>(static_cast<std::int64_t>(n)))
          return values.Error("a list count of " + std::to_string(n));
        const bool corners_list = is_face && list == static_cast<int>(k);
        if (corners_list && n < 3)
          return values.Error("face " + std::to_string(r) + " has " +
                              std::to_string(static_cast<int>(n)) + " corners; a face needs 3");
        for (std::int64_t i = 0; i < static_cast<std::int64_t>(n); ++i) {
          ASBUILT_ASSIGN_OR_RETURN(const double v, values.Read(prop.type, "a list entry"));
          if (!corners_list) continue;
          if (!(v >= 0) || v >= static_cast<double>(mesh.vertices.size()) ||
              v != static_cast<double>(static_cast<std::int64_t>(v)))
            return values.Error("face " + std::to_string(r) + " names vertex " +
                                std::to_string(static_cast<std::int64_t>(v)) + " of " +
                                std::to_string(mesh.vertices.size()));
          corners.push_back(static_cast<std::uint32_t>(v));
        }
      }
      if (is_vertex) mesh.vertices.push_back(p);
      if (is_face) AddPolygon(corners, mesh);
    }
  }
  if (!vertices_seen) return HeaderError(name, "the file has no vertex element");
  return Status::Ok();
}

// ---- STL ----

struct BitKey {
  std::array<std::uint64_t, 3> bits;
  bool operator==(const BitKey&) const = default;
};
struct BitKeyHash {
  std::size_t operator()(const BitKey& k) const {
    return std::hash<std::uint64_t>()(k.bits[0] * 0x9E3779B97F4A7C15ull ^ k.bits[1] * 31 ^
                                      (k.bits[2] << 1));
  }
};

class Welder {
 public:
  explicit Welder(MeshFileData& mesh) : mesh_(mesh) {}
  std::uint32_t Add(const std::array<double, 3>& p) {
    const BitKey key{{std::bit_cast<std::uint64_t>(p[0]), std::bit_cast<std::uint64_t>(p[1]),
                      std::bit_cast<std::uint64_t>(p[2])}};
    const auto [it, added] =
        index_.try_emplace(key, static_cast<std::uint32_t>(mesh_.vertices.size()));
    if (added)
      mesh_.vertices.push_back(p);
    else
      ++mesh_.duplicates_welded;
    return it->second;
  }

 private:
  MeshFileData& mesh_;
  std::unordered_map<BitKey, std::uint32_t, BitKeyHash> index_;
};

Status ParseBinaryStl(std::string_view data, MeshFileData& mesh) {
  std::uint32_t count = 0;
  std::memcpy(&count, data.data() + 80, 4);
  Welder welder(mesh);
  std::vector<std::uint32_t> corners(3);
  for (std::uint32_t t = 0; t < count; ++t) {
    float record[12];
    std::memcpy(record, data.data() + 84 + 50 * std::size_t{t}, 48);
    for (int c = 0; c < 3; ++c)
      corners[c] = welder.Add({record[3 + 3 * c], record[4 + 3 * c], record[5 + 3 * c]});
    AddPolygon(corners, mesh);
  }
  return Status::Ok();
}

Status ParseAsciiStl(std::string_view data, const std::string& name, MeshFileData& mesh) {
  Tokens tokens(data, false);
  const auto expect = [&](std::optional<std::string_view> token, const char* word) -> Status {
    if (token && *token == word) return Status::Ok();
    return TextError(name, tokens.line(),
                     std::string("expected '") + word + "', found " +
                         (token ? Quoted(*token) : std::string("the end of the file")));
  };
  auto word = tokens.Next();
  ASBUILT_RETURN_IF_ERROR(expect(word, "solid"));
  Welder welder(mesh);
  std::vector<std::uint32_t> corners;
  word = tokens.NextLine();  // past the solid's name
  while (word) {
    if (*word == "endsolid") {  // another solid may follow
      word = tokens.NextLine();
      if (!word) break;
      ASBUILT_RETURN_IF_ERROR(expect(word, "solid"));
      word = tokens.NextLine();
      continue;
    }
    ASBUILT_RETURN_IF_ERROR(expect(word, "facet"));
    ASBUILT_RETURN_IF_ERROR(expect(tokens.NextLine(), "outer"));
    ASBUILT_RETURN_IF_ERROR(expect(tokens.OnLine(), "loop"));
    corners.clear();
    for (word = tokens.Next(); word && *word == "vertex"; word = tokens.Next()) {
      std::array<double, 3> p{};
      for (double& c : p) {
        const auto token = tokens.OnLine();
        if (!token) return TextError(name, tokens.line(), "a vertex needs x y z");
        const auto value = ToDouble(*token);
        if (!value) return TextError(name, tokens.line(), Quoted(*token) + " is not a number");
        c = *value;
      }
      corners.push_back(welder.Add(p));
    }
    ASBUILT_RETURN_IF_ERROR(expect(word, "endloop"));
    if (corners.size() < 3)
      return TextError(name, tokens.line(),
                       "a facet needs 3 vertices, this one has " + std::to_string(corners.size()));
    AddPolygon(corners, mesh);
    ASBUILT_RETURN_IF_ERROR(expect(tokens.Next(), "endfacet"));
    word = tokens.Next();
  }
  return Status::Ok();
}

Status ParseStl(std::string_view data, const std::string& name, MeshFileData& mesh) {
  if (data.size() >= 84) {
    std::uint32_t count = 0;
    std::memcpy(&count, data.data() + 80, 4);
    if (data.size() == 84 + 50 * std::uint64_t{count}) {
      mesh.binary = true;
      return ParseBinaryStl(data, mesh);
    }
  }
  if (data.substr(0, 5) == "solid") return ParseAsciiStl(data, name, mesh);
  if (data.size() < 84) return BinaryError(name, data.size(), "shorter than a binary STL header");
  std::uint32_t count = 0;
  std::memcpy(&count, data.data() + 80, 4);
  return BinaryError(name, 80,
                     "binary STL of " + std::to_string(count) + " triangles needs " +
                         std::to_string(84 + 50 * std::uint64_t{count}) + " bytes, the file has " +
                         std::to_string(data.size()));
}

}  // namespace

Result<MeshFileData> ParseMeshFile(std::string_view data, MeshFileFormat format,
                                   const std::string& name) {
  MeshFileData mesh;
  mesh.format = format;
  switch (format) {
    case MeshFileFormat::kObj:
      ASBUILT_RETURN_IF_ERROR(ParseObj(data, name, mesh));
      break;
    case MeshFileFormat::kOff:
      ASBUILT_RETURN_IF_ERROR(ParseOff(data, name, mesh));
      break;
    case MeshFileFormat::kPly:
      ASBUILT_RETURN_IF_ERROR(ParsePly(data, name, mesh));
      break;
    case MeshFileFormat::kStl:
      ASBUILT_RETURN_IF_ERROR(ParseStl(data, name, mesh));
      break;
  }
  return mesh;
}

Result<MeshFileData> ReadMeshFile(const std::string& path) {
  ASBUILT_ASSIGN_OR_RETURN(const MeshFileFormat format, ParseMeshFileFormat(path));
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::NotFound("cannot open mesh file '" + path + "'");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return Status::IoError("cannot read mesh file '" + path + "'");
  return ParseMeshFile(buffer.str(), format, path);
}

}  // namespace asbuilt
