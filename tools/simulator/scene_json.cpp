#include "tools/simulator/scene_json.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <sstream>

#include "tools/simulator/beam_model.hpp"
#include "tools/simulator/csg.hpp"

namespace asbuilt::sim {
namespace {

using json = nlohmann::json;
constexpr double kDegree = kPi / 180.0;

// Records why a text is not JSON (line, column, token) without exceptions: run only after the
// non-throwing parse failed.
class ParseErrorCapture final : public nlohmann::json_sax<json> {
 public:
  std::string message;
  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool number_integer(number_integer_t) override { return true; }
  bool number_unsigned(number_unsigned_t) override { return true; }
  bool number_float(number_float_t, const string_t&) override { return true; }
  bool string(string_t&) override { return true; }
  bool binary(binary_t&) override { return true; }
  bool start_object(std::size_t) override { return true; }
  bool key(string_t&) override { return true; }
  bool end_object() override { return true; }
  bool start_array(std::size_t) override { return true; }
  bool end_array() override { return true; }
  bool parse_error(std::size_t, const std::string&, const json::exception& error) override {
    // "[json.exception.parse_error.101] parse error at line 3, column 7: ..." → from "line".
    const std::string what = error.what();
    const auto at = what.find("at line");
    message = at == std::string::npos ? what : what.substr(at + 3);
    return false;
  }
};

Result<json> ParseJson(std::string_view text, const std::string& source) {
  json document = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (!document.is_discarded()) return document;
  ParseErrorCapture capture;
  json::sax_parse(text.begin(), text.end(), &capture, json::input_format_t::json,
                  /*strict=*/true);
  return Status::BadInput(source + ": not valid JSON: " + capture.message);
}

Result<std::string> ReadTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::NotFound(path + ": cannot open: " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return Status::IoError(path + ": read failed");
  return text.str();
}

// Typed access to JSON values with errors that carry the source and the JSON Pointer.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  Status Error(const std::string& path, const std::string& what) const {
    return Status::BadInput(source_ + ": " + (path.empty() ? std::string("/") : path) + ": " +
                            what);
  }
  static std::string Child(const std::string& path, std::string_view key) {
    return path + "/" + std::string(key);
  }
  static std::string Child(const std::string& path, std::size_t index) {
    return path + "/" + std::to_string(index);
  }
  static const json* Find(const json& object, std::string_view key) {
    const auto it = object.find(std::string(key));
    return it == object.end() ? nullptr : &*it;
  }

  Status ExpectObject(const json& j, const std::string& path) const {
    if (!j.is_object()) return Error(path, std::string("must be an object, not ") + j.type_name());
    return Status::Ok();
  }

  Status CheckKeys(const json& j, const std::string& path,
                   std::initializer_list<std::string_view> allowed) const {
    ASBUILT_RETURN_IF_ERROR(ExpectObject(j, path));
    for (auto it = j.begin(); it != j.end(); ++it) {
      bool known = false;
      for (std::string_view key : allowed)
        known |= key == it.key();
      if (known) continue;
      std::string list;
      for (std::string_view key : allowed)
        list += (list.empty() ? "" : ", ") + std::string(key);
      return Error(Child(path, it.key()), "unknown key (allowed here: " + list + ")");
    }
    return Status::Ok();
  }

  Status Number(const json& object, std::string_view key, const std::string& path, bool required,
                double& out) const {
    const json* value = Find(object, key);
    if (value == nullptr)
      return required ? Error(Child(path, key), "missing (a number is required)") : Status::Ok();
    if (!value->is_number())
      return Error(Child(path, key), std::string("must be a number, not ") + value->type_name());
    out = value->get<double>();
    if (!std::isfinite(out)) return Error(Child(path, key), "must be a finite number");
    return Status::Ok();
  }

  Status Positive(const json& object, std::string_view key, const std::string& path, bool required,
                  double& out) const {
    ASBUILT_RETURN_IF_ERROR(Number(object, key, path, required, out));
    if (Find(object, key) != nullptr && !(out > 0))
      return Error(Child(path, key), "must be a positive number");
    return Status::Ok();
  }

