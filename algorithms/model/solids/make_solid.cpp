// MakeSolid for the part types (pipe, elbow, tee, reducer, cap, flange, steel, ball, prism, box):
// each feature's parameters checked, then its B-rep made (storage/feature.hpp defines them).
// Axisymmetric parts are profiles revolved about their axis (exact, no Booleans); sections and
// prisms are polygon faces swept along a vector; only the tee needs a Boolean.
#include <BRepAlgoAPI_Fuse.hxx>
#include <BRepBuilderAPI_MakeEdge.hxx>
#include <BRepBuilderAPI_MakeFace.hxx>
#include <BRepBuilderAPI_MakePolygon.hxx>
#include <BRepBuilderAPI_MakeWire.hxx>
#include <BRepBuilderAPI_Transform.hxx>
#include <BRepOffsetAPI_ThruSections.hxx>
#include <BRepPrimAPI_MakeBox.hxx>
#include <BRepPrimAPI_MakeCone.hxx>
#include <BRepPrimAPI_MakeCylinder.hxx>
#include <BRepPrimAPI_MakePrism.hxx>
#include <BRepPrimAPI_MakeRevol.hxx>
#include <BRepPrimAPI_MakeSphere.hxx>
#include <Geom_Ellipse.hxx>
#include <Geom_TrimmedCurve.hxx>
#include <cmath>
#include <gp.hxx>
#include <gp_Ax2.hxx>
#include <gp_Ax3.hxx>
#include <gp_Circ.hxx>
#include <gp_Elips.hxx>
#include <gp_Trsf.hxx>
#include <numbers>
#include <optional>
#include <vector>

#include "algorithms/model/solids/solid_shape.hpp"
#include "algorithms/model/solids/solid_vector.hpp"

