// JSON of planes and lines: what is written reads back, with the indices the match files refer
// to, and malformed documents are refused naming the entry and field.
#include "algorithms/registration/registration_json.hpp"

#include <gtest/gtest.h>

namespace asbuilt {
namespace {

TEST(RegistrationJson, PlanesAndLinesRoundTripWithTheirIndices) {
  SupportedPlane a;
  a.normal = {0, 0, 1};
  a.offset = 1.6;
  a.centroid = {1, 2, -1.6};
  a.points = 12345;
  a.rms = 0.0012;
  a.mean_confidence = 0.98;
  a.bbox = {-1, -2, -1.6, 3, 4, -1.6};
  SupportedPlane b = a;
  b.normal = {0, 1, 0};
  b.offset = -8;
  PlaneLine l;
  l.point = {0, 8, -1.6};
  l.direction = {1, 0, 0};
  l.start = {-3, 8, -1.6};
  l.end = {4, 8, -1.6};
  l.plane_a = 0;
  l.plane_b = 1;
  l.angle_degrees = 90;
  const nlohmann::json document = {{"planes", PlanesJson({a, b})}, {"lines", LinesJson({l})}};
  EXPECT_EQ(document["planes"][1]["index"], 1);
  EXPECT_EQ(document["lines"][0]["length"], 7.0);
  const auto planes = PlanesFromJson(nlohmann::json::parse(document.dump()));
  ASSERT_TRUE(planes.ok()) << planes.status().ToString();
  ASSERT_EQ(planes->size(), 2u);
  EXPECT_EQ((*planes)[1].normal, b.normal);
  EXPECT_EQ((*planes)[1].offset, b.offset);
  EXPECT_EQ((*planes)[0].points, a.points);
  EXPECT_EQ((*planes)[0].bbox, a.bbox);
  const auto lines = LinesFromJson(nlohmann::json::parse(document.dump()));
  ASSERT_TRUE(lines.ok()) << lines.status().ToString();
  ASSERT_EQ(lines->size(), 1u);
  EXPECT_EQ((*lines)[0].start, l.start);
  EXPECT_EQ((*lines)[0].end, l.end);
  EXPECT_EQ((*lines)[0].plane_b, 1u);
}

TEST(RegistrationJson, MalformedDocumentsNameTheEntryAndField) {
  SupportedPlane a;
  nlohmann::json document = {{"planes", PlanesJson({a, a})}};
  document["planes"][1].erase("offset");
  auto planes = PlanesFromJson(document);
  ASSERT_FALSE(planes.ok());
  EXPECT_NE(planes.status().message().find("plane 1: field 'offset'"), std::string::npos)
      << planes.status().message();
  document = {{"planes", PlanesJson({a, a})}};
  document["planes"][1]["index"] = 5;
  EXPECT_NE(PlanesFromJson(document).status().message().find("position 1"), std::string::npos);
  document["planes"] = PlanesJson({a});
  document["planes"][0]["normal"] = {0, 0, 2};
  EXPECT_NE(PlanesFromJson(document).status().message().find("not a unit vector"),
            std::string::npos);
  EXPECT_EQ(LinesFromJson(document).status().code(), StatusCode::kBadInput);  // no "lines"
}

}  // namespace
}  // namespace asbuilt
