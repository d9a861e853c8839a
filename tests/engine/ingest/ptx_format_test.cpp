#include "engine/ingest/formats/ptx_format.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <random>

#include "engine/ingest/sources/text_numbers.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

TextSource SourceOf(const testing::TempDir& dir, const std::string& text) {
  const std::string path = dir.Sub("in.ptx");
  std::ofstream(path, std::ios::binary) << text;
  return std::move(TextSource::Open(path).value());
}

constexpr const char* kHeader =
    "3\r\n2\n10 20 30\n1 0 0\n0 1 0\n0 0 1\n0 1 0 0\n-1 0 0 0\n0 0 1 0\n10 20 30 1\n";

TEST(PtxHeader, ReadsDimensionsAndTransposesTheMatrix) {
  testing::TempDir dir;
  TextSource source = SourceOf(dir, kHeader);
  PtxHeader header;
  ASSERT_TRUE(ReadPtxHeader(source, header).ok());
  EXPECT_EQ(header.columns, 3u);
  EXPECT_EQ(header.rows, 2u);
  // Printed rows are the matrix columns: x_world = -y_scanner + 10, y_world = x_scanner + 20.
  const std::array<double, 16> expected = {0, -1, 0, 10, 1, 0, 0, 20, 0, 0, 1, 30, 0, 0, 0, 1};
  EXPECT_EQ(header.pose, expected);
  EXPECT_EQ(header.line, 1u);
  EXPECT_EQ(source.line_number(), 11u);
}

TEST(PtxHeader, ErrorsNameFileAndLine) {
  testing::TempDir dir;
  struct Case {
    std::string text;
    std::string expected;
  };
  const Case cases[] = {
      {"3\n2\n10 20\n", "line 3"},                // position with two numbers
      {"3\n-2\n", "line 2"},                      // negative rows
      {"3.5\n2\n", "line 1"},                     // fractional columns
      {"3\n2\n0 0 0\n1 0 0\n0 1 0\n", "line 6"},  // file ends inside the header
      {"3\n2\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 0 0 0\n0 1 nan 0\n", "line 8"},
      {"100000\n100000\n", "too large"},
  };
  for (const Case& c : cases) {
    TextSource source = SourceOf(dir, c.text);
    PtxHeader header;
    const Status status = ReadPtxHeader(source, header);
    ASSERT_EQ(status.code(), StatusCode::kBadInput) << c.text;
    EXPECT_NE(status.message().find(c.expected), std::string::npos) << status.message();
    EXPECT_NE(status.message().find("in.ptx"), std::string::npos) << status.message();
  }
}

TEST(PtxPoints, AcceptsTheLineVariants) {
  PointBatch points;
  const Status status = ParsePtxPoints(
      "1 2 3 0.25\n0 0 0 0.5\n4 5 6 0.5 10 20 30\n7 8 9\n+1 -2 3e-1 1.5\n-1 -1 -1 0 1 2 3\r\n", 20,
      "f.ptx", points);
  ASSERT_TRUE(status.ok()) << status.ToString();
  ASSERT_EQ(points.size(), 6u);
  EXPECT_EQ(points.valid, (std::vector<std::uint8_t>{1, 0, 1, 1, 1, 1}));
  EXPECT_DOUBLE_EQ(points.xyz[6], 4);
  EXPECT_DOUBLE_EQ(points.xyz[14], 0.3);
  EXPECT_FLOAT_EQ(points.intensity[0], 0.25f);
  EXPECT_FLOAT_EQ(points.intensity[3], 0.5f);  // no intensity given
  EXPECT_FLOAT_EQ(points.intensity[4], 1.5f);  // as written: the ingest clamps and counts it
  EXPECT_EQ(points.rgb[6], 10);
  EXPECT_EQ(points.rgb[9], 0);  // a line without colour: black
  EXPECT_EQ(points.with_colour, 2u);
}

TEST(PtxPoints, RejectsBadLinesWithTheirNumber) {
  const std::pair<std::string, std::string> cases[] = {
      {"1 2 3 0.5\n1 2 three 0.5\n", "line 11: 'three' is not a number"},
      {"1 2 3 0.5\n1 2 3 nan\n", "line 11: non-finite"},
      {"1 2 3 inf\n", "line 10: non-finite"},
      {"1 2\n", "line 10"},
      {"1 2 3 4 5\n", "line 10"},
      {"1 2 3 4 5 6 7 8\n", "line 10"},
      {"1 2 3 0.5 300 0 0\n", "line 10: colour"},
      {"\n", "line 10"},
  };
  for (const auto& [text, expected] : cases) {
    PointBatch points;
    const Status status = ParsePtxPoints(text, 10, "f.ptx", points);
    ASSERT_EQ(status.code(), StatusCode::kBadInput) << text;
    EXPECT_NE(status.message().find("f.ptx: " + expected), std::string::npos) << status.message();
  }
}