  Status NonNegative(const json& object, std::string_view key, const std::string& path,
                     bool required, double& out) const {
    ASBUILT_RETURN_IF_ERROR(Number(object, key, path, required, out));
    if (Find(object, key) != nullptr && !(out >= 0))
      return Error(Child(path, key), "must be a non-negative number");
    return Status::Ok();
  }

  Status Numbers(const json& value, const std::string& path, std::size_t n, double* out) const {
    if (!value.is_array() || value.size() != n)
      return Error(path, "must be an array of " + std::to_string(n) + " numbers");
    for (std::size_t i = 0; i < n; ++i) {
      if (!value[i].is_number()) return Error(Child(path, i), "must be a number");
      out[i] = value[i].get<double>();
      if (!std::isfinite(out[i])) return Error(Child(path, i), "must be a finite number");
    }
    return Status::Ok();
  }

  template <typename FixedVector>
  Status Vector(const json& object, std::string_view key, const std::string& path, bool required,
                FixedVector& out) const {
    const json* value = Find(object, key);
    if (value == nullptr)
      return required ? Error(Child(path, key),
                              "missing (an array of " + std::to_string(out.size()) + " numbers)")
                      : Status::Ok();
    double buffer[3];
    ASBUILT_RETURN_IF_ERROR(
        Numbers(*value, Child(path, key), static_cast<std::size_t>(out.size()), buffer));
    for (int i = 0; i < out.size(); ++i)
      out[i] = buffer[i];
    return Status::Ok();
  }

  Status Bool(const json& object, std::string_view key, const std::string& path, bool& out) const {
    const json* value = Find(object, key);
    if (value == nullptr) return Status::Ok();
    if (!value->is_boolean()) return Error(Child(path, key), "must be true or false");
    out = value->get<bool>();
    return Status::Ok();
  }

  Status String(const json& object, std::string_view key, const std::string& path,
                std::string& out) const {
    const json* value = Find(object, key);
    if (value == nullptr) return Status::Ok();
    if (!value->is_string()) return Error(Child(path, key), "must be a string");
    out = value->get<std::string>();
    return Status::Ok();
  }

  Status Unsigned(const json& value, const std::string& path, std::uint64_t max,
                  std::uint64_t& out) const {
    if (!value.is_number_integer() ||
        (value.is_number_integer() && !value.is_number_unsigned() && value.get<std::int64_t>() < 0))
      return Error(path, "must be a non-negative integer");
    out = value.get<std::uint64_t>();
    if (out > max) return Error(path, "must be at most " + std::to_string(max));
    return Status::Ok();
  }

  // {"axis": [x, y, z], "angle_deg": a} or {"matrix": [[row 0], [row 1], [row 2]]}.
  Status Rotation(const json& object, std::string_view key, const std::string& path,
                  Mat3& out) const {
    const json* value = Find(object, key);
    if (value == nullptr) return Status::Ok();
    const std::string where = Child(path, key);
    ASBUILT_RETURN_IF_ERROR(ExpectObject(*value, where));
    if (Find(*value, "matrix") != nullptr) {
      ASBUILT_RETURN_IF_ERROR(CheckKeys(*value, where, {"matrix"}));
      const json& rows = (*value)["matrix"];
      if (!rows.is_array() || rows.size() != 3)
        return Error(Child(where, "matrix"), "must be 3 rows of 3 numbers");
      for (std::size_t i = 0; i < 3; ++i) {
        double row[3];
        ASBUILT_RETURN_IF_ERROR(Numbers(rows[i], Child(Child(where, "matrix"), i), 3, row));
        for (int k = 0; k < 3; ++k)
          out(static_cast<int>(i), k) = row[k];
      }
      if (!((out.transpose() * out - Mat3::Identity()).norm() < 1e-9 && out.determinant() > 0))
        return Error(Child(where, "matrix"), "must be a rotation (orthonormal, determinant +1)");
      return Status::Ok();
    }
    ASBUILT_RETURN_IF_ERROR(CheckKeys(*value, where, {"axis", "angle_deg"}));
    Vec3 axis;
    double angle = 0;
    ASBUILT_RETURN_IF_ERROR(Vector(*value, "axis", where, true, axis));
    ASBUILT_RETURN_IF_ERROR(Number(*value, "angle_deg", where, true, angle));
    if (!(axis.norm() > 1e-12)) return Error(Child(where, "axis"), "must be a non-zero vector");
    out = AxisAngleRotation(axis, angle * kDegree);
    return Status::Ok();
  }