namespace asbuilt {

std::string DescribeFeature(const Feature& feature) {
  std::string text = "feature " + std::to_string(feature.id);
  if (!feature.name.empty()) text += " '" + feature.name + "'";
  return text + " (" + std::string(FeatureTypeName(feature.geometry)) + ")";
}

namespace {

using solid_vector::Cross;
using solid_vector::Dot;
using solid_vector::Norm;
using solid_vector::Sub;

// Collects the first problem of a feature's parameters.
class Checks {
 public:
  void Require(bool holds, const std::string& what) {
    if (!holds && problem_.empty()) problem_ = what;
  }
  void Positive(double value, const char* name) {
    Require(std::isfinite(value) && value > 0,
            std::string(name) + " must be > 0 (is " + solid_vector::Text(value) + ")");
  }
  void Point(const Vec3& p, const char* name) {
    Require(solid_vector::Finite(p), std::string(name) + " is not a finite point");
  }
  void Unit(const Vec3& v, const char* name) {
    Require(solid_vector::Finite(v) && std::abs(Norm(v) - 1) <= 1e-6,
            std::string(name) + " must be a unit vector (|" + name +
                "| = " + solid_vector::Text(Norm(v)) + ")");
  }
  void Perpendicular(const Vec3& a, const Vec3& b, const char* what) {
    Require(std::abs(Dot(a, b)) <= 1e-6 * std::max(1.0, Norm(a) * Norm(b)),
            std::string(what) + " must be perpendicular (cosine " +
                solid_vector::Text(Dot(a, b) / std::max(1e-300, Norm(a) * Norm(b))) + ")");
  }
  // OCCT could not make what valid parameters describe (kUnsupported, not the caller's fault).
  void OcctFailed(const std::string& what) {
    Require(false, what);
    occt_failed_ = true;
  }
  bool ok() const { return problem_.empty(); }
  bool occt_failed() const { return occt_failed_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string problem_;
  bool occt_failed_ = false;
};

gp_Pnt P(const Vec3& v) {
  return {v[0], v[1], v[2]};
}
gp_Dir D(const Vec3& v) {
  return {v[0], v[1], v[2]};
}
Vec3 Unit(const Vec3& v) {
  return solid_vector::Scale(v, 1 / Norm(v));
}
// A unit vector perpendicular to unit `d`.
Vec3 AnyPerpendicular(const Vec3& d) {
  const Vec3 other = std::abs(d[0]) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  return Unit(Cross(d, other));
}

// A planar face bounded by the closed polygon of `points` (3D, in order).
TopoDS_Face PolygonFace(const std::vector<gp_Pnt>& points) {
  BRepBuilderAPI_MakePolygon polygon;
  for (const gp_Pnt& p : points)
    polygon.Add(p);
  polygon.Close();
  return BRepBuilderAPI_MakeFace(polygon.Wire(), /*OnlyPlane=*/true).Face();
}

// The (r, z) profile polygon at `origin` (r along `radial`, z along `axis`) revolved once about
// the axis: pipes, flanges.
TopoDS_Shape RevolveProfile(const std::vector<std::array<double, 2>>& rz, const Vec3& origin,
                            const Vec3& axis, const Vec3& radial) {
  std::vector<gp_Pnt> points;
  for (const auto& [r, z] : rz)
    points.push_back(P(solid_vector::Add(
        origin, solid_vector::Add(solid_vector::Scale(radial, r), solid_vector::Scale(axis, z)))));
  return BRepPrimAPI_MakeRevol(PolygonFace(points), gp_Ax1(P(origin), D(axis)),
                               2 * std::numbers::pi)
      .Shape();
}

TopoDS_Face Disc(const Vec3& centre, const Vec3& normal, const Vec3& x_dir, double radius) {
  const gp_Circ circle(gp_Ax2(P(centre), D(normal), D(x_dir)), radius);
  const TopoDS_Wire wire = BRepBuilderAPI_MakeWire(BRepBuilderAPI_MakeEdge(circle).Edge()).Wire();
  return BRepBuilderAPI_MakeFace(wire, /*OnlyPlane=*/true).Face();
}

TopoDS_Wire Circle(const Vec3& centre, const Vec3& normal, const Vec3& x_dir, double radius) {
  const gp_Circ circle(gp_Ax2(P(centre), D(normal), D(x_dir)), radius);
  return BRepBuilderAPI_MakeWire(BRepBuilderAPI_MakeEdge(circle).Edge()).Wire();
}

using Made = std::optional<TopoDS_Shape>;  // nullopt: `checks` says why

Made Pipe(const PipeFeature& f, Checks& checks) {
  checks.Point(f.start, "start");
  checks.Point(f.end, "end");
  checks.Positive(f.outer_diameter, "outer_diameter");
  const Vec3 axis = Sub(f.end, f.start);
  const double length = Norm(axis);
  checks.Positive(length, "the length |end - start|");
  checks.Require(std::isfinite(f.wall_thickness) && f.wall_thickness >= 0 &&
                     f.wall_thickness < f.outer_diameter / 2,
                 "wall_thickness must be in [0, outer_diameter / 2) (is " +
                     solid_vector::Text(f.wall_thickness) + ")");
  if (!checks.ok()) return std::nullopt;
  const Vec3 d = Unit(axis);
  const double outer = f.outer_diameter / 2;
  if (f.wall_thickness == 0)
    return BRepPrimAPI_MakeCylinder(gp_Ax2(P(f.start), D(d)), outer, length).Shape();
  const double inner = outer - f.wall_thickness;
  return RevolveProfile({{inner, 0}, {outer, 0}, {outer, length}, {inner, length}}, f.start, d,
                        AnyPerpendicular(d));
}

Made Elbow(const ElbowFeature& f, Checks& checks) {
  checks.Point(f.centre, "centre");
  checks.Unit(f.normal, "normal");
  checks.Unit(f.start_dir, "start_dir");
  checks.Perpendicular(f.normal, f.start_dir, "normal and start_dir");
  checks.Positive(f.outer_diameter, "outer_diameter");
  checks.Require(std::isfinite(f.angle) && f.angle > 0 && f.angle <= std::numbers::pi + 1e-12,
                 "angle must be in (0, pi] radians (is " + solid_vector::Text(f.angle) + ")");
  checks.Require(std::isfinite(f.bend_radius) && f.bend_radius > f.outer_diameter / 2,
                 "bend_radius must exceed the tube's radius outer_diameter / 2 (bend_radius " +
                     solid_vector::Text(f.bend_radius) + ", radius " +
                     solid_vector::Text(f.outer_diameter / 2) + ")");
  if (!checks.ok()) return std::nullopt;
  // The tube's disc at the start port, swept about the bend's axis (seed 000 Fig 11a).
  const Vec3 start = solid_vector::Add(f.centre, solid_vector::Scale(f.start_dir, f.bend_radius));
  const Vec3 tangent = Cross(f.normal, f.start_dir);
  const TopoDS_Face disc = Disc(start, tangent, f.start_dir, f.outer_diameter / 2);
  return BRepPrimAPI_MakeRevol(disc, gp_Ax1(P(f.centre), D(f.normal)), f.angle).Shape();
}

Made Tee(const TeeFeature& f, Checks& checks) {
  checks.Point(f.run_start, "run_start");
  checks.Point(f.run_end, "run_end");
  checks.Point(f.branch_origin, "branch_origin");
  checks.Point(f.branch_end, "branch_end");
  checks.Positive(f.run_diameter, "run_diameter");
  checks.Positive(f.branch_diameter, "branch_diameter");
  const Vec3 run = Sub(f.run_end, f.run_start), branch = Sub(f.branch_end, f.branch_origin);
  const double run_length = Norm(run), branch_length = Norm(branch);
  checks.Positive(run_length, "the run's length |run_end - run_start|");
  checks.Positive(branch_length, "the branch's length |branch_end - branch_origin|");
  if (!checks.ok()) return std::nullopt;
  const Vec3 d = Unit(run);
  const Vec3 from_start = Sub(f.branch_origin, f.run_start);
  const double along = Dot(from_start, d);
  const double off_axis = Norm(Sub(from_start, solid_vector::Scale(d, along)));
  const double tolerance = 1e-6 * std::max(1.0, run_length);
  checks.Require(off_axis <= tolerance, "branch_origin must lie on the run's axis (it is " +
                                            solid_vector::Text(off_axis) + " m off it)");
  checks.Require(along >= -tolerance && along <= run_length + tolerance,
                 "branch_origin must lie between run_start and run_end (at " +
                     solid_vector::Text(along) + " m of the run's " +
                     solid_vector::Text(run_length) + " m)");
  if (!checks.ok()) return std::nullopt;
  // Made in the tee's own frame (the run along x from the origin, the branch in the x-y plane)
  // and then placed: an equal tee's two cylinders meet where they are tangent, which the Boolean
  // survives only with its axes exactly in one plane (world coordinates put them microradians
  // apart), and a branch within a microradian of the run's normal is made at it exactly.
  const Vec3 b = Unit(branch);
  double b_along = Dot(b, d);
  const Vec3 side = Sub(b, solid_vector::Scale(d, b_along));
  double b_side = Norm(side);
  checks.Require(b_side > 1e-9, "the branch must not be parallel to the run");
  if (!checks.ok()) return std::nullopt;
  const Vec3 y = solid_vector::Scale(side, 1 / b_side);
  if (std::abs(b_along) < 1e-6) b_along = 0, b_side = 1;
  const TopoDS_Shape run_solid = BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(0, 0, 0), gp_Dir(1, 0, 0)),
                                                          f.run_diameter / 2, run_length)
                                     .Shape();
  const TopoDS_Shape branch_solid =
      BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(along, 0, 0), gp_Dir(b_along, b_side, 0)),
                               f.branch_diameter / 2, branch_length)
          .Shape();
  BRepAlgoAPI_Fuse fuse(run_solid, branch_solid);
  if (fuse.HasErrors()) {
    checks.OcctFailed("OCCT could not unite the run and the branch cylinders");
    return std::nullopt;
  }
  gp_Trsf place;
  place.SetDisplacement(gp_Ax3(gp::XOY()), gp_Ax3(P(f.run_start), D(Cross(d, y)), D(d)));
  return BRepBuilderAPI_Transform(fuse.Shape(), place, true).Shape();
}

