#include "engine/ingest/formats/pcd_format.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "engine/ingest/pipeline/reader_pass.hpp"
#include "engine/ingest/sources/lzf.hpp"
#include "tests/support/reader_contents.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

const std::string kRealPcd = std::string(ASBUILT_SHARED_DATA_DIR) + "/real/pcd";

struct P {
  float x, y, z, intensity;
  std::uint8_t r, g, b;
};

std::vector<P> Points(int n, bool with_nan) {
  std::vector<P> points;
  for (int i = 0; i < n; ++i) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const bool invalid = with_nan && i % 5 == 3;
    points.push_back({invalid ? nan : 0.5f * static_cast<float>(i), invalid ? nan : 1.0f,
                      invalid ? nan : -0.25f * static_cast<float>(i % 4),
                      static_cast<float>(i) / static_cast<float>(n), static_cast<std::uint8_t>(i),
                      static_cast<std::uint8_t>(2 * i), static_cast<std::uint8_t>(3 * i)});
  }
  return points;
}

// LZF as literal runs only (valid LZF that every decoder must read).
std::string LzfLiterals(const std::string& raw) {
  std::string out;
  for (std::size_t i = 0; i < raw.size(); i += 32) {
    const std::size_t n = std::min<std::size_t>(32, raw.size() - i);
    out.push_back(static_cast<char>(n - 1));
    out.append(raw, i, n);
  }
  return out;
}

std::string PcdText(const std::vector<P>& points, std::uint32_t width, const std::string& data,
                    const std::string& viewpoint = "0 0 0 1 0 0 0") {
  const auto height = static_cast<std::uint32_t>(points.size() / width);
  std::string text =
      "# .PCD v0.7 - test\nVERSION 0.7\nFIELDS x y z intensity rgb normal_x\nSIZE 4 4 4 4 4 4\n"
      "TYPE F F F F F F\nCOUNT 1 1 1 1 1 1\nWIDTH " +
      std::to_string(width) + "\nHEIGHT " + std::to_string(height) + "\nVIEWPOINT " + viewpoint +
      "\nPOINTS " + std::to_string(points.size()) + "\nDATA " + data + "\n";
  auto rgb = [](const P& p) {
    return std::bit_cast<float>((std::uint32_t{p.r} << 16) | (std::uint32_t{p.g} << 8) | p.b);
  };
  if (data == "ascii") {
    char line[256];
    for (const P& p : points) {
      std::snprintf(line, sizeof line, "%.9g %.9g %.9g %.9g %.9g 0\n", p.x, p.y, p.z, p.intensity,
                    rgb(p));
      text += line;
    }
    return text;
  }
  std::string raw;
  auto put = [&](float v) { raw.append(reinterpret_cast<const char*>(&v), 4); };
  if (data == "binary") {
    for (const P& p : points) {
      put(p.x);
      put(p.y);
      put(p.z);
      put(p.intensity);
      put(rgb(p));
      put(0);
    }
    return text + raw;
  }
  for (int field = 0; field < 6; ++field)
    for (const P& p : points)
      put(field == 0   ? p.x
          : field == 1 ? p.y
          : field == 2 ? p.z
          : field == 3 ? p.intensity
          : field == 4 ? rgb(p)
                       : 0.0f);
  const std::string packed = LzfLiterals(raw);
  const auto sizes = std::array<std::uint32_t, 2>{static_cast<std::uint32_t>(packed.size()),
                                                  static_cast<std::uint32_t>(raw.size())};
  text.append(reinterpret_cast<const char*>(sizes.data()), 8);
  return text + packed;
}

using Read = testing::ReaderContents;

Read ReadAll(const std::string& path, std::uint64_t memory = 64u << 20) {
  return testing::ReadEveryRecord(OpenPcdReader(path, "in.pcd", memory), 100);
}

