#include "engine/run/archive_lock.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

TEST(ArchiveLock, ASecondJobIsRefusedWithTheHolderNamedUntilTheFirstEnds) {
  testing::TempDir dir;
  auto first = ArchiveLock::Acquire(dir.path().string(), "normals");
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  const auto second = ArchiveLock::Acquire(dir.path().string(), "ingest");
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(second.status().message().find("another job is writing"), std::string::npos);
  EXPECT_NE(second.status().message().find("normals, pid "), std::string::npos)
      << second.status().message();
  { ArchiveLock released = std::move(first).value(); }
  EXPECT_TRUE(ArchiveLock::Acquire(dir.path().string(), "ingest").ok());
}

TEST(ArchiveLock, AMovedLockStaysHeldUntilItsLastOwnerEnds) {
  testing::TempDir dir;
  auto taken = ArchiveLock::Acquire(dir.path().string(), "detect");
  ASSERT_TRUE(taken.ok());
  ArchiveLock moved = std::move(taken).value();
  ArchiveLock again = std::move(moved);
  EXPECT_FALSE(ArchiveLock::Acquire(dir.path().string(), "mesh").ok());
}

TEST(ArchiveLock, AMissingArchiveDirectoryIsAnIoErrorNamingTheFile) {
  testing::TempDir dir;
  const auto lock = ArchiveLock::Acquire(dir.Sub("absent"), "ingest");
  ASSERT_FALSE(lock.ok());
  EXPECT_EQ(lock.status().code(), StatusCode::kIoError);
  EXPECT_NE(lock.status().message().find("writer.lock"), std::string::npos);
}

}  // namespace
}  // namespace asbuilt