Made Reducer(const ReducerFeature& f, Checks& checks) {
  checks.Point(f.start, "start");
  checks.Point(f.end, "end");
  checks.Positive(f.start_diameter, "start_diameter");
  checks.Positive(f.end_diameter, "end_diameter");
  const Vec3 axis = Sub(f.end, f.start);
  const double length = Norm(axis);
  checks.Positive(length, "the length |end - start|");
  checks.Require(
      std::isfinite(f.eccentric_offset) && f.eccentric_offset >= 0,
      "eccentric_offset must be >= 0 (is " + solid_vector::Text(f.eccentric_offset) + ")");
  if (!checks.ok()) return std::nullopt;
  const Vec3 d = Unit(axis);
  const double r1 = f.start_diameter / 2, r2 = f.end_diameter / 2;
  if (f.eccentric_offset == 0) {
    if (r1 == r2) return BRepPrimAPI_MakeCylinder(gp_Ax2(P(f.start), D(d)), r1, length).Shape();
    return BRepPrimAPI_MakeCone(gp_Ax2(P(f.start), D(d)), r1, r2, length).Shape();
  }
  checks.Unit(f.offset_dir, "offset_dir (eccentric)");
  checks.Perpendicular(f.offset_dir, d, "offset_dir and the axis");
  if (!checks.ok()) return std::nullopt;
  // Two parallel circles with the same parametrisation: the ruled loft between them cuts every
  // plane across the axis in a circle (an oblique frustum, seed 000 Fig 11d).
  Vec3 start_centre = f.start, end_centre = f.end;
  const Vec3 shift = solid_vector::Scale(f.offset_dir, f.eccentric_offset);
  if (r2 <= r1)
    end_centre = solid_vector::Add(end_centre, shift);
  else
    start_centre = solid_vector::Add(start_centre, shift);
  BRepOffsetAPI_ThruSections loft(/*isSolid=*/true, /*ruled=*/true);
  loft.AddWire(Circle(start_centre, d, f.offset_dir, r1));
  loft.AddWire(Circle(end_centre, d, f.offset_dir, r2));
  loft.CheckCompatibility(false);
  loft.Build();
  if (!loft.IsDone()) {
    checks.OcctFailed("OCCT could not loft the eccentric cone");
    return std::nullopt;
  }
  return loft.Shape();
}

