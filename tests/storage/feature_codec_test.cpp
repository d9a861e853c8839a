// The feature codec: every field of every type survives the round trip; bytes that are not a
// feature record (truncated, flipped, over a limit, of a newer schema, misplaced) are a clear
// error and never a crash or a partial feature.
#include "storage/feature_codec.hpp"

#include <gtest/gtest.h>

#include <random>

#include "storage/blob_codec.hpp"
#include "tests/support/feature_samples.hpp"

namespace asbuilt {
namespace {

TEST(FeatureCodec, RoundTripsEveryFieldOfEveryType) {
  const std::vector<Feature> samples = testing::SampleFeatures();
  ASSERT_EQ(samples.size(), std::variant_size_v<FeatureGeometry>);
  for (const Feature& f : samples) {
    EXPECT_EQ(f.geometry.index() + 1, f.id) << "one sample per type, in the variant's order";
    const auto decoded = DecodeFeature(EncodeFeature(f));
    ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
    EXPECT_EQ(*decoded, f) << FeatureTypeName(f.geometry);
  }
}

TEST(FeatureCodec, KeepsTextsAsBytesAndEmptyLists) {
  Feature f;
  f.id = 7;
  f.name = std::string("a\0b \xc3\xa9", 6);  // an embedded NUL and UTF-8
  f.geometry = BallFeature{{1, 2, 3}, 0.5};
  const auto decoded = DecodeFeature(EncodeFeature(f));
  ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
  EXPECT_EQ(*decoded, f);
}

TEST(FeatureCodec, RecordsRemovalsAndTheirVersion) {
  const StoredFeature removal{12, 5, std::nullopt};
  const auto decoded = DecodeStoredFeature(EncodeStoredFeature(removal), "record");
  ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
  EXPECT_EQ(*decoded, removal);
  EXPECT_FALSE(DecodeFeature(EncodeStoredFeature(removal)).ok());
}

TEST(FeatureCodec, RefusesTruncatedAndFlippedBlobs) {
  const std::vector<std::uint8_t> blob = EncodeFeature(testing::SampleFeatures()[8]);
  for (std::size_t size = 0; size < blob.size(); ++size) {
    const auto decoded = DecodeStoredFeature(std::span(blob.data(), size), "feature 9 version 1");
    ASSERT_FALSE(decoded.ok()) << size;
    EXPECT_EQ(decoded.status().code(), StatusCode::kCorruption);
    EXPECT_NE(decoded.status().message().find("feature 9 version 1"), std::string::npos);
  }
  // A flip is refused, or lands where it changes nothing decoded (the frame's unused flags, a
  // Zstd bit the output does not depend on): the checksum covers the decoded bytes.
  const Feature original = testing::SampleFeatures()[8];
  int refused = 0;
  for (std::size_t at = 0; at < blob.size(); ++at) {
    std::vector<std::uint8_t> flipped = blob;
    flipped[at] ^= 0x40;
    const auto decoded = DecodeStoredFeature(flipped, "f");
    refused += !decoded.ok();
    if (decoded.ok()) {
      EXPECT_EQ(decoded->feature, original) << "flip at " << at;
    }
  }
  EXPECT_GT(refused, static_cast<int>(blob.size() * 9 / 10));
}

// Random messages inside valid blob frames (so the checksum passes): the capnp reader and the
// checks must refuse or decode, never crash.
TEST(FeatureCodec, SurvivesRandomMessagesInValidFrames) {
  std::mt19937 random(20);
  const std::vector<std::uint8_t> blob = EncodeFeature(testing::SampleFeatures()[1]);
  std::vector<std::uint8_t> raw;
  ASSERT_TRUE(DecodeBlob(blob, raw).ok());
  int refused = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::vector<std::uint8_t> bad = raw;
    for (int k = 0; k < 1 + trial % 8; ++k)
      bad[random() % bad.size()] = static_cast<std::uint8_t>(random());
    if (trial % 5 == 0) bad.resize(8 * (1 + random() % (bad.size() / 8)));
    refused += !DecodeStoredFeature(EncodeBlob(bad, 1), "f").ok();
  }
  EXPECT_GT(refused, 0);
}

TEST(FeatureCodec, RefusesListsOverTheLimits) {
  Feature f = testing::SampleFeatures()[0];
  f.sources.assign(kMaxFeatureSources + 1, FeatureSource{1, 2, 3});
  const auto decoded = DecodeFeature(EncodeFeature(f));
  ASSERT_FALSE(decoded.ok());
  EXPECT_EQ(decoded.status().code(), StatusCode::kCorruption);
  EXPECT_NE(decoded.status().message().find("sources holds 65537 entries"), std::string::npos)
      << decoded.status().message();
  Feature named = testing::SampleFeatures()[0];
  named.name.assign(kMaxFeatureText + 1, 'x');
  const auto long_name = DecodeFeature(EncodeFeature(named));
  ASSERT_FALSE(long_name.ok());
  EXPECT_NE(long_name.status().message().find("name holds 4097 bytes"), std::string::npos);
}

TEST(FeatureCodec, RefusesUnknownEnumValues) {
  Feature f = testing::SampleFeatures()[5];
  std::get<FlangeFeature>(f.geometry).kind = static_cast<FlangeKind>(7);
  const auto decoded = DecodeFeature(EncodeFeature(f));
  ASSERT_FALSE(decoded.ok());
  EXPECT_NE(decoded.status().message().find("flange kind has the unknown value 7"),
            std::string::npos)
      << decoded.status().message();
}

// The round bar (schema SectionKind roundBar @4) round-trips; a kind past it is refused.
TEST(FeatureCodec, RoundTripsARoundBarAndRefusesASectionKindPastIt) {
  Feature f = testing::SampleFeatures()[6];
  auto& steel = std::get<SteelFeature>(f.geometry);
  steel = SteelFeature{{0, 6, 0}, {0, 6, 3}, {1, 0, 0}, SectionKind::kRoundBar, 0.036, 0.036};
  const auto decoded = DecodeFeature(EncodeFeature(f));
  ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
  EXPECT_EQ(*decoded, f);
  steel.kind = static_cast<SectionKind>(5);
  const auto refused = DecodeFeature(EncodeFeature(f));
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("steel kind has the unknown value 5"),
            std::string::npos)
      << refused.status().message();
}

TEST(FeatureCodec, RefusesANewerSchemaNamingBothVersions) {
  std::vector<std::uint8_t> raw;
  ASSERT_TRUE(DecodeBlob(EncodeFeature(testing::SampleFeatures()[0]), raw).ok());
  // One segment: the segment table (8 bytes), the root pointer (8), then the root's data
  // section, whose first field is schemaVersion (UInt16).
  ASSERT_EQ(raw[16] | (raw[17] << 8), kFeatureSchemaVersion);
  raw[16] = 9;
  const auto decoded = DecodeFeature(EncodeBlob(raw, 1));
  ASSERT_FALSE(decoded.ok());
  EXPECT_EQ(decoded.status().code(), StatusCode::kUnsupported);
  EXPECT_NE(decoded.status().message().find("schema 9 is newer than this build reads (1)"),
            std::string::npos)
      << decoded.status().message();
}

TEST(FeatureCodec, RefusesARecordWhoseFeatureIsAnother) {
  const Feature f = testing::SampleFeatures()[2];
  const auto decoded = DecodeStoredFeature(EncodeStoredFeature({5, 1, f}), "record");
  ASSERT_FALSE(decoded.ok());
  EXPECT_NE(decoded.status().message().find("record of feature 5 holds feature 3"),
            std::string::npos)
      << decoded.status().message();
}

}  // namespace
}  // namespace asbuilt
