#include "engine/ingest/formats/e57_xml.hpp"

#include <bit>
#include <charconv>
#include <cmath>
#include <limits>
#include <pugixml.hpp>

#include "engine/ingest/formats/point_reader.hpp"
#include "engine/ingest/sources/text_numbers.hpp"

namespace asbuilt {
namespace {

constexpr int kMaxDepth = 64;  // deeper trees are not E57 (and would recurse without bound)

std::string_view Trim(std::string_view text) {
  const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
  while (!text.empty() && blank(text.front()))
    text.remove_prefix(1);
  while (!text.empty() && blank(text.back()))
    text.remove_suffix(1);
  return text;
}

bool IsKnownType(std::string_view type) {
  return type == "Integer" || type == "ScaledInteger" || type == "Float" || type == "String" ||
         type == "Structure" || type == "Vector" || type == "CompressedVector" || type == "Blob";
}

unsigned BitsNeeded(std::int64_t minimum, std::int64_t maximum) {
  const std::uint64_t span =
      static_cast<std::uint64_t>(maximum) - static_cast<std::uint64_t>(minimum);
  return static_cast<unsigned>(std::bit_width(span));
}

class Parser {
 public:
  explicit Parser(const std::string& name) : name_(name) {}

  Status Error(const pugi::xml_node& node, const std::string& path,
               const std::string& problem) const {
    const std::ptrdiff_t at = node.offset_debug();
    return Status::BadInput(name_ + ": XML byte " + std::to_string(at < 0 ? 0 : at) + ": " + path +
                            ": " + problem);
  }

  static std::string_view Type(const pugi::xml_node& node) {
    return node.attribute("type").value();
  }

  // Every element typed with a type of the standard.
  Status CheckTypes(const pugi::xml_node& node, const std::string& path, int depth) const {
    if (depth > kMaxDepth) return Error(node, path, "nested deeper than 64 levels");
    const std::string_view type = Type(node);
    if (type.empty()) return Error(node, path, "element has no type attribute");
    if (!IsKnownType(type))
      return Error(node, path, "unknown element type '" + std::string(type) + "'");
    for (const pugi::xml_node& child : node.children()) {
      if (child.type() != pugi::node_element) continue;
      if (type != "Structure" && type != "Vector" && type != "CompressedVector")
        return Error(child, path, "a " + std::string(type) + " element cannot have children");
      ASBUILT_RETURN_IF_ERROR(CheckTypes(child, path + "/" + child.name(), depth + 1));
    }
    return Status::Ok();
  }

  Result<std::int64_t> ParseInteger(const pugi::xml_node& node, const std::string& path,
                                    std::string_view text, const char* what) const {
    text = Trim(text);
    if (text.empty()) return std::int64_t{0};
    if (text.front() == '+') text.remove_prefix(1);
    std::int64_t value = 0;
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (error == std::errc::result_out_of_range)
      return Error(node, path,
                   std::string(what) + " '" + std::string(text) +
                       "' does not fit 64 bits (bit widths over 64 are not allowed)");
    if (error != std::errc() || end != text.data() + text.size())
      return Error(node, path,
                   std::string(what) + " '" + std::string(text) + "' is not an integer");
    return value;
  }

  Result<double> ParseFloat(const pugi::xml_node& node, const std::string& path,
                            std::string_view text, const char* what) const {
    text = Trim(text);
    if (text.empty()) return 0.0;
    double value = 0;
    if (!ParseNumber(text, value))
      return Error(node, path, std::string(what) + " '" + std::string(text) + "' is not a number");
    return value;
  }

  // The value of an Integer element, checked against its own limits.
  Result<std::int64_t> Integer(const pugi::xml_node& node, const std::string& path) const {
    if (Type(node) != "Integer") return Error(node, path, "expected an Integer element");
    ASBUILT_ASSIGN_OR_RETURN(const std::int64_t value,
                             ParseInteger(node, path, node.child_value(), "value"));
    auto [minimum, maximum] = IntegerLimits(node, path);
    ASBUILT_RETURN_IF_ERROR(minimum.status());
    ASBUILT_RETURN_IF_ERROR(maximum.status());
    if (value < *minimum || value > *maximum)
      return Error(node, path, "value " + std::to_string(value) + " outside its limits");
    return value;
  }