std::string Write(const testing::TempDir& dir, const std::string& text) {
  const std::string path = dir.Sub("in.pcd");
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(Lzf, DecodesLiteralsAndOverlappingBackReferencesAndRejectsBadStreams) {
  // "abc" then a reference of length 9 at distance 3: "abcabcabcabc".
  const std::uint8_t stream[] = {2, 'a', 'b', 'c', 0xE0, 0, 2};
  std::vector<std::uint8_t> out(12);
  EXPECT_EQ(LzfDecompress(stream, out), "");
  EXPECT_EQ(std::string(out.begin(), out.end()), "abcabcabcabc");
  std::vector<std::uint8_t> small(11), large(13);
  EXPECT_NE(LzfDecompress(stream, small).find("past the declared uncompressed size"),
            std::string::npos);
  EXPECT_NE(LzfDecompress(stream, large).find("ends after 12 of the 13"), std::string::npos);
  const std::uint8_t before_start[] = {0, 'a', 0x20, 5};
  std::vector<std::uint8_t> four(4);
  EXPECT_NE(LzfDecompress(before_start, four).find("byte 2 of the LZF data: back reference before"),
            std::string::npos);
  const std::uint8_t cut_literal[] = {5, 'a'};
  EXPECT_NE(LzfDecompress(cut_literal, four).find("past the end of the input"), std::string::npos);
  const std::uint8_t cut_reference[] = {0, 'a', 0xE0};
  EXPECT_NE(LzfDecompress(cut_reference, four).find("cut off"), std::string::npos);
}

TEST(PcdFormat, AsciiBinaryAndCompressedReadTheSameOrganizedCloud) {
  testing::TempDir dir;
  const auto points = Points(24, true);  // 6 x 4, some NaN points
  for (const std::string data : {"ascii", "binary", "binary_compressed"}) {
    const Read read = ReadAll(Write(dir, PcdText(points, 6, data, "1 2 3 1 0 0 0")));
    ASSERT_TRUE(read.status.ok()) << data << ": " << read.status.ToString();
    EXPECT_TRUE(read.header.lattice == Lattice::kRowMajor);
    EXPECT_EQ(read.header.width, 6u);
    EXPECT_EQ(read.header.height, 4u);
    EXPECT_TRUE(read.header.has_colour);
    EXPECT_TRUE(read.header.intensity_is_float);
    ASSERT_TRUE(read.header.viewpoint.has_value());
    EXPECT_EQ((*read.header.viewpoint)[3], 1.0);
    EXPECT_EQ((*read.header.viewpoint)[7], 2.0);
    EXPECT_EQ((*read.header.viewpoint)[11], 3.0);
    ASSERT_EQ(read.all.size(), points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      const bool valid = !std::isnan(points[i].x);
      EXPECT_EQ(read.all.valid[i], valid ? 1 : 0) << data << " " << i;
      if (!valid) continue;
      EXPECT_FLOAT_EQ(read.all.xyz[3 * i], points[i].x) << data << " " << i;
      EXPECT_FLOAT_EQ(read.all.xyz[3 * i + 2], points[i].z);
      EXPECT_FLOAT_EQ(read.all.intensity[i], points[i].intensity);
      EXPECT_EQ(read.all.rgb[3 * i], points[i].r);
      EXPECT_EQ(read.all.rgb[3 * i + 1], points[i].g);
      EXPECT_EQ(read.all.rgb[3 * i + 2], points[i].b);
    }
  }
}

TEST(PcdFormat, ViewpointRotationBecomesThePose) {
  testing::TempDir dir;
  // 90° about z: qw = qz = sqrt(1/2).
  const Read read =
      ReadAll(Write(dir, PcdText(Points(4, false), 4, "ascii", "5 0 0 0.70710678 0 0 0.70710678")));
  ASSERT_TRUE(read.status.ok()) << read.status.ToString();
  const auto& m = *read.header.viewpoint;
  EXPECT_NEAR(m[0], 0, 1e-7);
  EXPECT_NEAR(m[1], -1, 1e-7);
  EXPECT_NEAR(m[4], 1, 1e-7);
  EXPECT_NEAR(m[3], 5, 1e-12);
  EXPECT_FALSE(read.header.lattice == Lattice::kRowMajor);
}

TEST(PcdFormat, BadInputNamesFileAndPosition) {
  testing::TempDir dir;
  const auto points = Points(10, false);
  const std::string binary = PcdText(points, 10, "binary");
  const std::string compressed = PcdText(points, 10, "binary_compressed");
  const std::size_t sizes_at = compressed.find("DATA binary_compressed\n") + 23;
  std::string lying_compressed = compressed, lying_uncompressed = compressed,
              bad_reference = compressed;
  const std::uint32_t huge = 1u << 30;
  std::memcpy(lying_compressed.data() + sizes_at, &huge, 4);
  std::memcpy(lying_uncompressed.data() + sizes_at + 4, &huge, 4);
  bad_reference[sizes_at + 8] = static_cast<char>(0xE0);  // a reference before any output
  const std::string ascii = PcdText(points, 10, "ascii");
  const std::size_t data_at = ascii.find("DATA ascii\n") + 11;
  std::string inf_binary = binary;
  const float inf = std::numeric_limits<float>::infinity();
  std::memcpy(inf_binary.data() + binary.find("DATA binary\n") + 12 + 24 * 2, &inf, 4);
  const std::pair<std::string, std::string> cases[] = {
      {binary.substr(0, binary.size() - 5), "bytes of binary data, the file has only"},
      {binary + "zz", "the file has " + std::to_string(240 + 2)},
      {inf_binary, "infinite coordinate"},
      {lying_compressed, "compressed size 1073741824 exceeds"},
      {lying_uncompressed, "uncompressed size 1073741824 is not POINTS 10 x 24"},
      {bad_reference, "back reference before the start"},
      {ascii.substr(0, data_at) + "1 2 x 4 5 6\n" + ascii.substr(data_at),
       "line 12: 'x' is not a number"},
      {ascii.substr(0, data_at) + "1 2 3\n" + ascii.substr(data_at),
       "line 12: a point line has 6 values, this one 3"},
      {ascii.substr(0, ascii.rfind('\n', ascii.size() - 30) + 1),
       "of the 10 points that POINTS declares"},
      {ascii + "1 2 3 4 5 6\n", "more points than POINTS 10"},
      {"# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4\n", "line 4: SIZE has 2 entries"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F Q\n", "line 4: TYPE 'Q'"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 3\nHEIGHT 2\nPOINTS 5\nDATA "
       "ascii\n",
       "POINTS 5 is not WIDTH x HEIGHT"},
      {"VERSION 0.7\nFIELDS a b c\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n",
       "lack x, y or z"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\n", "no DATA line"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nDATA zip\n", "DATA 'zip'"},
  };
  for (const auto& [text, expected] : cases) {
    const Read read = ReadAll(Write(dir, text));
    ASSERT_EQ(read.status.code(), StatusCode::kBadInput)
        << expected << ": " << read.status.ToString();
    EXPECT_NE(read.status.message().find("in.pcd: "), std::string::npos) << read.status.message();
    EXPECT_NE(read.status.message().find(expected), std::string::npos) << read.status.message();
  }
  // Decompressing needs memory: beyond the budget it is a usage error, not bad input.
  const Read tight = ReadAll(Write(dir, compressed), 100);
  EXPECT_EQ(tight.status.code(), StatusCode::kInvalidArgument) << tight.status.ToString();
}

TEST(PcdFormat, RealFilesDecodeToTheirDeclaredCounts) {
  if (!std::filesystem::exists(kRealPcd)) GTEST_SKIP() << kRealPcd << " is absent";
  const Read room = ReadAll(kRealPcd + "/room_scan1.pcd");
  ASSERT_TRUE(room.status.ok()) << room.status.ToString();
  EXPECT_EQ(room.all.size(), 112586u);
  EXPECT_FALSE(room.header.lattice == Lattice::kRowMajor);
  const Read mug = ReadAll(kRealPcd + "/table_scene_mug_stereo_textured.pcd");
  ASSERT_TRUE(mug.status.ok()) << mug.status.ToString();
  EXPECT_TRUE(mug.header.lattice == Lattice::kRowMajor);
  EXPECT_EQ(mug.header.width, 640u);
  EXPECT_EQ(mug.header.height, 480u);
  EXPECT_TRUE(mug.header.has_colour);
  ASSERT_EQ(mug.all.size(), 640u * 480u);
  const auto valid = std::count(mug.all.valid.begin(), mug.all.valid.end(), 1);
  EXPECT_GT(valid, 100000);  // NaN points are no-return cells, not errors
  EXPECT_LT(valid, 640 * 480);
}

}  // namespace
}  // namespace asbuilt