 private:
  std::string source_;
};

Status ParseHeightField(const Reader& in, const json& j, const std::string& path,
                        HeightFieldShape& s) {
  ASBUILT_RETURN_IF_ERROR(in.Vector(j, "origin", path, true, s.origin));
  ASBUILT_RETURN_IF_ERROR(in.Rotation(j, "rotation", path, s.rotation));
  ASBUILT_RETURN_IF_ERROR(in.Vector(j, "size", path, true, s.size));
  ASBUILT_RETURN_IF_ERROR(in.Positive(j, "base", path, true, s.base));
  ASBUILT_RETURN_IF_ERROR(in.Positive(j, "cell", path, false, s.cell));
  if (const json* noise = Reader::Find(j, "noise")) {
    const std::string where = Reader::Child(path, "noise");
    ASBUILT_RETURN_IF_ERROR(
        in.CheckKeys(*noise, where, {"amplitude", "wavelength", "octaves", "seed"}));
    ASBUILT_RETURN_IF_ERROR(in.NonNegative(*noise, "amplitude", where, true, s.noise.amplitude));
    ASBUILT_RETURN_IF_ERROR(in.Positive(*noise, "wavelength", where, true, s.noise.wavelength));
    if (const json* octaves = Reader::Find(*noise, "octaves")) {
      std::uint64_t n = 0;
      ASBUILT_RETURN_IF_ERROR(in.Unsigned(*octaves, Reader::Child(where, "octaves"), 16, n));
      s.noise.octaves = static_cast<int>(n);
    }
    if (const json* seed = Reader::Find(*noise, "seed"))
      ASBUILT_RETURN_IF_ERROR(
          in.Unsigned(*seed, Reader::Child(where, "seed"), UINT64_MAX, s.noise.seed));
  }
  if (const json* dents = Reader::Find(j, "dents")) {
    const std::string where = Reader::Child(path, "dents");
    if (!dents->is_array()) return in.Error(where, "must be an array of dents");
    for (std::size_t i = 0; i < dents->size(); ++i) {
      const std::string at = Reader::Child(where, i);
      const json& d = (*dents)[i];
      ASBUILT_RETURN_IF_ERROR(in.CheckKeys(d, at, {"center", "radius", "depth"}));
      HeightFieldDent dent;
      ASBUILT_RETURN_IF_ERROR(in.Vector(d, "center", at, true, dent.center));
      ASBUILT_RETURN_IF_ERROR(in.Vector(d, "radius", at, true, dent.radius));
      ASBUILT_RETURN_IF_ERROR(in.NonNegative(d, "depth", at, true, dent.depth));
      s.dents.push_back(dent);
    }
  }
  if (const json* erosion = Reader::Find(j, "erosion")) {
    const std::string where = Reader::Child(path, "erosion");
    ASBUILT_RETURN_IF_ERROR(in.CheckKeys(*erosion, where, {"width", "depth"}));
    ASBUILT_RETURN_IF_ERROR(in.NonNegative(*erosion, "width", where, true, s.erosion.width));
    ASBUILT_RETURN_IF_ERROR(in.NonNegative(*erosion, "depth", where, true, s.erosion.depth));
  }
  if (const json* heights = Reader::Find(j, "heights")) {
    const std::string where = Reader::Child(path, "heights");
    if (!heights->is_array()) return in.Error(where, "must be an array of rows of numbers");
    for (std::size_t r = 0; r < heights->size(); ++r) {
      const json& row = (*heights)[r];
      if (!row.is_array()) return in.Error(Reader::Child(where, r), "must be an array of numbers");
      std::vector<double> values(row.size());
      ASBUILT_RETURN_IF_ERROR(in.Numbers(row, Reader::Child(where, r), row.size(), values.data()));
      s.explicit_heights.push_back(std::move(values));
    }
  }
  return Status::Ok();
}