  std::pair<Result<std::int64_t>, Result<std::int64_t>> IntegerLimits(
      const pugi::xml_node& node, const std::string& path) const {
    const pugi::xml_attribute min = node.attribute("minimum"), max = node.attribute("maximum");
    Result<std::int64_t> minimum = std::numeric_limits<std::int64_t>::min();
    Result<std::int64_t> maximum = std::numeric_limits<std::int64_t>::max();
    if (min) minimum = ParseInteger(node, path, min.value(), "minimum");
    if (max) maximum = ParseInteger(node, path, max.value(), "maximum");
    if (minimum.ok() && maximum.ok() && *minimum > *maximum)
      maximum = Error(
          node, path,
          "minimum " + std::to_string(*minimum) + " exceeds maximum " + std::to_string(*maximum));
    return {std::move(minimum), std::move(maximum)};
  }

  // A number from an Integer, ScaledInteger or Float element (writers are not always strict about
  // which of them a quantity such as a limit uses).
  Result<double> Number(const pugi::xml_node& node, const std::string& path) const {
    const std::string_view type = Type(node);
    if (type == "Float") return ParseFloat(node, path, node.child_value(), "value");
    if (type == "Integer") {
      ASBUILT_ASSIGN_OR_RETURN(const std::int64_t value, Integer(node, path));
      return static_cast<double>(value);
    }
    if (type == "ScaledInteger") {
      ASBUILT_ASSIGN_OR_RETURN(const std::int64_t raw,
                               ParseInteger(node, path, node.child_value(), "value"));
      ASBUILT_ASSIGN_OR_RETURN(const double scale, Scale(node, path));
      ASBUILT_ASSIGN_OR_RETURN(const double offset,
                               ParseFloat(node, path, node.attribute("offset").value(), "offset"));
      return static_cast<double>(raw) * scale + offset;
    }
    return Error(node, path, "expected a number, found a " + std::string(type));
  }

  Result<double> Scale(const pugi::xml_node& node, const std::string& path) const {
    const pugi::xml_attribute attribute = node.attribute("scale");
    if (!attribute) return 1.0;
    ASBUILT_ASSIGN_OR_RETURN(const double scale,
                             ParseFloat(node, path, attribute.value(), "scale"));
    if (scale == 0 || !std::isfinite(scale))
      return Error(node, path, "scale must be finite and non-zero");
    return scale;
  }

  // The child `name` as a number, or `fallback` when absent.
  Result<double> ChildNumber(const pugi::xml_node& parent, const std::string& path,
                             const char* name, double fallback) const {
    const pugi::xml_node child = parent.child(name);
    if (!child) return fallback;
    return Number(child, path + "/" + name);
  }

  Result<std::string> String(const pugi::xml_node& node, const std::string& path) const {
    if (Type(node) != "String") return Error(node, path, "expected a String element");
    return std::string(node.child_value());
  }

  Result<std::uint64_t> Unsigned(const pugi::xml_node& node, const std::string& path,
                                 const char* attribute) const {
    const pugi::xml_attribute a = node.attribute(attribute);
    if (!a) return Error(node, path, std::string("missing attribute ") + attribute);
    std::string_view text = Trim(a.value());
    std::uint64_t value = 0;
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (error != std::errc() || end != text.data() + text.size() || text.empty())
      return Error(node, path,
                   std::string(attribute) + " '" + std::string(text) +
                       "' is not a non-negative 64-bit integer");
    return value;
  }

