#include "storage/shard_catalogue.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "storage/blob_codec.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

ShardCatalogue Sample() {
  ShardCatalogue catalogue;
  catalogue.shards = 3;
  catalogue.partitions = {{"/data/site 1.ptx", 2, 0, 4}, {"b.e57", 0, 4, 2}, {"c.las", 1, 6, 1}};
  return catalogue;
}

TEST(ShardCatalogue, RoundTripsThroughItsFileAndIsReplacedWhole) {
  testing::TempDir dir;
  const std::string archive = dir.path().string();
  EXPECT_FALSE(ReadCatalogue(archive).value().has_value());
  ASSERT_TRUE(WriteCatalogue(archive, Sample()).ok());
  auto read = ReadCatalogue(archive);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ASSERT_TRUE(read->has_value());
  EXPECT_EQ(**read, Sample());
  ShardCatalogue other = Sample();
  other.partitions.pop_back();
  ASSERT_TRUE(WriteCatalogue(archive, other).ok());
  EXPECT_EQ(*ReadCatalogue(archive).value(), other);
  EXPECT_FALSE(std::filesystem::exists(CataloguePath(archive) + ".new"));
  ASSERT_TRUE(RemoveCatalogue(archive).ok());
  EXPECT_FALSE(ReadCatalogue(archive).value().has_value());
  EXPECT_EQ(ShardDirectory(archive, 7), archive + "/shards/7");
}

TEST(ShardCatalogue, ADamagedFileIsCorruptionNamingIt) {
  auto stored = EncodeCatalogue(Sample()).value();
  stored[stored.size() / 2] ^= 0x40;
  const auto decoded = DecodeCatalogue(stored, "a/catalogue");
  ASSERT_FALSE(decoded.ok());
  EXPECT_EQ(decoded.status().code(), StatusCode::kCorruption);
  EXPECT_NE(decoded.status().message().find("a/catalogue"), std::string::npos);
}

// `text` framed as the catalogue frames its body.
std::vector<std::uint8_t> Framed(const std::string& text) {
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(text.data());
  return EncodeBlob({bytes, text.size()}, kTileZstdLevel);
}

TEST(ShardCatalogue, ANewerVersionIsUnsupportedAndBadLinesAreNamed) {
  const auto newer = DecodeCatalogue(Framed("asbuilt-catalogue 2\nshards 1\n"), "c");
  ASSERT_FALSE(newer.ok());
  EXPECT_EQ(newer.status().code(), StatusCode::kUnsupported);
  const auto outside =
      DecodeCatalogue(Framed("asbuilt-catalogue 1\nshards 2\nfile 2 0 1 a\n"), "c");
  ASSERT_FALSE(outside.ok());
  EXPECT_EQ(outside.status().code(), StatusCode::kCorruption);
  EXPECT_NE(outside.status().message().find("line 3"), std::string::npos)
      << outside.status().message();
  const auto garbled = DecodeCatalogue(Framed("asbuilt-catalogue 1\nshards 1\nfile x\n"), "c");
  EXPECT_EQ(garbled.status().code(), StatusCode::kCorruption);
  const auto empty = DecodeCatalogue(Framed("asbuilt-catalogue 1\nshards 0\n"), "c");
  EXPECT_EQ(empty.status().code(), StatusCode::kCorruption);
  ShardCatalogue broken = Sample();
  broken.partitions[0].path = "two\nlines";
  EXPECT_EQ(EncodeCatalogue(broken).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace asbuilt