Status ParseVertices(const Reader& in, const json& j, const std::string& path,
                     std::vector<Vec3>& out) {
  const json* vertices = Reader::Find(j, "vertices");
  const std::string where = Reader::Child(path, "vertices");
  if (vertices == nullptr || !vertices->is_array())
    return in.Error(where, "must be an array of [x, y, z] vertices");
  for (std::size_t i = 0; i < vertices->size(); ++i) {
    double v[3];
    ASBUILT_RETURN_IF_ERROR(in.Numbers((*vertices)[i], Reader::Child(where, i), 3, v));
    out.emplace_back(v[0], v[1], v[2]);
  }
  return Status::Ok();
}

// "subtract_from": [ids] and "damage": {"kind", "volume_m3", "bbox": {"min", "max"}}.
Status ParseDamageKeys(const Reader& in, const json& j, const std::string& path, SceneObject& out) {
  if (const json* targets = Reader::Find(j, "subtract_from")) {
    const std::string where = Reader::Child(path, "subtract_from");
    if (!targets->is_array() || targets->empty())
      return in.Error(where, "must be a non-empty array of object ids");
    for (std::size_t i = 0; i < targets->size(); ++i) {
      std::uint64_t id = 0;
      ASBUILT_RETURN_IF_ERROR(
          in.Unsigned((*targets)[i], Reader::Child(where, i), kLabelObjectMask, id));
      out.subtract_from.push_back(static_cast<std::uint32_t>(id));
    }
  }
  const json* damage = Reader::Find(j, "damage");
  if (damage == nullptr) return Status::Ok();
  const std::string where = Reader::Child(path, "damage");
  ASBUILT_RETURN_IF_ERROR(in.ExpectObject(*damage, where));
  ASBUILT_RETURN_IF_ERROR(in.CheckKeys(*damage, where, {"kind", "volume_m3", "bbox"}));
  DamageTruth truth;
  ASBUILT_RETURN_IF_ERROR(in.String(*damage, "kind", where, truth.kind));
  if (truth.kind != "removed" && truth.kind != "added")
    return in.Error(Reader::Child(where, "kind"), "must be \"removed\" or \"added\"");
  ASBUILT_RETURN_IF_ERROR(in.NonNegative(*damage, "volume_m3", where, true, truth.volume_m3));
  const json* box = Reader::Find(*damage, "bbox");
  const std::string box_path = Reader::Child(where, "bbox");
  if (box == nullptr) return in.Error(box_path, "missing (the damage's bounding box)");
  ASBUILT_RETURN_IF_ERROR(in.ExpectObject(*box, box_path));
  ASBUILT_RETURN_IF_ERROR(in.CheckKeys(*box, box_path, {"min", "max"}));
  ASBUILT_RETURN_IF_ERROR(in.Vector(*box, "min", box_path, true, truth.box.min));
  ASBUILT_RETURN_IF_ERROR(in.Vector(*box, "max", box_path, true, truth.box.max));
  out.damage = truth;
  return Status::Ok();
}

