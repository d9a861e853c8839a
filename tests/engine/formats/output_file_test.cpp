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

}  // namespace
}  // namespace asbuilt
