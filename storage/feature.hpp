// Feature: one part of an as-built model (seed 000 §5.3) — its type, the parameters that define
// its solid, its standard designation, where in the scans it came from, its ports and
// connections.
//
// Owns: the plain value types of the feature model, in the world frame, in metres and radians.
// A feature's solid is derived from these parameters (algorithms/model/), never stored; the
// records are written by storage/model_store.hpp (schema in storage/schema/model.capnp).
// Thread-safety: value types.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "storage/status.hpp"

namespace asbuilt {

using Vec3 = std::array<double, 3>;

// The standard a part follows (seed 000 §5.2): "ASME B36.10M" / "NPS 8" / "STD";
// "JIS G 3192" / "H 300x300x10x15". Empty fields: not snapped to any standard.
struct StandardDesignation {
  std::string standard, size, schedule;
  friend bool operator==(const StandardDesignation&, const StandardDesignation&) = default;
};

// Straight pipe between two axis points (seed 000 Fig 11).
struct PipeFeature {
  Vec3 start{}, end{};
  double outer_diameter = 0;
  double wall_thickness = 0;  // 0: a solid cylinder (as-built models usually are)
  friend bool operator==(const PipeFeature&, const PipeFeature&) = default;
};

// Elbow: a torus sector of bend_radius (centre to tube axis) turning about `normal` (unit) by
// `angle` (radians, (0, π]). The start port's axis point is centre + bend_radius·start_dir
// (start_dir unit, ⟂ normal); along the bend the tube's axis runs along normal × d, d being
// start_dir turned about normal by the angle so far. Ports: start (outward −normal × start_dir)
// and the end (outward normal × end_dir).
struct ElbowFeature {
  Vec3 centre{}, normal{0, 0, 1}, start_dir{1, 0, 0};
  double bend_radius = 0, angle = 0, outer_diameter = 0;
  friend bool operator==(const ElbowFeature&, const ElbowFeature&) = default;
};

// Tee: a run from run_start to run_end and a branch from the run's axis at branch_origin (on
// the run's axis) to branch_end (seed 000 Fig 11c); reducing when the diameters differ.
struct TeeFeature {
  Vec3 run_start{}, run_end{}, branch_origin{}, branch_end{};
  double run_diameter = 0, branch_diameter = 0;
  friend bool operator==(const TeeFeature&, const TeeFeature&) = default;
};

// Reducer: a cone from `start` (diameter start_diameter) to `end` (end_diameter). Concentric when
// eccentric_offset is 0; eccentric: the small end's axis is displaced by eccentric_offset along
// offset_dir (unit, ⟂ the axis) so that one side is flat (seed 000 Fig 11d).
struct ReducerFeature {
  Vec3 start{}, end{};
  double start_diameter = 0, end_diameter = 0;
  Vec3 offset_dir{0, 0, 0};
  double eccentric_offset = 0;
  friend bool operator==(const ReducerFeature&, const ReducerFeature&) = default;
};

// Cap: closes a pipe end at `base` (the port), bulging along `direction` by `height`.
struct CapFeature {
  Vec3 base{}, direction{1, 0, 0};
  double outer_diameter = 0, height = 0;
  friend bool operator==(const CapFeature&, const CapFeature&) = default;
};

enum class FlangeKind { kWeldNeck = 0, kSlipOn = 1, kBlind = 2 };

// Flange: a disc of outer_diameter and thickness from `face` (the gasket face centre) along
// `direction` (towards the pipe it welds to); a bore of bore_diameter unless blind; a weld-neck
// has a hub of hub_diameter and hub_length beyond the disc (seed 000 Fig 11b).
struct FlangeFeature {
  Vec3 face{}, direction{1, 0, 0};
  FlangeKind kind = FlangeKind::kSlipOn;
  double outer_diameter = 0, thickness = 0, bore_diameter = 0;
  double hub_diameter = 0, hub_length = 0;  // weld-neck only
  friend bool operator==(const FlangeFeature&, const FlangeFeature&) = default;
};

enum class SectionKind { kH = 0, kChannel = 1, kAngle = 2, kBar = 3, kRoundBar = 4 };

// Steel section (H/I, channel, angle), rectangular bar or solid round bar swept from start to end;
// `up` (unit, ⟂ the axis) is the web's direction (the section's depth). Channel and angle open
// towards −side where side = axis × up. A bar uses depth × width only; a round bar is a solid
// cylinder of diameter depth (= width; JIS G 3191 rounds), `up` only fixes its frame.
struct SteelFeature {
  Vec3 start{}, end{}, up{0, 0, 1};
  SectionKind kind = SectionKind::kH;
  double depth = 0, width = 0, web_thickness = 0, flange_thickness = 0;
  friend bool operator==(const SteelFeature&, const SteelFeature&) = default;
};

struct BallFeature {
  Vec3 centre{};
  double radius = 0;
  friend bool operator==(const BallFeature&, const BallFeature&) = default;
};

// Prism: a polygon traced on a plane (origin, unit normal, unit u axis in the plane; v = normal
// × u), vertices (u, v) counter-clockwise seen from +normal, swept along +normal by `thickness`
// (seed 000 Fig 10).
struct PrismFeature {
  Vec3 origin{}, normal{0, 0, 1}, u_axis{1, 0, 0};
  std::vector<std::array<double, 2>> polygon;
  double thickness = 0;
  friend bool operator==(const PrismFeature&, const PrismFeature&) = default;
};

// Box: centre, unit axes (x_axis, y_axis; z = x × y) and full sizes along them.
struct BoxFeature {
  Vec3 centre{}, x_axis{1, 0, 0}, y_axis{0, 1, 0}, size{};
  friend bool operator==(const BoxFeature&, const BoxFeature&) = default;
};

enum class BooleanOp { kUnion = 0, kDifference = 1, kIntersection = 2 };

// A general solid (seed 000 §5.3.1): `op` of the operands' solids, in order (difference: the
// first minus the rest). Operands are features of the same model that the Boolean consumes
// (they are kept, with `consumed_by` set, so that undoing the Boolean restores them).
struct BooleanFeature {
  BooleanOp op = BooleanOp::kUnion;
  std::vector<std::uint64_t> operands;
  friend bool operator==(const BooleanFeature&, const BooleanFeature&) = default;
};

using FeatureGeometry =
    std::variant<PipeFeature, ElbowFeature, TeeFeature, ReducerFeature, CapFeature, FlangeFeature,
                 SteelFeature, BallFeature, PrismFeature, BoxFeature, BooleanFeature>;

// "pipe", "elbow", "tee", "reducer", "cap", "flange", "steel", "ball", "prism", "box", "boolean"
// in the variant's order.
std::string_view FeatureTypeName(const FeatureGeometry& geometry);
// "h", "channel", "angle", "bar", "round-bar": a steel section's kind as the JSON and the STEP
// attributes name it.
std::string_view SectionKindName(SectionKind kind);

// Where a feature came from: a scan and, when detected or fitted, the primitive (its label in the
// scan's `labels` layer, 0 for a seeded fit) and the number of points it explained.
struct FeatureSource {
  std::uint32_t scan_id = 0;
  std::uint32_t primitive_label = 0;
  std::uint64_t points = 0;
  friend bool operator==(const FeatureSource&, const FeatureSource&) = default;
};

// An end where a part joins another: the axis point, the unit direction pointing out of the part,
// the diameter there.
struct Port {
  Vec3 point{}, direction{1, 0, 0};
  double diameter = 0;
  friend bool operator==(const Port&, const Port&) = default;
};

// This feature's port `port` meets `other`'s port `other_port` (both ways recorded).
struct Connection {
  std::uint32_t port = 0;
  std::uint64_t other = 0;
  std::uint32_t other_port = 0;
  friend bool operator==(const Connection&, const Connection&) = default;
};

struct Feature {
  std::uint64_t id = 0;  // unique in its model, never reused
  std::string name;      // "line 3 elbow 2"; may be empty
  FeatureGeometry geometry;
  StandardDesignation standard;
  std::vector<FeatureSource> sources;
  std::vector<Connection> connections;
  std::uint64_t consumed_by = 0;  // the Boolean feature that took it in; 0: a part of its own
  friend bool operator==(const Feature&, const Feature&) = default;
};

}  // namespace asbuilt