  // The terminals of a prototype, depth first in document order (= bytestream order).
  Status Prototype(const pugi::xml_node& node, const std::string& path, const std::string& prefix,
                   std::vector<E57Field>& fields) const {
    for (const pugi::xml_node& child : node.children()) {
      if (child.type() != pugi::node_element) continue;
      const std::string child_path = path + "/" + child.name();
      const std::string name = prefix + child.name();
      const std::string_view type = Type(child);
      E57Field field;
      field.name = name;
      if (type == "Structure") {
        ASBUILT_RETURN_IF_ERROR(Prototype(child, child_path, name + "/", fields));
        continue;
      }
      if (type == "Integer" || type == "ScaledInteger") {
        field.type = type == "Integer" ? E57FieldType::kInteger : E57FieldType::kScaledInteger;
        auto [minimum, maximum] = IntegerLimits(child, child_path);
        ASBUILT_RETURN_IF_ERROR(minimum.status());
        ASBUILT_RETURN_IF_ERROR(maximum.status());
        field.minimum = *minimum;
        field.maximum = *maximum;
        field.bits = BitsNeeded(field.minimum, field.maximum);
        if (field.type == E57FieldType::kScaledInteger) {
          ASBUILT_ASSIGN_OR_RETURN(field.scale, Scale(child, child_path));
          ASBUILT_ASSIGN_OR_RETURN(
              field.offset,
              ParseFloat(child, child_path, child.attribute("offset").value(), "offset"));
          if (!std::isfinite(field.offset))
            return Error(child, child_path, "offset must be finite");
        }
      } else if (type == "Float") {
        const std::string_view precision = child.attribute("precision").value();
        if (precision == "single") {
          field.type = E57FieldType::kFloat;
          field.bits = 32;
        } else if (precision.empty() || precision == "double") {
          field.type = E57FieldType::kDouble;
          field.bits = 64;
        } else {
          return Error(
              child, child_path,
              "precision '" + std::string(precision) + "' (E57 floats are single or double)");
        }
        if (child.attribute("minimum")) {
          ASBUILT_ASSIGN_OR_RETURN(
              field.float_minimum,
              ParseFloat(child, child_path, child.attribute("minimum").value(), "minimum"));
        }
        if (child.attribute("maximum")) {
          ASBUILT_ASSIGN_OR_RETURN(
              field.float_maximum,
              ParseFloat(child, child_path, child.attribute("maximum").value(), "maximum"));
        }
      } else if (type == "String") {
        field.type = E57FieldType::kString;
      } else {
        return Error(child, child_path,
                     "a prototype holds Integer, ScaledInteger, Float, String and Structure "
                     "elements, not " +
                         std::string(type));
      }
      fields.push_back(std::move(field));
    }
    return Status::Ok();
  }

  Status Pose(const pugi::xml_node& pose, const std::string& path, E57Scan& scan) const {
    if (Type(pose) != "Structure") return Error(pose, path, "pose must be a Structure");
    if (const pugi::xml_node rotation = pose.child("rotation")) {
      const std::string p = path + "/rotation";
      const char* names[4] = {"w", "x", "y", "z"};
      double norm = 0;
      for (int i = 0; i < 4; ++i) {
        if (!rotation.child(names[i]))
          return Error(rotation, p, std::string("quaternion lacks its ") + names[i]);
        ASBUILT_ASSIGN_OR_RETURN(scan.rotation[static_cast<std::size_t>(i)],
                                 ChildNumber(rotation, p, names[i], 0));
        norm +=
            scan.rotation[static_cast<std::size_t>(i)] * scan.rotation[static_cast<std::size_t>(i)];
      }
      norm = std::sqrt(norm);
      if (!(norm > 1e-9) || !std::isfinite(norm))
        return Error(rotation, p, "the rotation quaternion has no length");
      for (double& q : scan.rotation)
        q /= norm;
    }
    if (const pugi::xml_node translation = pose.child("translation")) {
      const std::string p = path + "/translation";
      const char* names[3] = {"x", "y", "z"};
      for (int i = 0; i < 3; ++i) {
        ASBUILT_ASSIGN_OR_RETURN(scan.translation[static_cast<std::size_t>(i)],
                                 ChildNumber(translation, p, names[i], 0));
        if (!std::isfinite(scan.translation[static_cast<std::size_t>(i)]))
          return Error(translation, p, "translation is not finite");
      }
    }
    return Status::Ok();
  }

