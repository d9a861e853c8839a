#include "engine/ingest/formats/pts_format.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "engine/ingest/formats/format_detect.hpp"
#include "tests/support/reader_contents.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using Read = testing::ReaderContents;

const std::string kRealPts = std::string(ASBUILT_SHARED_DATA_DIR) + "/real/pts/test.pts";

// Two passes in small chunks, as the ingest reads a cloud.
Read ReadText(const testing::TempDir& dir, const std::string& text) {
  const std::string path = dir.Sub("in.pts");
  std::ofstream(path, std::ios::binary) << text;
  return testing::ReadEveryRecord(OpenPtsReader(path, "in.pts"), 16, 2);
}

std::vector<float> RawIntensities(const Read& read) {
  std::vector<float> raw(read.all.attributes.size() / sizeof(float));
  std::memcpy(raw.data(), read.all.attributes.data(), raw.size() * sizeof(float));
  return raw;
}

TEST(PtsFormat, IsDetectedByItsCountLine) {
  EXPECT_EQ(DetectFormat("2\n1 2 3 -5 1 2 3\n4 5 6 7 4 5 6\n", "f").value(), InputFormat::kPts);
  EXPECT_EQ(DetectFormat("3\r\n1 2 3 4\r\n", "f").value(), InputFormat::kPts);
  // PTX (two integer lines) and XYZ stay what they were.
  EXPECT_EQ(DetectFormat("2\n3\n0 0 0\n", "f").value(), InputFormat::kPtx);
  EXPECT_EQ(DetectFormat("1 2 3\n", "f").value(), InputFormat::kXyz);
  EXPECT_EQ(DetectFormat("x y z\n1 2 3\n", "f").value(), InputFormat::kXyz);
}

TEST(PtsFormat, ReadsSeveralBlocksWithIntensityAndColour) {
  testing::TempDir dir;
  const Read read = ReadText(dir,
                             "2\n1 2 3 -2048 10 20 30\n4 5 6 2047 40 50 60\n"
                             "\n1\r\n7 8 9 0 70 80 90\r\n");
  ASSERT_TRUE(read.status.ok()) << read.status.ToString();
  EXPECT_TRUE(read.header.has_intensity);
  EXPECT_FALSE(read.header.intensity_is_float);
  EXPECT_TRUE(read.header.has_colour);
  EXPECT_TRUE(read.notes.empty()) << read.notes.front();
  ASSERT_EQ(read.all.size(), 3u);
  EXPECT_EQ(read.all.xyz, (std::vector<double>{1, 2, 3, 4, 5, 6, 7, 8, 9}));
  EXPECT_EQ(read.all.rgb, (std::vector<std::uint8_t>{10, 20, 30, 40, 50, 60, 70, 80, 90}));
  // -2048..2047 onto 0..1; the value as written kept as the attribute.
  EXPECT_FLOAT_EQ(read.all.intensity[0], 0.0f);
  EXPECT_FLOAT_EQ(read.all.intensity[1], 1.0f);
  EXPECT_FLOAT_EQ(read.all.intensity[2], 2048.0f / 4095.0f);
  ASSERT_NE(read.header.attributes.Find("pts_intensity"), nullptr);
  EXPECT_EQ(read.header.attributes.record_bytes(), sizeof(float));
  EXPECT_EQ(RawIntensities(read), (std::vector<float>{-2048, 2047, 0}));
}

TEST(PtsFormat, ReadsWithoutColourOrIntensity) {
  testing::TempDir dir;
  const Read plain = ReadText(dir, "2\n1 2 3 100\n4 5 6 -100\n");
  ASSERT_TRUE(plain.status.ok()) << plain.status.ToString();
  EXPECT_FALSE(plain.header.has_colour);
  EXPECT_TRUE(plain.all.rgb.empty());
  EXPECT_EQ(RawIntensities(plain), (std::vector<float>{100, -100}));
  const Read bare = ReadText(dir, "1\n1 2 3\n");
  ASSERT_TRUE(bare.status.ok()) << bare.status.ToString();
  EXPECT_FALSE(bare.header.has_intensity);
  EXPECT_TRUE(bare.header.attributes.empty());
  EXPECT_EQ(bare.all.intensity, (std::vector<float>{0.5f}));
}

TEST(PtsFormat, CountThatDisagreesIsSaidNotFatal) {
  testing::TempDir dir;
  // Block 1 says 3 and has 2; block 2 says 1 and has 2.
  const Read read = ReadText(dir, "3\n1 2 3 0\n4 5 6 0\n1\n7 8 9 0\n1 1 1 0\n");
  ASSERT_TRUE(read.status.ok()) << read.status.ToString();
  EXPECT_EQ(read.all.size(), 4u);
  ASSERT_EQ(read.notes.size(), 2u);
  EXPECT_NE(read.notes[0].find("in.pts: line 1: the PTS count line declares 3 points, 2 follow"),
            std::string::npos)
      << read.notes[0];
  EXPECT_NE(read.notes[1].find("line 4: the PTS count line declares 1 points, 2 follow"),
            std::string::npos)
      << read.notes[1];
}

TEST(PtsFormat, BadLinesNameFileLineAndWhat) {
  testing::TempDir dir;
  const std::pair<std::string, std::string> cases[] = {
      {"2\n1 2 3 0\n1 2 x 0\n", "in.pts: line 3: 'x' is not a number"},
      {"2\n1 2 3 0\n1 2 3\n", "in.pts: line 3: has 3 fields, the first point line 4"},
      {"1\n1 2 3 0 300 0 0\n", "in.pts: line 2: colour component '300' is not an integer"},
      {"1\n1 2 nan 0\n", "in.pts: line 2: non-finite"},
      {"1\n1 2 3 4 5\n", "in.pts: line 2: a PTS point line has x y z intensity"},
      {"x\n1 2 3 4\n", "in.pts: line 1: a PTS file starts with a line of its point count"},
      {"1\n1 2 \x01\xff 0\n", "in.pts: line 2: '\\x01\\xff' is not a number"},
      {"\n", "holds no points"},
  };
  for (const auto& [text, expected] : cases) {
    const Read read = ReadText(dir, text);
    ASSERT_EQ(read.status.code(), StatusCode::kBadInput) << expected;
    EXPECT_NE(read.status.message().find(expected), std::string::npos) << read.status.message();
  }
}

TEST(PtsFormat, ReadsTheRealFile) {
  if (!std::filesystem::exists(kRealPts)) GTEST_SKIP() << kRealPts << " absent";
  const Read read = testing::ReadEveryRecord(OpenPtsReader(kRealPts, "test.pts"), 64, 2);
  ASSERT_TRUE(read.status.ok()) << read.status.ToString();
  EXPECT_TRUE(read.header.has_intensity);
  EXPECT_TRUE(read.header.has_colour);
  EXPECT_TRUE(read.notes.empty()) << read.notes.front();
  ASSERT_EQ(read.all.size(), 19u);  // its count line
  // Its first line: 3.980972 -2.006119 -0.010086 -1035 97 59 38.
  EXPECT_DOUBLE_EQ(read.all.xyz[0], 3.980972);
  EXPECT_DOUBLE_EQ(read.all.xyz[2], -0.010086);
  EXPECT_EQ(RawIntensities(read).front(), -1035.0f);
  EXPECT_FLOAT_EQ(read.all.intensity[0], (2048.0f - 1035.0f) / 4095.0f);
  EXPECT_EQ(read.all.rgb[0], 97);
  EXPECT_EQ(read.all.rgb[2], 38);
}

}  // namespace
}  // namespace asbuilt