Made Cap(const CapFeature& f, Checks& checks) {
  checks.Point(f.base, "base");
  checks.Unit(f.direction, "direction");
  checks.Positive(f.outer_diameter, "outer_diameter");
  checks.Positive(f.height, "height");
  if (!checks.ok()) return std::nullopt;
  // A quarter ellipse (semi-axes radius across, height along) revolved: a half ellipsoid, a
  // hemisphere when height = radius (ASME B16.9 caps are close to 2:1 ellipsoidal heads).
  const double radius = f.outer_diameter / 2;
  const Vec3 u = AnyPerpendicular(f.direction);
  const gp_Pnt base = P(f.base);
  const gp_Pnt rim = P(solid_vector::Add(f.base, solid_vector::Scale(u, radius)));
  const gp_Pnt apex = P(solid_vector::Add(f.base, solid_vector::Scale(f.direction, f.height)));
  const bool wide = radius >= f.height;
  // gp_Elips: major axis along the frame's X, minor along Y = Z × X.
  const Vec3 major = wide ? u : f.direction, minor = wide ? f.direction : u;
  const gp_Elips ellipse(gp_Ax2(base, D(Cross(major, minor)), D(major)), wide ? radius : f.height,
                         wide ? f.height : radius);
  // The quarter from X (parameter 0) to Y (π/2): rim to apex, or apex to rim.
  const Handle(Geom_TrimmedCurve) arc =
      new Geom_TrimmedCurve(new Geom_Ellipse(ellipse), 0, std::numbers::pi / 2);
  BRepBuilderAPI_MakeWire wire;
  wire.Add(BRepBuilderAPI_MakeEdge(arc).Edge());
  wire.Add(BRepBuilderAPI_MakeEdge(apex, base).Edge());
  wire.Add(BRepBuilderAPI_MakeEdge(base, rim).Edge());
  const TopoDS_Face face = BRepBuilderAPI_MakeFace(wire.Wire(), /*OnlyPlane=*/true).Face();
  return BRepPrimAPI_MakeRevol(face, gp_Ax1(base, D(f.direction)), 2 * std::numbers::pi).Shape();
}