  Result<E57Scan> Scan(const pugi::xml_node& node, const std::string& path,
                       std::uint32_t index) const {
    if (Type(node) != "Structure") return Error(node, path, "a data3D entry must be a Structure");
    E57Scan scan;
    scan.index = index;
    scan.xml_offset = static_cast<std::uint64_t>(std::max<std::ptrdiff_t>(0, node.offset_debug()));
    const pugi::xml_node guid = node.child("guid");
    if (!guid) return Error(node, path, "has no guid");
    ASBUILT_ASSIGN_OR_RETURN(scan.guid, String(guid, path + "/guid"));
    if (const pugi::xml_node name = node.child("name")) {
      ASBUILT_ASSIGN_OR_RETURN(scan.name, String(name, path + "/name"));
    }
    if (const pugi::xml_node description = node.child("description")) {
      ASBUILT_ASSIGN_OR_RETURN(scan.description, String(description, path + "/description"));
    }
    if (const pugi::xml_node pose = node.child("pose"))
      ASBUILT_RETURN_IF_ERROR(Pose(pose, path + "/pose", scan));

    const pugi::xml_node points = node.child("points");
    const std::string points_path = path + "/points";
    if (!points) return Error(node, path, "has no points");
    if (Type(points) != "CompressedVector")
      return Error(points, points_path, "points must be a CompressedVector");
    ASBUILT_ASSIGN_OR_RETURN(scan.points_offset, Unsigned(points, points_path, "fileOffset"));
    ASBUILT_ASSIGN_OR_RETURN(scan.record_count, Unsigned(points, points_path, "recordCount"));
    const pugi::xml_node prototype = points.child("prototype");
    if (!prototype || Type(prototype) != "Structure")
      return Error(points, points_path, "has no Structure prototype");
    ASBUILT_RETURN_IF_ERROR(Prototype(prototype, points_path + "/prototype", "", scan.prototype));
    if (scan.prototype.empty())
      return Error(prototype, points_path + "/prototype", "the prototype has no fields");
    if (const pugi::xml_node codecs = points.child("codecs")) {
      if (Type(codecs) != "Vector") return Error(codecs, points_path, "codecs must be a Vector");
      for (const pugi::xml_node& codec : codecs.children())
        if (codec.type() == pugi::node_element)
          return Status::Unsupported(
              name_ + ": XML byte " +
              std::to_string(std::max<std::ptrdiff_t>(0, codec.offset_debug())) + ": " +
              points_path + "/codecs: only the default bit-pack codec is supported");
    }

    if (const pugi::xml_node bounds = node.child("indexBounds")) {
      const std::string p = path + "/indexBounds";
      E57IndexBounds b;
      ASBUILT_ASSIGN_OR_RETURN(const double row_min, ChildNumber(bounds, p, "rowMinimum", 0));
      ASBUILT_ASSIGN_OR_RETURN(const double row_max, ChildNumber(bounds, p, "rowMaximum", 0));
      ASBUILT_ASSIGN_OR_RETURN(const double col_min, ChildNumber(bounds, p, "columnMinimum", 0));
      ASBUILT_ASSIGN_OR_RETURN(const double col_max, ChildNumber(bounds, p, "columnMaximum", 0));
      for (double v : {row_min, row_max, col_min, col_max})
        if (!(std::abs(v) < 9e15) || v != std::floor(v))
          return Error(bounds, p, "index bounds must be integers");
      b.row_minimum = static_cast<std::int64_t>(row_min);
      b.row_maximum = static_cast<std::int64_t>(row_max);
      b.column_minimum = static_cast<std::int64_t>(col_min);
      b.column_maximum = static_cast<std::int64_t>(col_max);
      if (b.row_minimum > b.row_maximum || b.column_minimum > b.column_maximum)
        return Error(bounds, p, "a minimum exceeds its maximum");
      scan.index_bounds = b;
    }
    if (const pugi::xml_node limits = node.child("intensityLimits")) {
      const std::string p = path + "/intensityLimits";
      E57Limits l;
      ASBUILT_ASSIGN_OR_RETURN(l.minimum, ChildNumber(limits, p, "intensityMinimum", 0));
      ASBUILT_ASSIGN_OR_RETURN(l.maximum, ChildNumber(limits, p, "intensityMaximum", 0));
      if (!std::isfinite(l.minimum) || !std::isfinite(l.maximum))
        return Error(limits, p, "limits must be finite");
      scan.intensity_limits = l;
    }
    if (const pugi::xml_node limits = node.child("colorLimits")) {
      const std::string p = path + "/colorLimits";
      std::array<E57Limits, 3> l;
      const char* names[3][2] = {{"colorRedMinimum", "colorRedMaximum"},
                                 {"colorGreenMinimum", "colorGreenMaximum"},
                                 {"colorBlueMinimum", "colorBlueMaximum"}};
      for (std::size_t c = 0; c < 3; ++c) {
        ASBUILT_ASSIGN_OR_RETURN(l[c].minimum, ChildNumber(limits, p, names[c][0], 0));
        ASBUILT_ASSIGN_OR_RETURN(l[c].maximum, ChildNumber(limits, p, names[c][1], 0));
        if (!std::isfinite(l[c].minimum) || !std::isfinite(l[c].maximum))
          return Error(limits, p, "limits must be finite");
      }
      scan.colour_limits = l;
    }
    if (const pugi::xml_node bounds = node.child("cartesianBounds")) {
      const std::string p = path + "/cartesianBounds";
      std::array<double, 6> b{};
      const char* names[6] = {"xMinimum", "xMaximum", "yMinimum",
                              "yMaximum", "zMinimum", "zMaximum"};
      for (std::size_t i = 0; i < 6; ++i) {
        ASBUILT_ASSIGN_OR_RETURN(b[i], ChildNumber(bounds, p, names[i], 0));
      }
      scan.cartesian_bounds = b;
    }
    return scan;
  }

