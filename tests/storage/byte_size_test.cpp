#include "storage/byte_size.hpp"

#include <gtest/gtest.h>

namespace asbuilt {
namespace {

TEST(ByteSize, ParsesUnitsAsBinary) {
  EXPECT_EQ(*ParseByteSize("65536"), 65536u);
  EXPECT_EQ(*ParseByteSize("512M"), 512ull << 20);
  EXPECT_EQ(*ParseByteSize("2G"), 2ull << 30);
  EXPECT_EQ(*ParseByteSize("1.5GiB"), 3ull << 29);
  EXPECT_EQ(*ParseByteSize("4kb"), 4096u);
  EXPECT_EQ(*ParseByteSize("1 T"), 1ull << 40);
  EXPECT_EQ(*ParseByteSize("100B"), 100u);
}

TEST(ByteSize, RejectsMalformedSizes) {
  for (const char* text : {"", "G", "-1G", "12Q", "1.2.3M", "5MM", "1e300G"}) {
    const auto parsed = ParseByteSize(text);
    EXPECT_FALSE(parsed.ok()) << text;
    if (!parsed.ok()) {
      EXPECT_EQ(parsed.status().code(), StatusCode::kInvalidArgument) << text;
    }
  }
}

TEST(ByteSize, FormatsReadably) {
  EXPECT_EQ(FormatByteSize(12), "12 B");
  EXPECT_EQ(FormatByteSize(512ull << 20), "512 MiB");
  EXPECT_EQ(FormatByteSize(3ull << 29), "1.50 GiB");
}

}  // namespace
}  // namespace asbuilt
