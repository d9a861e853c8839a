#include "engine/formats/output_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

std::string Contents(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(OutputFile, ACommittedFileHoldsEveryByteWrittenAcrossBlocks) {
  testing::TempDir dir;
  const std::string path = dir.Sub("out.bin");
  auto out = std::move(OutputFile::Open(path).value());
  std::string expected;
  for (int i = 0; i < 300000; ++i) {  // ~2 MB in small writes: several blocks
    const std::string piece = std::to_string(i) + ",";
    ASSERT_TRUE(out->Write(piece).ok());
    expected += piece;
  }
  const std::string large(3u << 20, 'x');  // one write larger than a block
  ASSERT_TRUE(out->Write(large).ok());
  expected += large;
  EXPECT_EQ(out->bytes(), expected.size());
  ASSERT_TRUE(out->Commit().ok());
  out.reset();
  EXPECT_EQ(Contents(path), expected);
}

TEST(OutputFile, AFileThatIsNotCommittedIsRemoved) {
  testing::TempDir dir;
  const std::string path = dir.Sub("partial.ply");
  {
    auto out = std::move(OutputFile::Open(path).value());
    ASSERT_TRUE(out->Write("half a file").ok());
    EXPECT_TRUE(std::filesystem::exists(path));
  }
  EXPECT_FALSE(std::filesystem::exists(path)) << "an incomplete export must not stay behind";
}

TEST(OutputFile, AnUncreatableFileIsAnIoErrorNamingIt) {
  testing::TempDir dir;
  const auto out = OutputFile::Open(dir.Sub("no/such/dir/out.ply"));
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.status().code(), StatusCode::kIoError);
  EXPECT_NE(out.status().message().find("out.ply: cannot create"), std::string::npos);
}

TEST(OutputFile, AFullDiskIsAnIoErrorAtCommit) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full here";
  auto out = std::move(OutputFile::Open("/dev/full").value());
  ASSERT_TRUE(out->Write(std::string(100, 'x')).ok());  // buffered
  const Status committed = out->Commit();
  EXPECT_EQ(committed.code(), StatusCode::kIoError);
  EXPECT_NE(committed.message().find("/dev/full: write failed"), std::string::npos);
}

TEST(OutputFile, PatchRewritesWrittenBytesInARegularFileOnly) {
  testing::TempDir dir;
  const std::string path = dir.Sub("out.bin");
  auto out = std::move(OutputFile::Open(path).value());
  ASSERT_TRUE(out->Write(std::string(10, 'a')).ok());
  ASSERT_TRUE(out->Write(std::string(2u << 20, 'b')).ok());  // past one block: drained
  ASSERT_TRUE(out->Patch(8, "XYZ", 3).ok()) << "across a write boundary";
  ASSERT_TRUE(out->Write(std::string("tail")).ok());
  EXPECT_EQ(out->Patch(out->bytes() - 2, "abc", 3).code(), StatusCode::kInvalidArgument);
  ASSERT_TRUE(out->Commit().ok());
  const std::string bytes = Contents(path);
  EXPECT_EQ(bytes.size(), 10u + (2u << 20) + 4);
  EXPECT_EQ(bytes.substr(6, 6), "aaXYZb");
  EXPECT_EQ(bytes.substr(bytes.size() - 4), "tail") << "later writes still append";

  auto piped = std::move(OutputFile::Open("-").value());
  EXPECT_FALSE(piped->seekable());
  const Status refused = piped->Patch(0, "", 0);
  EXPECT_EQ(refused.code(), StatusCode::kUnsupported);
  EXPECT_NE(refused.message().find("standard output"), std::string::npos);
}

}  // namespace
}  // namespace asbuilt
