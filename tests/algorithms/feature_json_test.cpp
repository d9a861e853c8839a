// JSON of features: every type reads back as it was written; bad input names the field.
#include "algorithms/model/feature_json.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/support/feature_samples.hpp"

namespace asbuilt {
namespace {

using nlohmann::json;

TEST(FeatureJson, RoundTripsEveryType) {
  for (const Feature& f : testing::SampleFeatures()) {
    const json j = FeatureJson(f);
    EXPECT_EQ(j["type"], FeatureTypeName(f.geometry));
    auto back = FeatureFromJson(json::parse(j.dump()));
    ASSERT_TRUE(back.ok()) << back.status().ToString() << "\n" << j.dump(2);
    if (auto* elbow = std::get_if<ElbowFeature>(&back->geometry)) {
      // Degrees in JSON: the angle comes back within rounding.
      const double want = std::get<ElbowFeature>(f.geometry).angle;
      EXPECT_NEAR(elbow->angle, want, 1e-15);
      elbow->angle = want;
    }
    EXPECT_EQ(*back, f) << j.dump(2);
  }
}

TEST(FeatureJson, NamesEveryParameterInTheWorldFrame) {
  const json pipe = FeatureJson(testing::SampleFeatures()[0]);
  EXPECT_EQ(pipe["end"], json::array({4.0, 0.0, 1.0}));
  EXPECT_EQ(pipe["outer_diameter"], 0.219075);
  EXPECT_EQ(pipe["standard"]["size"], "NPS 8");
  EXPECT_EQ(pipe["connections"][0]["other"], 2);
  EXPECT_DOUBLE_EQ(FeatureJson(testing::SampleFeatures()[1])["angle_deg"].get<double>(), 90);
  EXPECT_EQ(FeatureJson(testing::SampleFeatures()[5])["kind"], "weld-neck");
  EXPECT_EQ(FeatureJson(testing::SampleFeatures()[10])["op"], "difference");
  const json model = ModelJson({4, testing::SampleFeatures()});
  EXPECT_EQ(model["frame"], "world");
  EXPECT_EQ(model["units"], "m");
  EXPECT_EQ(model["features"].size(), 11u);
}

TEST(FeatureJson, ParsesAMinimalFeatureWithDefaults) {
  const auto pipe = FeatureFromJson(json::parse(
      R"({"type": "pipe", "start": [0, 0, 0], "end": [1, 0, 0], "outer_diameter": 0.1})"));
  ASSERT_TRUE(pipe.ok()) << pipe.status().ToString();
  EXPECT_EQ(pipe->id, 0u);
  EXPECT_EQ(std::get<PipeFeature>(pipe->geometry), (PipeFeature{{0, 0, 0}, {1, 0, 0}, 0.1, 0}));
}

TEST(FeatureJson, RefusesBadInputNamingTheField) {
  const struct {
    const char* text;
    const char* message;
  } cases[] = {
      {R"([1])", "must be a JSON object"},
      {R"({"start": [0, 0, 0]})", "field 'type' is missing"},
      {R"({"type": "tube"})", "names no feature type: 'tube'"},
      {R"({"type": "pipe", "start": [0, 0, 0], "outer_diameter": 0.1})",
       "pipe: field 'end' is missing"},
      {R"({"type": "pipe", "start": [0, 0], "end": [1, 0, 0], "outer_diameter": 0.1})",
       "field 'start' must be an array of 3 numbers"},
      {R"({"type": "ball", "centre": [0, 0, 0], "radius": "big"})",
       "ball: field 'radius' must be a finite number"},
      {R"({"type": "ball", "centre": [0, 0, 0], "radius": 1, "colour": 3})",
       "field 'colour' is not a parameter of it"},
      {R"({"type": "flange", "face": [0, 0, 0], "direction": [1, 0, 0], "kind": "lap",
           "outer_diameter": 1, "thickness": 0.1})",
       "field 'kind' must be one of weld-neck"},
      {R"({"type": "boolean", "op": "union", "operands": [1, -2]})",
       "field 'operands' must be an array of feature ids"},
      {R"({"type": "ball", "centre": [0, 0, 0], "radius": 1, "sources": [{"scan": 0}]})",
       "sources[0]: field 'scan_id' is missing"},
      {R"({"type": "ball", "centre": [0, 0, 0], "radius": 1, "id": 1.5})",
       "field 'id' must be a non-negative integer"},
  };
  for (const auto& c : cases) {
    const auto f = FeatureFromJson(json::parse(c.text));
    ASSERT_FALSE(f.ok()) << c.text;
    EXPECT_EQ(f.status().code(), StatusCode::kBadInput);
    EXPECT_NE(f.status().message().find(c.message), std::string::npos)
        << c.text << " → " << f.status().message();
  }
}

}  // namespace
}  // namespace asbuilt