Status ParseObject(const Reader& in, const json& j, const std::string& path, SceneObject& out) {
  ASBUILT_RETURN_IF_ERROR(in.ExpectObject(j, path));
  std::string type;
  ASBUILT_RETURN_IF_ERROR(in.String(j, "type", path, type));
  if (type.empty()) return in.Error(Reader::Child(path, "type"), "missing (the object's type)");
  ASBUILT_RETURN_IF_ERROR(in.String(j, "name", path, out.name));
  ASBUILT_RETURN_IF_ERROR(in.String(j, "role", path, out.role));
  ASBUILT_RETURN_IF_ERROR(in.String(j, "group", path, out.group));
  ASBUILT_RETURN_IF_ERROR(in.NonNegative(j, "albedo", path, false, out.albedo));
  if (out.albedo > 1) return in.Error(Reader::Child(path, "albedo"), "must lie in [0, 1]");
  ASBUILT_RETURN_IF_ERROR(ParseDamageKeys(in, j, path, out));
  // "id" is accepted (truth files carry it) but the id is always the position in "objects".
  auto keys = [&](std::initializer_list<std::string_view> own) {
    std::vector<std::string_view> all = {"type",   "name",          "role",   "group",
                                         "albedo", "subtract_from", "damage", "id"};
    all.insert(all.end(), own.begin(), own.end());
    for (auto it = j.begin(); it != j.end(); ++it) {
      bool known = false;
      for (std::string_view key : all)
        known |= key == it.key();
      if (!known) {
        std::string list;
        for (std::string_view key : own)
          list += (list.empty() ? "" : ", ") + std::string(key);
        return in.Error(Reader::Child(path, it.key()),
                        "unknown key for a " + type + " (its keys: " + list + ")");
      }
    }
    return Status::Ok();
  };
  if (type == "plane") {
    ASBUILT_RETURN_IF_ERROR(keys({"point", "normal"}));
    PlaneShape s;
    ASBUILT_RETURN_IF_ERROR(in.Vector(j, "point", path, true, s.point));
    ASBUILT_RETURN_IF_ERROR(in.Vector(j, "normal", path, true, s.normal));
    out.shape = s;
  } else if (type == "rectangle") {
    ASBUILT_RETURN_IF_ERROR(keys({"corner", "u", "v"}));
    RectangleShape s;
    ASBUILT_RETURN_IF_ERROR(in.Vector(j, "corner", path, true, s.corner));
    ASBUILT_RETURN_IF_ERROR(in.Vector(j, "u", path, true, s.u));
    ASBUILT_RETURN_IF_ERROR(in.Vector(j, "v", path, true, s.v));
    out.shape = s;
  } else if (type == "polygon") {
    ASBUILT_RETURN_IF_ERROR(keys({"vertices"}));
    PolygonShape s;
    ASBUILT_RETURN_IF_ERROR(ParseVertices(in, j, path, s.vertices));
    out.shape = s;
  } else if (type == "box") {
    ASBUILT_RETURN_IF_ERROR(keys({"center", "size", "rotation"}));
    BoxShape s;
    ASBUILT_RETURN_IF_ERROR(in.Vector(j, "center", path, true, s.center));
    ASBUILT_RETURN_IF_ERROR(in.Vector(j, "size", path, true, s.size));
    ASBUILT_RETURN_IF_ERROR(in.Rotation(j, "rotation", path, s.rotation));
    out.shape = s;
  } else if (type == "sphere") {
    ASBUILT_RETURN_IF_ERROR(keys({"center", "radius"}));
    SphereShape s;
    ASBUILT_RETURN_IF_ERROR(in.Vector(j, "center", path, true, s.center));
    ASBUILT_RETURN_IF_ERROR(in.Positive(j, "radius", path, true, s.radius));
    out.shape = s;
  } else if (type == "cylinder" || type == "flange") {
    ASBUILT_RETURN_IF_ERROR(keys({"start", "end", "radius", "caps"}));
    CylinderShape s;
    s.caps = type == "flange";  // a flange is a short closed cylinder
    ASBUILT_RETURN_IF_ERROR(in.Vector(j, "start", path, true, s.start));
    ASBUILT_RETURN_IF_ERROR(in.Vector(j, "end", path, true, s.end));
    ASBUILT_RETURN_IF_ERROR(in.Positive(j, "radius", path, true, s.radius));
    ASBUILT_RETURN_IF_ERROR(in.Bool(j, "caps", path, s.caps));
    if (type == "flange" && out.role.empty()) out.role = "flange";
    out.shape = s;
  } else if (type == "cone") {
    ASBUILT_RETURN_IF_ERROR(keys({"start", "end", "start_radius", "end_radius", "caps"}));
    ConeShape s;
    ASBUILT_RETURN_IF_ERROR(in.Vector(j, "start", path, true, s.start));
    ASBUILT_RETURN_IF_ERROR(in.Vector(j, "end", path, true, s.end));
    ASBUILT_RETURN_IF_ERROR(in.NonNegative(j, "start_radius", path, true, s.start_radius));
    ASBUILT_RETURN_IF_ERROR(in.NonNegative(j, "end_radius", path, true, s.end_radius));
    ASBUILT_RETURN_IF_ERROR(in.Bool(j, "caps", path, s.caps));
    out.shape = s;
  } else if (type == "torus") {
    ASBUILT_RETURN_IF_ERROR(
        keys({"center", "axis", "start_direction", "major_radius", "minor_radius", "sweep_deg"}));
    TorusShape s;
    double sweep_deg = 360;
    ASBUILT_RETURN_IF_ERROR(in.Vector(j, "center", path, true, s.center));
    ASBUILT_RETURN_IF_ERROR(in.Vector(j, "axis", path, true, s.axis));
    ASBUILT_RETURN_IF_ERROR(in.Vector(j, "start_direction", path, true, s.start_direction));
    ASBUILT_RETURN_IF_ERROR(in.Positive(j, "major_radius", path, true, s.major_radius));
    ASBUILT_RETURN_IF_ERROR(in.Positive(j, "minor_radius", path, true, s.minor_radius));
    ASBUILT_RETURN_IF_ERROR(in.Positive(j, "sweep_deg", path, false, sweep_deg));
    s.sweep = sweep_deg * kDegree;
    out.shape = s;
  } else if (type == "prism") {
    ASBUILT_RETURN_IF_ERROR(keys({"vertices", "extrude"}));
    PrismShape s;
    ASBUILT_RETURN_IF_ERROR(ParseVertices(in, j, path, s.vertices));
    ASBUILT_RETURN_IF_ERROR(in.Vector(j, "extrude", path, true, s.extrude));
    out.shape = s;
  } else if (type == "heightfield") {
    ASBUILT_RETURN_IF_ERROR(keys(
        {"origin", "rotation", "size", "cell", "base", "noise", "dents", "erosion", "heights"}));
    HeightFieldShape s;
    ASBUILT_RETURN_IF_ERROR(ParseHeightField(in, j, path, s));
    out.shape = std::move(s);
  } else {
    return in.Error(Reader::Child(path, "type"),
                    "unknown type '" + type +
                        "' (known: plane, rectangle, polygon, box, sphere, cylinder, flange, cone, "
                        "torus, heightfield, prism)");
  }
  if (Status status = PrepareShape(out.shape); !status.ok())
    return in.Error(path, status.message());
  return Status::Ok();
}

