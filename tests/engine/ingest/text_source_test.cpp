// TextSource: lines handed out whole, in order, within the line and byte limits, with exact
// offsets and line numbers, across the 4 MiB read blocks.
#include "engine/ingest/sources/text_source.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <random>

#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

TEST(TextSource, TakeLinesHandsOutWholeLinesWithinTheLineAndByteLimits) {
  testing::TempDir dir;
  // About 6 MB of lines of 0..120 characters (some CRLF, some empty), the last without a newline.
  std::mt19937 rng(9);
  std::string text;
  std::size_t longest = 0;
  while (text.size() < (6u << 20)) {
    const std::size_t length = rng() % 121;
    longest = std::max(longest, length + 2);
    for (std::size_t i = 0; i < length; ++i)
      text += static_cast<char>('0' + rng() % 10);
    text += rng() % 7 == 0 ? "\r\n" : "\n";
  }
  text += "last line";
  const std::string path = dir.Sub("lines.txt");
  std::ofstream(path, std::ios::binary) << text;
  const auto total_lines =
      static_cast<std::uint64_t>(std::count(text.begin(), text.end(), '\n')) + 1;

  TextSource source = std::move(TextSource::Open(path).value());
  std::string taken, out;
  std::uint64_t lines = 0;
  while (true) {
    // Limits from one line up to far more than a block.
    const std::uint64_t max_lines = 1 + rng() % (rng() % 2 ? 40 : 400000);
    const std::size_t max_bytes = 1 + rng() % (rng() % 2 ? 500 : (8u << 20));
    const std::uint64_t line_before = source.line_number();
    auto got = source.TakeLines(max_lines, max_bytes, out);
    ASSERT_TRUE(got.ok()) << got.status().ToString();
    if (*got == 0) break;
    ASSERT_LE(*got, max_lines);
    // Whole lines only: each ends at a newline, except the file's last.
    const auto newlines = static_cast<std::uint64_t>(std::count(out.begin(), out.end(), '\n'));
    const bool at_end = taken.size() + out.size() == text.size();
    EXPECT_EQ(newlines + (at_end && out.back() != '\n' ? 1 : 0), *got);
    if (!at_end) {
      EXPECT_EQ(out.back(), '\n');
    }
    // The byte limit is passed by at most the line that crosses it (and one line always comes).
    EXPECT_LT(out.size(), std::max<std::size_t>(max_bytes, 1) + longest);
    EXPECT_EQ(source.line_number(), line_before + *got);
    taken += out;
    lines += *got;
    EXPECT_EQ(source.offset(), taken.size());
  }
  EXPECT_EQ(taken, text);
  EXPECT_EQ(lines, total_lines);
}

}  // namespace
}  // namespace asbuilt