Made Flange(const FlangeFeature& f, Checks& checks) {
  checks.Point(f.face, "face");
  checks.Unit(f.direction, "direction");
  checks.Positive(f.outer_diameter, "outer_diameter");
  checks.Positive(f.thickness, "thickness");
  if (f.kind != FlangeKind::kBlind) {
    checks.Positive(f.bore_diameter, "bore_diameter");
    checks.Require(f.bore_diameter < f.outer_diameter,
                   "bore_diameter must be below outer_diameter (bore " +
                       solid_vector::Text(f.bore_diameter) + ", outer " +
                       solid_vector::Text(f.outer_diameter) + ")");
  }
  if (f.kind == FlangeKind::kWeldNeck) {
    checks.Positive(f.hub_length, "hub_length (weld-neck)");
    checks.Require(std::isfinite(f.hub_diameter) && f.hub_diameter > f.bore_diameter &&
                       f.hub_diameter <= f.outer_diameter,
                   "hub_diameter must be in (bore_diameter, outer_diameter] (is " +
                       solid_vector::Text(f.hub_diameter) + ")");
  }
  if (!checks.ok()) return std::nullopt;
  const double ro = f.outer_diameter / 2, t = f.thickness;
  if (f.kind == FlangeKind::kBlind)
    return BRepPrimAPI_MakeCylinder(gp_Ax2(P(f.face), D(f.direction)), ro, t).Shape();
  const double rb = f.bore_diameter / 2;
  std::vector<std::array<double, 2>> profile = {{rb, 0}, {ro, 0}, {ro, t}};
  if (f.kind == FlangeKind::kWeldNeck) {
    const double rh = f.hub_diameter / 2, end = t + f.hub_length;
    if (rh < ro) profile.push_back({rh, t});
    profile.push_back({rh, end});
    profile.push_back({rb, end});
  } else {
    profile.push_back({rb, t});
  }
  return RevolveProfile(profile, f.face, f.direction, AnyPerpendicular(f.direction));
}

// The section's outline in (side, up), its bounding rectangle width × depth centred on the axis.
std::vector<std::array<double, 2>> SectionOutline(const SteelFeature& f) {
  const double b = f.width / 2, d = f.depth / 2, tw = f.web_thickness, tf = f.flange_thickness;
  switch (f.kind) {
    case SectionKind::kH:
      return {{-b, -d},           {b, -d},      {b, -d + tf}, {tw / 2, -d + tf}, {tw / 2, d - tf},
              {b, d - tf},        {b, d},       {-b, d},      {-b, d - tf},      {-tw / 2, d - tf},
              {-tw / 2, -d + tf}, {-b, -d + tf}};
    case SectionKind::kChannel:  // web along +side, flanges reaching to -side
      return {{-b, -d},         {b, -d},           {b, d},       {-b, d}, {-b, d - tf},
              {b - tw, d - tf}, {b - tw, -d + tf}, {-b, -d + tf}};
    case SectionKind::kAngle:  // leg along up at +side, leg along side at -up
      return {{-b, -d}, {b, -d}, {b, d}, {b - tw, d}, {b - tw, -d + tf}, {-b, -d + tf}};
    case SectionKind::kBar:
    case SectionKind::kRoundBar:  // made as a cylinder (Steel); its bounding square here
      return {{-b, -d}, {b, -d}, {b, d}, {-b, d}};
  }
  return {};
}

