// A store's world primitives as a worker of `model auto --cluster` hands them to rank 0
// (algorithms/jobs/model_input_codec.hpp): back bit for bit, several stores' joined in one
// process's order, and text that is no such document refused naming what is wrong.
#include "algorithms/jobs/model_input_codec.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>

namespace asbuilt {
namespace {

bool Same(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

bool Same(const Vec3& a, const Vec3& b) {
  return Same(a[0], b[0]) && Same(a[1], b[1]) && Same(a[2], b[2]);
}

ModelInputPrimitive Cylinder(std::uint32_t scan, std::uint32_t label) {
  ModelInputPrimitive p;
  p.scan_id = scan;
  p.label = label;
  p.surface.type = PrimitiveType::kCylinder;
  p.surface.axis_point = {0.1 + 0.2, -0.0, 1e-300};
  p.surface.axis_dir = {1.0 / 3.0, std::sqrt(2.0) / 3.0, -2.5e-17};
  p.surface.radius = 0.0573 * label;
  p.surface.normal = {std::numeric_limits<double>::quiet_NaN(), 0, 1};
  p.surface.offset = std::numeric_limits<double>::infinity();
  p.surface.half_angle = 1e-9;
  p.surface.center = {4, 5, 6};
  p.surface.major_radius = 7.25;
  p.surface.minor_radius = 0.125;
  p.axial_min = -1.0 / 7.0;
  p.axial_max = 12.000000000000002;
  p.points = 123456789012ull;
  p.pieces = {{{0.1, 0.2, 0.3}, {1.0 / 3.0, 2, 3}, 77}, {{-1, -2, -3}, {0, 0, 0}, 1}};
  return p;
}

TEST(ModelInputCodec, PrimitivesComeBackBitForBit) {
  ModelAutoInput input{{3, 5}, {Cylinder(3, 1), Cylinder(5, 2)}};
  input.primitives[1].surface.type = PrimitiveType::kTorus;
  const auto decoded = DecodeModelInput(EncodeModelInput(input));
  ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
  EXPECT_EQ(decoded->scans, input.scans);
  ASSERT_EQ(decoded->primitives.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const ModelInputPrimitive &a = input.primitives[i], &b = decoded->primitives[i];
    EXPECT_EQ(a.scan_id, b.scan_id);
    EXPECT_EQ(a.label, b.label);
    EXPECT_EQ(a.surface.type, b.surface.type);
    for (const auto member :
         {&Primitive::normal, &Primitive::axis_point, &Primitive::axis_dir, &Primitive::center})
      EXPECT_TRUE(Same(a.surface.*member, b.surface.*member));
    for (const auto member : {&Primitive::offset, &Primitive::radius, &Primitive::half_angle,
                              &Primitive::major_radius, &Primitive::minor_radius})
      EXPECT_TRUE(Same(a.surface.*member, b.surface.*member));
    EXPECT_TRUE(Same(a.axial_min, b.axial_min));
    EXPECT_TRUE(Same(a.axial_max, b.axial_max));
    EXPECT_EQ(a.points, b.points);
    ASSERT_EQ(a.pieces.size(), b.pieces.size());
    for (std::size_t k = 0; k < a.pieces.size(); ++k) {
      EXPECT_TRUE(Same(a.pieces[k].box_min, b.pieces[k].box_min));
      EXPECT_TRUE(Same(a.pieces[k].box_max, b.pieces[k].box_max));
      EXPECT_EQ(a.pieces[k].points, b.pieces[k].points);
    }
  }
}

// The base's scans 0 and 6, a shard's 2 and 4: one list by scan, each scan's primitives in the
// order its detection gave them.
TEST(ModelInputCodec, StoresJoinInScanOrderKeepingEachScansOrder) {
  const ModelAutoInput base{{0, 6}, {Cylinder(0, 9), Cylinder(0, 4), Cylinder(6, 1)}};
  const ModelAutoInput shard{{2, 4}, {Cylinder(2, 3), Cylinder(4, 8), Cylinder(4, 2)}};
  const ModelAutoInput all = JoinModelInputs({shard, base});
  EXPECT_EQ(all.scans, (std::vector<std::uint32_t>{0, 2, 4, 6}));
  std::vector<std::pair<std::uint32_t, std::uint32_t>> order;
  for (const ModelInputPrimitive& p : all.primitives)
    order.emplace_back(p.scan_id, p.label);
  EXPECT_EQ(order, (std::vector<std::pair<std::uint32_t, std::uint32_t>>{
                       {0, 9}, {0, 4}, {2, 3}, {4, 8}, {4, 2}, {6, 1}}));
}

TEST(ModelInputCodec, TextThatIsNoModelInputIsRefusedNamingWhatIsWrong) {
  for (const char* text : {"", "{}", R"({"format":"asbuilt-model-input","version":2})"}) {
    const auto decoded = DecodeModelInput(text);
    ASSERT_FALSE(decoded.ok()) << text;
    EXPECT_EQ(decoded.status().code(), StatusCode::kCorruption);
    EXPECT_NE(decoded.status().message().find("asbuilt-model-input version 1"), std::string::npos);
  }
  std::string text = EncodeModelInput({{1}, {Cylinder(1, 1)}});
  text.replace(text.find("\"type\":1"), 8, "\"type\":9");
  const auto decoded = DecodeModelInput(text);
  ASSERT_FALSE(decoded.ok());
  EXPECT_NE(decoded.status().message().find("primitive 0"), std::string::npos)
      << decoded.status().ToString();
  EXPECT_NE(decoded.status().message().find("primitive type 9"), std::string::npos)
      << decoded.status().ToString();
}

}  // namespace
}  // namespace asbuilt