  Result<E57Image> Image(const pugi::xml_node& node, const std::string& path) const {
    if (Type(node) != "Structure")
      return Error(node, path, "an images2D entry must be a Structure");
    E57Image image;
    if (const pugi::xml_node guid = node.child("guid")) {
      ASBUILT_ASSIGN_OR_RETURN(image.guid, String(guid, path + "/guid"));
    }
    if (const pugi::xml_node name = node.child("name")) {
      ASBUILT_ASSIGN_OR_RETURN(image.name, String(name, path + "/name"));
    }
    if (const pugi::xml_node scan = node.child("associatedData3DGuid")) {
      ASBUILT_ASSIGN_OR_RETURN(image.associated_scan_guid,
                               String(scan, path + "/associatedData3DGuid"));
    }
    if (const pugi::xml_node pose = node.child("pose")) {
      E57Scan posed;
      ASBUILT_RETURN_IF_ERROR(Pose(pose, path + "/pose", posed));
      image.pose.assign(posed.rotation.begin(), posed.rotation.end());
      image.pose.insert(image.pose.end(), posed.translation.begin(), posed.translation.end());
    }
    for (const char* kind : {"pinhole", "spherical", "cylindrical", "visualReference"}) {
      const std::string element = std::string(kind) + "Representation";
      const pugi::xml_node representation = node.child(element.c_str());
      if (!representation) continue;
      const std::string p = path + "/" + element;
      image.representation = kind;
      for (const char* encoding : {"jpeg", "png"}) {
        const std::string blob_name = std::string(encoding) + "Image";
        const pugi::xml_node blob = representation.child(blob_name.c_str());
        if (!blob) continue;
        if (Type(blob) != "Blob") return Error(blob, p + "/" + blob_name, "must be a Blob");
        image.encoding = encoding;
        ASBUILT_ASSIGN_OR_RETURN(image.blob_offset,
                                 Unsigned(blob, p + "/" + blob_name, "fileOffset"));
        ASBUILT_ASSIGN_OR_RETURN(image.blob_bytes, Unsigned(blob, p + "/" + blob_name, "length"));
      }
      image.has_mask = static_cast<bool>(representation.child("imageMask"));
      ASBUILT_ASSIGN_OR_RETURN(const double width, ChildNumber(representation, p, "imageWidth", 0));
      ASBUILT_ASSIGN_OR_RETURN(const double height,
                               ChildNumber(representation, p, "imageHeight", 0));
      if (!(width >= 0 && width < 1e12) || !(height >= 0 && height < 1e12))
        return Error(representation, p, "image size out of range");
      image.width = static_cast<std::uint64_t>(width);
      image.height = static_cast<std::uint64_t>(height);
      // The representation's other numbers (focalLength, pixelWidth, principalPointX, radius ...)
      // in document order, so a writer can give them back.
      for (const pugi::xml_node& child : representation.children()) {
        if (child.type() != pugi::node_element) continue;
        const std::string_view type = Type(child);
        const std::string child_name = child.name();
        if (child_name == "imageWidth" || child_name == "imageHeight" ||
            (type != "Integer" && type != "Float" && type != "ScaledInteger"))
          continue;
        ASBUILT_ASSIGN_OR_RETURN(const double value, Number(child, p + "/" + child_name));
        image.parameters.emplace_back(child_name, value);
      }
      break;
    }
    return image;
  }