Made Steel(const SteelFeature& f, Checks& checks) {
  checks.Point(f.start, "start");
  checks.Point(f.end, "end");
  checks.Positive(f.depth, "depth");
  checks.Positive(f.width, "width");
  const Vec3 axis = Sub(f.end, f.start);
  checks.Positive(Norm(axis), "the length |end - start|");
  checks.Unit(f.up, "up");
  if (!checks.ok()) return std::nullopt;
  checks.Perpendicular(f.up, Unit(axis), "up and the axis");
  if (f.kind == SectionKind::kRoundBar) {  // a solid cylinder of diameter depth
    checks.Require(f.depth == f.width, "a round bar's depth and width are its diameter (depth " +
                                           solid_vector::Text(f.depth) + ", width " +
                                           solid_vector::Text(f.width) + ")");
    if (!checks.ok()) return std::nullopt;
    const Vec3 d = Unit(axis);
    return BRepPrimAPI_MakeCylinder(gp_Ax2(P(f.start), D(d)), f.depth / 2, Norm(axis)).Shape();
  }
  if (f.kind != SectionKind::kBar) {
    checks.Positive(f.web_thickness, "web_thickness");
    checks.Positive(f.flange_thickness, "flange_thickness");
    checks.Require(f.web_thickness < f.width, "web_thickness must be below width (web " +
                                                  solid_vector::Text(f.web_thickness) + ", width " +
                                                  solid_vector::Text(f.width) + ")");
    const double flanges = f.kind == SectionKind::kAngle ? 1 : 2;
    checks.Require(flanges * f.flange_thickness < f.depth,
                   (flanges == 2 ? "2 × flange_thickness" : std::string("flange_thickness")) +
                       " must be below depth (flange " + solid_vector::Text(f.flange_thickness) +
                       ", depth " + solid_vector::Text(f.depth) + ")");
  }
  if (!checks.ok()) return std::nullopt;
  const Vec3 side = Cross(Unit(axis), f.up);
  std::vector<gp_Pnt> points;
  for (const auto& [s, u] : SectionOutline(f))
    points.push_back(P(solid_vector::Add(
        f.start, solid_vector::Add(solid_vector::Scale(side, s), solid_vector::Scale(f.up, u)))));
  return BRepPrimAPI_MakePrism(PolygonFace(points), gp_Vec(axis[0], axis[1], axis[2])).Shape();
}

Made Ball(const BallFeature& f, Checks& checks) {
  checks.Point(f.centre, "centre");
  checks.Positive(f.radius, "radius");
  if (!checks.ok()) return std::nullopt;
  return BRepPrimAPI_MakeSphere(P(f.centre), f.radius).Shape();
}

Made Box(const BoxFeature& f, Checks& checks) {
  checks.Point(f.centre, "centre");
  checks.Unit(f.x_axis, "x_axis");
  checks.Unit(f.y_axis, "y_axis");
  checks.Perpendicular(f.x_axis, f.y_axis, "x_axis and y_axis");
  checks.Positive(f.size[0], "size x");
  checks.Positive(f.size[1], "size y");
  checks.Positive(f.size[2], "size z");
  if (!checks.ok()) return std::nullopt;
  const Vec3 z = Cross(f.x_axis, f.y_axis);
  Vec3 corner = f.centre;
  corner = Sub(corner, solid_vector::Scale(f.x_axis, f.size[0] / 2));
  corner = Sub(corner, solid_vector::Scale(f.y_axis, f.size[1] / 2));
  corner = Sub(corner, solid_vector::Scale(z, f.size[2] / 2));
  return BRepPrimAPI_MakeBox(gp_Ax2(P(corner), D(z), D(f.x_axis)), f.size[0], f.size[1], f.size[2])
      .Shape();
}

