#include "algorithms/model/construct/steel_member.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <string>
#include <vector>

#include "algorithms/model/construct/section_fit.hpp"
#include "storage/vec3.hpp"

namespace asbuilt {
namespace {

using vec3::Add;
using vec3::Cross;
using vec3::Dot;
using vec3::Norm;
using vec3::Scale;
using vec3::Sub;

// The kind of a designation: what precedes its first digit ("H", "[", "L", "W", "SQ").
std::string KindText(std::string_view designation) {
  const std::size_t digit = designation.find_first_of("0123456789");
  std::string kind(designation.substr(0, digit));
  while (!kind.empty() && kind.back() == ' ')
    kind.pop_back();
  return kind;
}

// The numbers of a designation in their order ("H 300x150x6.5x9" → 300, 150, 6.5, 9).
std::vector<double> Numbers(std::string_view designation) {
  std::vector<double> numbers;
  const std::string text(designation);
  for (std::size_t at = text.find_first_of("0123456789"); at < text.size();
       at = text.find_first_of("0123456789", at)) {
    char* end = nullptr;
    numbers.push_back(std::strtod(text.c_str() + at, &end));
    at = static_cast<std::size_t>(end - text.c_str());
  }
  return numbers;
}

std::string Metres(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f m", v);
  return text;
}

Vec3 Unit(const Vec3& v) {
  return Scale(v, 1 / Norm(v));
}

}  // namespace

Result<SteelSection> LookUpSection(const StandardsCatalogue& catalogue,
                                   std::string_view designation) {
  if (auto found = FindSection(catalogue, designation)) return *found;
  const std::string kind = KindText(designation);
  std::vector<const SteelSection*> same;
  std::set<std::string> kinds;
  for (const SteelSection& s : catalogue.sections) {
    kinds.insert(KindText(s.designation));
    if (KindText(s.designation) == kind) same.push_back(&s);
  }
  std::string message = "no section '" + std::string(designation) +
                        "' in the catalogue (JIS G 3192, ASTM A6, JIS G 3191)";
  if (same.empty()) {
    message += ": its kinds are";
    for (const std::string& k : kinds)
      message += " '" + k + "'";
    message += " (e.g. 'H 300x300x10x15', 'W12x65', 'SQ 80')";
    return Status::InvalidArgument(message);
  }
  // Nearest by the numbers of the designation as written (depth, width, web, flange: "H 300x300x
  // 12x15" is nearest "H 300x300x10x15"), those the two share.
  const std::vector<double> wanted = Numbers(designation);
  const auto distance = [&](const SteelSection* s) {
    const std::vector<double> has = Numbers(s->designation);
    double d = 0;
    for (std::size_t i = 0; i < std::min(wanted.size(), has.size()); ++i)
      d += std::abs(wanted[i] - has[i]);
    return d;
  };
  std::stable_sort(same.begin(), same.end(), [&](const SteelSection* a, const SteelSection* b) {
    return distance(a) < distance(b);
  });
  message += "; nearest:";
  for (std::size_t i = 0; i < std::min<std::size_t>(3, same.size()); ++i)
    message += (i ? ", '" : " '") + same[i]->designation + "'";
  return Status::InvalidArgument(message);
}

Result<Feature> SteelFromCentreLine(const SteelSection& section, const Vec3& start, const Vec3& end,
                                    std::optional<Vec3> up) {
  const Vec3 axis = Sub(end, start);
  if (!(Norm(axis) >= 0.05))
    return Status::InvalidArgument("a steel member needs its ends at least 5 cm apart, got " +
                                   Metres(Norm(axis)));
  const Vec3 a = Unit(axis);
  if (!up && std::abs(a[2]) > 0.99)
    return Status::InvalidArgument(
        "a vertical member needs the direction of its web (up x,y,z across the axis)");
  Vec3 u = up.value_or(Vec3{0, 0, 1});
  u = Sub(u, Scale(a, Dot(u, a)));
  if (!(Norm(u) > 1e-6 * std::max(1.0, Norm(up.value_or(Vec3{0, 0, 1})))))
    return Status::InvalidArgument("the web's direction (up) lies along the member's axis");
  SteelFeature steel;
  steel.start = start;
  steel.end = end;
  steel.up = Unit(u);
  steel.kind = KindOf(section.shape);
  steel.depth = section.depth;
  steel.width = section.width;
  steel.web_thickness = section.web_thickness;
  steel.flange_thickness = section.flange_thickness;
  Feature f;
  f.geometry = steel;
  f.standard = {section.standard, section.designation, ""};
  return f;
}

Result<SteelFace> ParseSteelFace(std::string_view name) {
  if (name == "flange") return SteelFace::kFlange;
  if (name == "web") return SteelFace::kWeb;
  return Status::InvalidArgument("face '" + std::string(name) +
                                 "' (flange: the outer face of a flange, web: of the web)");
}

Result<Feature> SteelFromFace(const Primitive& plane, std::span<const Vec3> ends, SteelFace face,
                              const SteelSection& section) {
  if (plane.type != PrimitiveType::kPlane)
    return Status::InvalidArgument("a steel member on a face needs a plane, not a " +
                                   std::string(PrimitiveTypeName(plane.type)));
  if (ends.size() != 2)
    return Status::InvalidArgument(
        "a steel member on a face needs 2 points on it along the member (its ends), got " +
        std::to_string(ends.size()));
  const Vec3 n = Unit(plane.normal);  // out of the face, towards the scanner
  Vec3 on[2];
  for (int i = 0; i < 2; ++i) {
    const double off = Dot(n, ends[i]) + plane.offset;
    if (std::abs(off) > std::max(section.depth, 0.05))
      return Status::InvalidArgument("point " + std::to_string(i + 1) + " lies " +
                                     Metres(std::abs(off)) +
                                     " off the plane: not on this face of the member");
    on[i] = Sub(ends[i], Scale(n, off));
  }
  const Vec3 axis = Sub(on[1], on[0]);
  if (!(Norm(axis) >= 0.05))
    return Status::InvalidArgument("the 2 points lie " + Metres(Norm(axis)) +
                                   " apart on the face: no axis (at least 5 cm)");
  const Vec3 a = Unit(axis);
  // Behind the face by the section's half extent across it, `up` as the header says.
  double behind = 0;
  Vec3 up{};
  if (face == SteelFace::kFlange) {
    behind = section.depth / 2;
    up = section.shape == SectionShape::kAngle ? Scale(n, -1) : n;
  } else {
    behind = section.shape == SectionShape::kH ? section.web_thickness / 2 : section.width / 2;
    up = Cross(n, a);  // side = axis × up = n: the web's outer face towards the viewer
  }
  const Vec3 shift = Scale(n, -behind);
  return SteelFromCentreLine(section, Add(on[0], shift), Add(on[1], shift), up);
}

}  // namespace asbuilt