// Binary garbage in a PTX (a file cut into, a wrong file renamed) is shown escaped, never as raw
// bytes: printable ASCII as is, every other byte \xNN, cut after 40 bytes.
TEST(PtxPoints, BinaryGarbageIsShownEscaped) {
  std::string garbage = "\x89PNG\x1a";
  garbage += std::string("\x00\x01", 2);
  for (int i = 0; i < 60; ++i)
    garbage += static_cast<char>(0x80 + i);
  PointBatch points;
  const Status status = ParsePtxPoints("1 2 3 0.5\n1 2 " + garbage + " 0.5\n", 10, "f.ptx", points);
  ASSERT_EQ(status.code(), StatusCode::kBadInput);
  const std::string& message = status.message();
  EXPECT_NE(message.find("f.ptx: line 11: '\\x89PNG\\x1a\\x00\\x01\\x80\\x81"), std::string::npos)
      << message;
  EXPECT_NE(message.find("\\x9f\\xa0'... is not a number"), std::string::npos) << message;
  for (char c : message)
    EXPECT_TRUE(c >= 0x20 && c < 0x7f) << "raw byte " << static_cast<int>(c) << " in " << message;
  // The header's lines likewise.
  testing::TempDir dir;
  TextSource source = SourceOf(dir, "3\n2\n0 0 \x7f\xfe\n");
  PtxHeader header;
  const Status bad = ReadPtxHeader(source, header);
  ASSERT_EQ(bad.code(), StatusCode::kBadInput);
  EXPECT_NE(bad.message().find("in.ptx: line 3: '\\x7f\\xfe' is not a number"), std::string::npos)
      << bad.message();
}

TEST(ShownText, EscapesAndTruncates) {
  EXPECT_EQ(ShownText("abc 1.5"), "'abc 1.5'");
  EXPECT_EQ(ShownText(std::string("a\tb\x00\xff", 5)), "'a\\x09b\\x00\\xff'");
  EXPECT_EQ(ShownText(std::string(50, 'x'), 40), "'" + std::string(40, 'x') + "'...");
  EXPECT_EQ(ShownText(""), "''");
}

// Plain decimals take a shortcut past the general parser; every value must still be the
// correctly rounded double (as strtod gives it), at every digit count around the shortcut's
// 15-digit limit, with signs, a leading '+', no integer or no fraction digits, and exponents.
TEST(PtxPoints, DecimalsParseToTheCorrectlyRoundedDouble) {
  std::mt19937_64 rng(5);
  std::vector<std::string> tokens = {"0",
                                     "-0",
                                     "+1.5",
                                     ".5",
                                     "-.25",
                                     "7.",
                                     "1e3",
                                     "-2.5E-3",
                                     "0.1",
                                     "123456789012345",
                                     "1234567890123456",
                                     "0.30000000000000004",
                                     "9007199254740993"};
  for (int i = 0; i < 30000; ++i) {
    const int digits = 1 + static_cast<int>(rng() % 18),
              point = static_cast<int>(rng() % (digits + 1));
    std::string token = rng() % 2 ? "-" : "";
    for (int d = 0; d < digits; ++d) {
      if (d == point && d > 0) token += '.';
      token += static_cast<char>('0' + rng() % 10);
    }
    tokens.push_back(token);
  }
  std::string text;
  for (std::size_t i = 0; i + 4 <= tokens.size(); i += 4)
    text += tokens[i] + " " + tokens[i + 1] + "\t" + tokens[i + 2] + " " + tokens[i + 3] + "\n";
  PointBatch points;
  // Only the coordinates are compared: the random intensities are not meant as such.
  ASSERT_TRUE(ParsePtxPoints(text, 1, "f.ptx", points).ok());
  ASSERT_EQ(points.size(), tokens.size() / 4);
  for (std::size_t line = 0; line < points.size(); ++line)
    for (int k = 0; k < 3; ++k) {
      const std::string& token = tokens[4 * line + static_cast<std::size_t>(k)];
      EXPECT_EQ(points.xyz[3 * line + static_cast<std::size_t>(k)],
                std::strtod(token.c_str(), nullptr))
          << token;
    }
}

}  // namespace
}  // namespace asbuilt