Status ParseScanner(const Reader& in, const json& j, const std::string& path, ScannerSettings& s) {
  ASBUILT_RETURN_IF_ERROR(in.CheckKeys(
      j, path,
      {"grid", "azimuth_deg", "zenith_deg", "min_range_m", "max_range_m", "range_noise_a_m",
       "range_noise_b", "outlier_probability", "mixed_pixel_probability", "mixed_pixel_min_gap_m",
       "intensity_reference_range_m", "intensity_noise"}));
  if (const json* grid = Reader::Find(j, "grid")) {
    const std::string where = Reader::Child(path, "grid");
    if (!grid->is_array() || grid->size() != 2) return in.Error(where, "must be [columns, rows]");
    std::uint64_t columns = 0, rows = 0;
    ASBUILT_RETURN_IF_ERROR(in.Unsigned((*grid)[0], Reader::Child(where, 0), UINT32_MAX, columns));
    ASBUILT_RETURN_IF_ERROR(in.Unsigned((*grid)[1], Reader::Child(where, 1), UINT32_MAX, rows));
    s.columns = static_cast<std::uint32_t>(columns);
    s.rows = static_cast<std::uint32_t>(rows);
  }
  for (const char* key : {"azimuth_deg", "zenith_deg"}) {
    if (const json* range = Reader::Find(j, key)) {
      double v[2];
      ASBUILT_RETURN_IF_ERROR(in.Numbers(*range, Reader::Child(path, key), 2, v));
      if (std::string_view(key) == "azimuth_deg") {
        s.azimuth_start_deg = v[0];
        s.azimuth_end_deg = v[1];
      } else {
        s.zenith_start_deg = v[0];
        s.zenith_end_deg = v[1];
      }
    }
  }
  ASBUILT_RETURN_IF_ERROR(in.NonNegative(j, "min_range_m", path, false, s.min_range_m));
  ASBUILT_RETURN_IF_ERROR(in.Positive(j, "max_range_m", path, false, s.max_range_m));
  ASBUILT_RETURN_IF_ERROR(in.NonNegative(j, "range_noise_a_m", path, false, s.range_noise_a_m));
  ASBUILT_RETURN_IF_ERROR(in.NonNegative(j, "range_noise_b", path, false, s.range_noise_b));
  ASBUILT_RETURN_IF_ERROR(
      in.NonNegative(j, "outlier_probability", path, false, s.outlier_probability));
  ASBUILT_RETURN_IF_ERROR(
      in.NonNegative(j, "mixed_pixel_probability", path, false, s.mixed_pixel_probability));
  ASBUILT_RETURN_IF_ERROR(
      in.NonNegative(j, "mixed_pixel_min_gap_m", path, false, s.mixed_pixel_min_gap_m));
  ASBUILT_RETURN_IF_ERROR(
      in.Positive(j, "intensity_reference_range_m", path, false, s.intensity_reference_range_m));
  ASBUILT_RETURN_IF_ERROR(in.NonNegative(j, "intensity_noise", path, false, s.intensity_noise));
  if (Status status = s.Validate(); !status.ok()) return in.Error(path, status.message());
  return Status::Ok();
}