Made Prism(const PrismFeature& f, Checks& checks) {
  checks.Point(f.origin, "origin");
  checks.Unit(f.normal, "normal");
  checks.Unit(f.u_axis, "u_axis");
  checks.Perpendicular(f.normal, f.u_axis,
                       "normal and u_axis (else the polygon does not lie in the plane)");
  checks.Positive(f.thickness, "thickness");
  if (!checks.ok()) return std::nullopt;
  const std::string problem = solid_vector::PolygonProblem(f.polygon);
  checks.Require(problem.empty(), problem);
  if (!checks.ok()) return std::nullopt;
  const Vec3 v = Cross(f.normal, f.u_axis);
  std::vector<gp_Pnt> points;
  for (const auto& [x, y] : f.polygon)
    points.push_back(P(solid_vector::Add(
        f.origin, solid_vector::Add(solid_vector::Scale(f.u_axis, x), solid_vector::Scale(v, y)))));
  const Vec3 sweep = solid_vector::Scale(f.normal, f.thickness);
  return BRepPrimAPI_MakePrism(PolygonFace(points), gp_Vec(sweep[0], sweep[1], sweep[2])).Shape();
}

Made Part(const FeatureGeometry& geometry, Checks& checks) {
  return std::visit(
      [&](const auto& g) -> Made {
        using T = std::decay_t<decltype(g)>;
        if constexpr (std::is_same_v<T, PipeFeature>) return Pipe(g, checks);
        if constexpr (std::is_same_v<T, ElbowFeature>) return Elbow(g, checks);
        if constexpr (std::is_same_v<T, TeeFeature>) return Tee(g, checks);
        if constexpr (std::is_same_v<T, ReducerFeature>) return Reducer(g, checks);
        if constexpr (std::is_same_v<T, CapFeature>) return Cap(g, checks);
        if constexpr (std::is_same_v<T, FlangeFeature>) return Flange(g, checks);
        if constexpr (std::is_same_v<T, SteelFeature>) return Steel(g, checks);
        if constexpr (std::is_same_v<T, BallFeature>) return Ball(g, checks);
        if constexpr (std::is_same_v<T, PrismFeature>) return Prism(g, checks);
        if constexpr (std::is_same_v<T, BoxFeature>) return Box(g, checks);
        if constexpr (std::is_same_v<T, BooleanFeature>) {
          checks.Require(false, "a Boolean needs its operands (MakeSolid with the model)");
          return std::nullopt;
        }
      },
      geometry);
}

}  // namespace

Result<Solid> FinishSolid(const Feature& feature, TopoDS_Shape shape) {
  Solid solid = SolidOf(std::move(shape));
  if (Status check = solid.Check(); !check.ok())
    return Status::Unsupported(DescribeFeature(feature) + ": " + check.message());
  return solid;
}

Result<Solid> MakeSolid(const Feature& feature) {
  Checks checks;
  try {
    Made shape = Part(feature.geometry, checks);
    if (!shape) {
      const std::string message = DescribeFeature(feature) + ": " + checks.problem();
      return checks.occt_failed() ? Status::Unsupported(message) : Status::InvalidArgument(message);
    }
    return FinishSolid(feature, std::move(*shape));
  } catch (const Standard_Failure& failure) {
    return Status::Unsupported(DescribeFeature(feature) + ": OCCT failed: " + OcctMessage(failure));
  } catch (const std::exception& failure) {
    return Status::Unsupported(DescribeFeature(feature) + ": " + failure.what());
  }
}

}  // namespace asbuilt