  Result<E57Document> Document(const pugi::xml_node& root) const {
    if (std::string_view(root.name()) != "e57Root")
      return Error(root, "/",
                   "the root element is '" + std::string(root.name()) + "', not e57Root");
    if (Type(root) != "Structure") return Error(root, "/", "e57Root must be a Structure");
    ASBUILT_RETURN_IF_ERROR(CheckTypes(root, "", 0));
    E57Document document;
    const pugi::xml_node format = root.child("formatName");
    if (!format) return Error(root, "/", "has no formatName");
    ASBUILT_ASSIGN_OR_RETURN(const std::string format_name, String(format, "/formatName"));
    if (Trim(format_name) != "ASTM E57 3D Imaging Data File")
      return Error(format, "/formatName", "'" + format_name + "' is not the E57 format name");
    const pugi::xml_node guid = root.child("guid");
    if (!guid) return Error(root, "/", "has no guid");
    ASBUILT_ASSIGN_OR_RETURN(document.guid, String(guid, "/guid"));
    const pugi::xml_node major = root.child("versionMajor"), minor = root.child("versionMinor");
    if (!major || !minor) return Error(root, "/", "has no versionMajor / versionMinor");
    ASBUILT_ASSIGN_OR_RETURN(document.version_major, Integer(major, "/versionMajor"));
    ASBUILT_ASSIGN_OR_RETURN(document.version_minor, Integer(minor, "/versionMinor"));
    if (document.version_major != 1)
      return Status::Unsupported(name_ + ": E57 document version " +
                                 std::to_string(document.version_major) +
                                 " (this build reads version 1)");
    if (const pugi::xml_node data3d = root.child("data3D")) {
      if (Type(data3d) != "Vector") return Error(data3d, "/data3D", "data3D must be a Vector");
      std::uint32_t index = 0;
      for (const pugi::xml_node& child : data3d.children()) {
        if (child.type() != pugi::node_element) continue;
        ASBUILT_ASSIGN_OR_RETURN(E57Scan scan,
                                 Scan(child, "/data3D/" + std::to_string(index), index));
        document.scans.push_back(std::move(scan));
        ++index;
      }
    }
    if (const pugi::xml_node images = root.child("images2D")) {
      if (Type(images) != "Vector") return Error(images, "/images2D", "images2D must be a Vector");
      std::uint32_t index = 0;
      for (const pugi::xml_node& child : images.children()) {
        if (child.type() != pugi::node_element) continue;
        ASBUILT_ASSIGN_OR_RETURN(E57Image image,
                                 Image(child, "/images2D/" + std::to_string(index++)));
        document.images.push_back(std::move(image));
      }
    }
    return document;
  }

 private:
  const std::string& name_;
};

}  // namespace

int E57Scan::FieldIndex(std::string_view field) const {
  for (std::size_t i = 0; i < prototype.size(); ++i)
    if (prototype[i].name == field) return static_cast<int>(i);
  return -1;
}

std::array<double, 16> E57Scan::PoseMatrix() const {
  return PoseFromQuaternion(rotation[0], rotation[1], rotation[2], rotation[3], translation);
}

Result<E57Document> ParseE57Xml(std::string_view xml, const std::string& name) {
  pugi::xml_document document;
  const pugi::xml_parse_result parsed =
      document.load_buffer(xml.data(), xml.size(), pugi::parse_default, pugi::encoding_utf8);
  if (!parsed)
    return Status::BadInput(name + ": XML byte " + std::to_string(parsed.offset) +
                            ": the XML section does not parse: " + parsed.description());
  const pugi::xml_node root = document.document_element();
  if (!root) return Status::BadInput(name + ": XML byte 0: the XML section has no root element");
  return Parser(name).Document(root);
}

}  // namespace asbuilt