Status ParseStation(const Reader& in, const json& j, const std::string& path,
                    const ScannerSettings& defaults, Station& out) {
  // "index" and "stats" appear in truth files and are ignored.
  ASBUILT_RETURN_IF_ERROR(in.CheckKeys(
      j, path, {"name", "position", "rotation", "yaw_deg", "scanner", "index", "stats"}));
  ASBUILT_RETURN_IF_ERROR(in.String(j, "name", path, out.name));
  ASBUILT_RETURN_IF_ERROR(in.Vector(j, "position", path, true, out.position));
  if (Reader::Find(j, "rotation") != nullptr && Reader::Find(j, "yaw_deg") != nullptr)
    return in.Error(path, "give either rotation or yaw_deg, not both");
  ASBUILT_RETURN_IF_ERROR(in.Rotation(j, "rotation", path, out.rotation));
  if (Reader::Find(j, "yaw_deg") != nullptr) {
    double yaw = 0;
    ASBUILT_RETURN_IF_ERROR(in.Number(j, "yaw_deg", path, true, yaw));
    out.rotation = AxisAngleRotation(Vec3::UnitZ(), yaw * kDegree);
  }
  out.scanner = defaults;
  if (const json* scanner = Reader::Find(j, "scanner"))
    ASBUILT_RETURN_IF_ERROR(
        ParseScanner(in, *scanner, Reader::Child(path, "scanner"), out.scanner));
  return Status::Ok();
}

Status ParseStationList(const Reader& in, const json& list, const std::string& path,
                        const ScannerSettings& defaults, const std::string& name_prefix,
                        std::vector<Station>& out) {
  if (!list.is_array()) return in.Error(path, "must be an array of stations");
  for (std::size_t i = 0; i < list.size(); ++i) {
    Station station;
    ASBUILT_RETURN_IF_ERROR(ParseStation(in, list[i], Reader::Child(path, i), defaults, station));
    if (station.name.empty()) station.name = name_prefix + std::to_string(i);
    out.push_back(std::move(station));
  }
  return Status::Ok();
}

bool IsTruth(const json& j) {
  const json* format = j.is_object() ? Reader::Find(j, "format") : nullptr;
  return format != nullptr && format->is_string() && format->get<std::string>() == kTruthFormat;
}

}  // namespace

