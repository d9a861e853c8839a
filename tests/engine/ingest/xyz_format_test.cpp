#include "engine/ingest/formats/xyz_format.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "tests/support/reader_contents.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using Read = testing::ReaderContents;

// Two passes, as the ingest does: the second must read the same points.
Read ReadText(const testing::TempDir& dir, const std::string& text) {
  const std::string path = dir.Sub("in.xyz");
  std::ofstream(path, std::ios::binary) << text;
  return testing::ReadEveryRecord(OpenXyzReader(path, "in.xyz"), 16, 2);
}

TEST(XyzFormat, DelimitersAndHeaderNamesAreDetected) {
  testing::TempDir dir;
  const std::pair<std::string, bool> cases[] = {
      {"1 2 3 0.5 10 20 30\n4 5 6 0.25 40 50 60\n", true},
      {"1\t2\t3\t0.5\t10\t20\t30\r\n\n4\t5\t6\t0.25\t40\t50\t60", true},
      {"1,2,3,0.5,10,20,30\n# comment\n4, 5, 6, 0.25, 40, 50, 60\n", true},
      {"1;2;3;0.5;10;20;30\n4;5;6;0.25;40;50;60\n", true},
      {"X,Y,Z,Intensity,Red,Green,Blue\n1,2,3,0.5,10,20,30\n4,5,6,0.25,40,50,60\n", true},
      {"\"z\" \"extra\" \"y\" \"x\" \"i\" \"b\" \"g\" \"r\"\n3 9 2 1 0.5 30 20 10\n6 9 5 4 0.25 60 "
       "50 "
       "40\n",
       true},
  };
  for (const auto& [text, colour] : cases) {
    const Read read = ReadText(dir, text);
    ASSERT_TRUE(read.status.ok()) << text << ": " << read.status.ToString();
    EXPECT_TRUE(read.header.has_intensity);
    EXPECT_TRUE(read.header.intensity_is_float);
    EXPECT_EQ(read.header.has_colour, colour);
    ASSERT_EQ(read.all.size(), 2u) << text;
    EXPECT_EQ(read.all.xyz, (std::vector<double>{1, 2, 3, 4, 5, 6})) << text;
    EXPECT_EQ(read.all.intensity, (std::vector<float>{0.5f, 0.25f})) << text;
    EXPECT_EQ(read.all.rgb, (std::vector<std::uint8_t>{10, 20, 30, 40, 50, 60})) << text;
  }
  const Read plain = ReadText(dir, "1 2 3\n+4 5e0 .6\n");
  ASSERT_TRUE(plain.status.ok()) << plain.status.ToString();
  EXPECT_FALSE(plain.header.has_intensity);
  EXPECT_EQ(plain.all.xyz, (std::vector<double>{1, 2, 3, 4, 5, 0.6}));
  EXPECT_EQ(plain.all.intensity, (std::vector<float>{0.5f, 0.5f}));
}

TEST(XyzFormat, BadLinesNameFileAndLine) {
  testing::TempDir dir;
  const std::pair<std::string, std::string> cases[] = {
      {"1 2 3\n1 2 x\n", "line 2: 'x' is not a number"},
      {"1 2 3\n1 2 nan\n", "line 2: non-finite"},
      {"1 2 3\n\n1 2 inf\n", "line 3: non-finite"},
      {"1 2 3 0.5\n1 2 3\n", "line 2: has 3 fields, the first line 4"},
      {"1,2,3\n1,,3\n", "line 2: '' is not a number"},
      {"1 2 3 4 5\n", "line 1: an XYZ line has 3, 4, 6 or 7 numbers"},
      {"1 2 3 0.5 300 0 0\n", "line 1: colour component"},
      {"a b c\n1 2 3\n", "line 1: the header line names no x, y and z"},
      {"\n\n# nothing\n", "holds no points"},
      {"1 2 3\n" + std::string(6u << 20, 'z'), "no line end within 1 MiB"},
  };
  for (const auto& [text, expected] : cases) {
    const Read read = ReadText(dir, text);
    ASSERT_EQ(read.status.code(), StatusCode::kBadInput) << expected;
    EXPECT_NE(read.status.message().find("in.xyz: "), std::string::npos) << read.status.message();
    EXPECT_NE(read.status.message().find(expected), std::string::npos) << read.status.message();
  }
}

}  // namespace
}  // namespace asbuilt
