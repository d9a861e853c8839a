// A steel member made by hand (seed 000 §5.3.1: bars and structures are standard parts, their
// dimensions those of the standard): the modeller names a section of the catalogue (JIS G 3192
// and ASTM A6 H/I, channels, angles; JIS G 3191 square bars — algorithms/standards.hpp) and
// gives where it runs, either as its centre line (`asbuilt model add steel`) or, as with a
// flange or a prism, on a fitted plane (`model from-fit --as steel`): the plane of one of the
// member's faces and two points on it along the member, its ends. Automatic modelling finds
// members itself (steel_search.hpp); this is for those it misses or a modeller wants otherwise.
//
// Owns: the section look-up with the error a modeller can act on (a designation the catalogue
// lacks names the nearest of its sizes of that kind), and the placement of the section's
// bounding rectangle (feature.hpp's SteelFeature: about its centre, depth along `up`) behind the
// face: a flange face has the member's depth behind it (`up` out of the face; an angle's flange
// leg is its lower one, so `up` into it), a web face half the web (an H) or the width (a
// channel's back, an angle's upright leg, a bar's side), `up` across the axis in the plane.
// The member lies on the side of the plane away from where it was seen (the plane's normal
// faces the scanner, as fits give it). A channel's or angle's open side is to the left of the
// axis start → end seen from outside the face (feature.hpp): give the ends the other way round
// to turn it.
// Errors (kInvalidArgument, nothing made): an unknown section, not a plane, other than two
// points, points closer than 5 cm (no axis) or off the plane by more than the section's depth
// (not this face), an `up` along the axis, a vertical member without `up`.
// Thread-safety: pure functions.
#pragma once

#include <optional>
#include <span>
#include <string_view>

#include "algorithms/primitive.hpp"
#include "algorithms/standards.hpp"
#include "storage/feature.hpp"

namespace asbuilt {

// The section `designation` names ("H 300x300x10x15", "W12x65", "SQ 80"), or kInvalidArgument
// naming up to three of the catalogue's sizes of its kind nearest it (or its kinds).
Result<SteelSection> LookUpSection(const StandardsCatalogue& catalogue,
                                   std::string_view designation);

// The member of `section` along its centre line `start` → `end`, its web (depth) along `up`
// (made perpendicular to the axis; none: world z, which a vertical member cannot take).
Result<Feature> SteelFromCentreLine(const SteelSection& section, const Vec3& start, const Vec3& end,
                                    std::optional<Vec3> up);

enum class SteelFace { kFlange, kWeb };
Result<SteelFace> ParseSteelFace(std::string_view name);  // "flange", "web"

// The member of `section` behind its face on `plane` (world frame), from end to end of `ends`
// (two points on the face along the member, projected onto it).
Result<Feature> SteelFromFace(const Primitive& plane, std::span<const Vec3> ends, SteelFace face,
                              const SteelSection& section);

}  // namespace asbuilt