Result<Scene> ParseSceneText(std::string_view text, const std::string& source) {
  ASBUILT_ASSIGN_OR_RETURN(json document, ParseJson(text, source));
  const Reader in(source);
  std::string base;
  const json* root = &document;
  if (IsTruth(document)) {
    base = "/scene";
    root = Reader::Find(document, "scene");
    if (root == nullptr) return in.Error(base, "missing (a truth file holds its scene here)");
  }
  const json& j = *root;
  ASBUILT_RETURN_IF_ERROR(
      in.CheckKeys(j, base, {"name", "scanner", "station_area", "stations", "objects"}));
  Scene scene;
  ASBUILT_RETURN_IF_ERROR(in.String(j, "name", base, scene.name));
  if (scene.name.empty()) scene.name = "scene";
  if (const json* scanner = Reader::Find(j, "scanner"))
    ASBUILT_RETURN_IF_ERROR(
        ParseScanner(in, *scanner, Reader::Child(base, "scanner"), scene.scanner));
  if (const json* area = Reader::Find(j, "station_area")) {
    const std::string where = Reader::Child(base, "station_area");
    ASBUILT_RETURN_IF_ERROR(in.CheckKeys(*area, where, {"min", "max", "height"}));
    StationArea a;
    ASBUILT_RETURN_IF_ERROR(in.Vector(*area, "min", where, true, a.min));
    ASBUILT_RETURN_IF_ERROR(in.Vector(*area, "max", where, true, a.max));
    ASBUILT_RETURN_IF_ERROR(in.Number(*area, "height", where, false, a.height));
    if (!(a.min.array() <= a.max.array()).all()) return in.Error(where, "min must not exceed max");
    scene.station_area = a;
  }
  const json* objects = Reader::Find(j, "objects");
  const std::string objects_path = Reader::Child(base, "objects");
  if (objects == nullptr || !objects->is_array() || objects->empty())
    return in.Error(objects_path, "must be a non-empty array of objects");
  if (objects->size() > static_cast<std::size_t>(kLabelObjectMask))
    return in.Error(objects_path, "too many objects for the labels encoding");
  for (std::size_t i = 0; i < objects->size(); ++i) {
    SceneObject object;
    ASBUILT_RETURN_IF_ERROR(ParseObject(in, (*objects)[i], Reader::Child(objects_path, i), object));
    scene.objects.push_back(std::move(object));
  }
  if (Status status = ValidateSubtractions(scene.objects); !status.ok())
    return in.Error(objects_path, status.message());
  if (const json* stations = Reader::Find(j, "stations"))
    ASBUILT_RETURN_IF_ERROR(ParseStationList(in, *stations, Reader::Child(base, "stations"),
                                             scene.scanner, scene.name + "-", scene.stations));
  return scene;
}

Result<Scene> LoadSceneFile(const std::string& path) {
  ASBUILT_ASSIGN_OR_RETURN(std::string text, ReadTextFile(path));
  return ParseSceneText(text, path);
}

Result<std::vector<Station>> ParseStationsText(std::string_view text, const std::string& source,
                                               const ScannerSettings& defaults) {
  ASBUILT_ASSIGN_OR_RETURN(json document, ParseJson(text, source));
  const Reader in(source);
  std::vector<Station> stations;
  ScannerSettings settings = defaults;
  if (document.is_array()) {
    ASBUILT_RETURN_IF_ERROR(ParseStationList(in, document, "", settings, "station-", stations));
  } else if (IsTruth(document)) {
    const json* list = Reader::Find(document, "stations");
    if (list == nullptr) return in.Error("/stations", "missing");
    ASBUILT_RETURN_IF_ERROR(
        ParseStationList(in, *list, "/stations", settings, "station-", stations));
  } else {
    ASBUILT_RETURN_IF_ERROR(in.CheckKeys(document, "", {"scanner", "stations"}));
    if (const json* scanner = Reader::Find(document, "scanner"))
      ASBUILT_RETURN_IF_ERROR(ParseScanner(in, *scanner, "/scanner", settings));
    const json* list = Reader::Find(document, "stations");
    if (list == nullptr) return in.Error("/stations", "missing (an array of stations)");
    ASBUILT_RETURN_IF_ERROR(
        ParseStationList(in, *list, "/stations", settings, "station-", stations));
  }
  if (stations.empty()) return in.Error("/stations", "holds no station");
  return stations;
}

Result<std::vector<Station>> LoadStationsFile(const std::string& path,
                                              const ScannerSettings& defaults) {
  ASBUILT_ASSIGN_OR_RETURN(std::string text, ReadTextFile(path));
  return ParseStationsText(text, path, defaults);
}

}  // namespace asbuilt::sim
