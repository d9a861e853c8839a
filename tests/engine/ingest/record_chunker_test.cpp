// RecordChunker: the record body of a PLY, PCD, LAS or XYZ file handed out in chunks of whole
// records with their indices and positions, and a body shorter than declared named by line or byte.
#include "engine/ingest/formats/record_chunker.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

RecordChunker::Body TextBody(std::uint64_t count) {
  RecordChunker::Body body;
  body.name = "in.txt";
  body.offset = 7;  // "header\n"
  body.lines = 1;
  body.count = count;
  body.noun = "points";
  body.declared_by = "POINTS";
  return body;
}

std::string WriteFile(const testing::TempDir& dir, const std::string& text) {
  const std::string path = dir.Sub("in.txt");
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(RecordChunker, TextBodyComesInWholeLinesUpToTheDeclaredCount) {
  testing::TempDir dir;
  const std::string path = WriteFile(dir, "header\n1 2 3\n4 5 6\n7 8 9\n10 11 12\ntrailer\n");
  auto chunker = RecordChunker::OpenText(path, TextBody(4));
  ASSERT_TRUE(chunker.ok()) << chunker.status().ToString();
  RawChunk chunk;
  std::string all;
  std::uint64_t index = 0, line = 2;
  while (true) {
    auto more = chunker->Next(chunk, 8);  // about a line at a time
    ASSERT_TRUE(more.ok()) << more.status().ToString();
    if (!*more) break;
    EXPECT_EQ(chunk.first_index, index);
    EXPECT_EQ(chunk.first_line, line);
    EXPECT_EQ(chunk.end_line, line + chunk.count - 1);
    EXPECT_EQ(chunk.first_offset, 7 + all.size());
    all += chunk.bytes;
    EXPECT_EQ(chunk.end_offset, 7 + all.size());
    index += chunk.count;
    line += chunk.count;
  }
  EXPECT_EQ(all, "1 2 3\n4 5 6\n7 8 9\n10 11 12\n");  // not the trailer: four were declared
  EXPECT_EQ(chunker->left(), 0u);
  // The reader checks what follows the records through the source itself.
  EXPECT_EQ(chunker->text()->line_number(), 6u);

  ASSERT_TRUE(chunker->Rewind().ok());
  auto again = chunker->Next(chunk, 1 << 20);
  ASSERT_TRUE(again.ok() && *again);
  EXPECT_EQ(chunk.bytes, "1 2 3\n4 5 6\n7 8 9\n10 11 12\n");
  EXPECT_EQ(chunk.first_line, 2u);
}

TEST(RecordChunker, TextBodyShorterThanDeclaredNamesTheLineAndTheCounts) {
  testing::TempDir dir;
  const std::string path = WriteFile(dir, "header\n1 2 3\n4 5 6\n");
  auto chunker = RecordChunker::OpenText(path, TextBody(5));
  ASSERT_TRUE(chunker.ok());
  RawChunk chunk;
  ASSERT_TRUE(chunker->Next(chunk, 1 << 20).ok());
  auto short_body = chunker->Next(chunk, 1 << 20);
  ASSERT_FALSE(short_body.ok());
  EXPECT_EQ(short_body.status().code(), StatusCode::kBadInput);
  EXPECT_EQ(short_body.status().message(),
            "in.txt: line 4: file ends after 2 of the 5 points that POINTS declares");
}

TEST(RecordChunker, TextBodyToTheEndHasNoCount) {
  testing::TempDir dir;
  const std::string path = WriteFile(dir, "header\n1 2 3\n\n4 5 6");
  auto chunker = RecordChunker::OpenText(path, TextBody(RecordChunker::kToEnd));
  ASSERT_TRUE(chunker.ok());
  RawChunk chunk;
  std::string all;
  std::uint64_t lines = 0;
  while (true) {
    auto more = chunker->Next(chunk, 1);
    ASSERT_TRUE(more.ok());
    if (!*more) break;
    all += chunk.bytes;
    lines += chunk.count;
  }
  EXPECT_EQ(all, "1 2 3\n\n4 5 6");
  EXPECT_EQ(lines, 3u);  // blank lines are records of the text; the reader passes over them
}

TEST(RecordChunker, BinaryBodyComesInWholeRecordsAndAShortOneNamesTheByte) {
  testing::TempDir dir;
  std::string bytes = "HDR";
  for (int i = 0; i < 10; ++i)
    bytes += std::string(4, static_cast<char>('a' + i));
  bytes.resize(bytes.size() - 2);  // the last record cut short
  const std::string path = WriteFile(dir, bytes);
  RecordChunker::Body body;
  body.name = "in.bin";
  body.offset = 3;
  body.count = 10;
  body.record_bytes = 4;
  body.what = "the point records";
  auto chunker = RecordChunker::OpenBinary(path, body);
  ASSERT_TRUE(chunker.ok());
  EXPECT_EQ(chunker->data_bytes(), bytes.size() - 3);
  RawChunk chunk;
  auto first = chunker->Next(chunk, 13);  // three records fit
  ASSERT_TRUE(first.ok() && *first);
  EXPECT_EQ(chunk.count, 3u);
  EXPECT_EQ(chunk.bytes, "aaaabbbbcccc");
  EXPECT_EQ(chunk.first_offset, 3u);
  EXPECT_EQ(chunk.end_offset, 15u);
  auto tiny = chunker->Next(chunk, 1);  // at least one record
  ASSERT_TRUE(tiny.ok() && *tiny);
  EXPECT_EQ(chunk.first_index, 3u);
  EXPECT_EQ(chunk.bytes, "dddd");
  auto rest = chunker->Next(chunk, 1 << 20);
  ASSERT_FALSE(rest.ok());
  EXPECT_EQ(rest.status().code(), StatusCode::kBadInput);
  EXPECT_NE(rest.status().message().find("in.bin: byte 19: file ends inside the point records"),
            std::string::npos)
      << rest.status().message();
}

}  // namespace
}  // namespace asbuilt
