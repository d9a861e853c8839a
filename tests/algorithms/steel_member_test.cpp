// A steel member by hand (algorithms/model/construct/steel_member.hpp): the section looked up in
// the catalogue (an unknown size names the nearest), and placed behind the face of a fitted plane
// the two points lie on — a flange face has the depth behind it, a web face half the web (an H)
// or the width (a channel's back); the errors that name what does not make a member.
#include "algorithms/model/construct/steel_member.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace asbuilt {
namespace {

const StandardsCatalogue& Catalogue() {
  return *Standards().value();
}

Primitive Plane(const Vec3& normal, double offset) {
  Primitive p;
  p.type = PrimitiveType::kPlane;
  p.normal = normal;
  p.offset = offset;
  return p;
}

void ExpectNear(const Vec3& a, const Vec3& b, double tolerance = 1e-9) {
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(a[k], b[k], tolerance) << "component " << k;
}

TEST(SteelMember, LooksUpACatalogueSectionAndNamesTheNearestOfAnUnknownSize) {
  const auto h = LookUpSection(Catalogue(), "H 300x300x10x15");
  ASSERT_TRUE(h.ok()) << h.status().ToString();
  EXPECT_EQ(h->standard, "JIS G 3192");
  EXPECT_DOUBLE_EQ(h->depth, 0.3);
  const auto unknown = LookUpSection(Catalogue(), "H 300x300x12x15");
  ASSERT_EQ(unknown.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(unknown.status().message().find("nearest: 'H 300x300x10x15'"), std::string::npos)
      << unknown.status().message();
  const auto kind = LookUpSection(Catalogue(), "Z 100x50");
  ASSERT_EQ(kind.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(kind.status().message().find("'SQ'"), std::string::npos) << kind.status().message();
}

TEST(SteelMember, IsPlacedBehindTheFlangeOrWebFaceTheTwoPointsLieOn) {
  const SteelSection h = LookUpSection(Catalogue(), "H 300x300x10x15").value();
  // A beam's top flange seen from above (normal +z, z = 3), its ends clicked 1 mm off the face.
  const Vec3 ends[] = {{0, 0, 3.001}, {6, 0, 2.999}};
  const auto beam = SteelFromFace(Plane({0, 0, 1}, -3), ends, SteelFace::kFlange, h);
  ASSERT_TRUE(beam.ok()) << beam.status().ToString();
  const auto& b = std::get<SteelFeature>(beam->geometry);
  ExpectNear(b.start, {0, 0, 2.85});
  ExpectNear(b.end, {6, 0, 2.85});
  ExpectNear(b.up, {0, 0, 1});
  EXPECT_EQ(b.kind, SectionKind::kH);
  EXPECT_DOUBLE_EQ(b.width, 0.3);
  EXPECT_DOUBLE_EQ(b.flange_thickness, 0.015);
  EXPECT_EQ(beam->standard.size, "H 300x300x10x15");
  // A column's web seen from +x (the plane x = 1): the centre half the web behind, the flanges
  // across the face.
  const Vec3 column_ends[] = {{1, 0, 0}, {1, 0, 4}};
  const auto column = SteelFromFace(Plane({1, 0, 0}, -1), column_ends, SteelFace::kWeb, h);
  ASSERT_TRUE(column.ok()) << column.status().ToString();
  const auto& c = std::get<SteelFeature>(column->geometry);
  ExpectNear(c.start, {0.995, 0, 0});
  ExpectNear(c.end, {0.995, 0, 4});
  EXPECT_NEAR(std::abs(c.up[1]), 1, 1e-12);  // across the axis, in the face
  // A channel's back: its web's outer face is the plane (side = axis × up points out of it).
  const SteelSection channel = LookUpSection(Catalogue(), "[ 300x90x9x13").value();
  const auto ch = SteelFromFace(Plane({1, 0, 0}, -1), column_ends, SteelFace::kWeb, channel);
  ASSERT_TRUE(ch.ok()) << ch.status().ToString();
  const auto& k = std::get<SteelFeature>(ch->geometry);
  ExpectNear(k.start, {1 - 0.045, 0, 0});
  const Vec3 axis{0, 0, 1};
  const Vec3 side{axis[1] * k.up[2] - axis[2] * k.up[1], axis[2] * k.up[0] - axis[0] * k.up[2],
                  axis[0] * k.up[1] - axis[1] * k.up[0]};
  ExpectNear(side, {1, 0, 0});
  // An angle's flange face is its lower leg's: up points into the face.
  const SteelSection angle = LookUpSection(Catalogue(), "L 75x75x9").value();
  const Vec3 under[] = {{0, 0, 3}, {2, 0, 3}};
  const auto l = SteelFromFace(Plane({0, 0, -1}, 3), under, SteelFace::kFlange, angle);
  ASSERT_TRUE(l.ok()) << l.status().ToString();
  ExpectNear(std::get<SteelFeature>(l->geometry).start, {0, 0, 3.0375});
  ExpectNear(std::get<SteelFeature>(l->geometry).up, {0, 0, 1});
}

TEST(SteelMember, RefusesWhatMakesNoMemberSayingWhy) {
  const SteelSection h = LookUpSection(Catalogue(), "H 300x300x10x15").value();
  const Primitive floor = Plane({0, 0, 1}, 0);
  const auto why = [&](const Primitive& plane, std::vector<Vec3> ends) {
    const auto made = SteelFromFace(plane, ends, SteelFace::kFlange, h);
    EXPECT_EQ(made.status().code(), StatusCode::kInvalidArgument);
    return made.status().message();
  };
  Primitive cylinder;
  cylinder.type = PrimitiveType::kCylinder;
  EXPECT_NE(why(cylinder, {{0, 0, 0}, {1, 0, 0}}).find("needs a plane"), std::string::npos);
  EXPECT_NE(why(floor, {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}).find("got 3"), std::string::npos);
  EXPECT_NE(why(floor, {{0, 0, 0}, {1, 0, 0.5}}).find("point 2 lies 0.500 m off the plane"),
            std::string::npos);
  EXPECT_NE(why(floor, {{0, 0, 0}, {0.01, 0.01, 0}}).find("no axis"), std::string::npos);
  EXPECT_EQ(ParseSteelFace("side").status().code(), StatusCode::kInvalidArgument);
  // Along a centre line: a vertical member needs its web's direction; up along the axis is none.
  EXPECT_NE(SteelFromCentreLine(h, {0, 0, 0}, {0, 0, 4}, std::nullopt)
                .status()
                .message()
                .find("vertical member needs the direction of its web"),
            std::string::npos);
  EXPECT_EQ(SteelFromCentreLine(h, {0, 0, 0}, {4, 0, 0}, Vec3{2, 0, 0}).status().code(),
            StatusCode::kInvalidArgument);
  const auto tilted = SteelFromCentreLine(h, {0, 0, 0}, {4, 0, 0}, Vec3{1, 0, 1});
  ASSERT_TRUE(tilted.ok()) << tilted.status().ToString();
  ExpectNear(std::get<SteelFeature>(tilted->geometry).up, {0, 0, 1});
}

}  // namespace
}  // namespace asbuilt
