// A full disk or a file size limit during a commit: a clear kIoError naming the archive and the
// cause, no crash, and after reopening every earlier commit intact and a clean verify.
#include <gtest/gtest.h>
#include <sched.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "engine/archive/archive_verify.hpp"
#include "storage/archive_meta.hpp"
#include "storage/tile_store.hpp"
#include "storage/tile_writer.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/numbered_batches.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::BatchLayout;
using testing::ChildProcess;
using testing::Pipe;
using testing::TempDir;

// 256 ring rows, so the batches of one test never overwrite each other and the file must grow.
constexpr BatchLayout kLayout{.ring_rows = 256, .tiles_per_batch = 4, .tile_size = 32};
constexpr std::uint64_t kFirstBatches = 10;

Status CreateArchiveWithBatches(const std::string& path) {
  ASBUILT_ASSIGN_OR_RETURN(auto store,
                           OpenArchive(path, {.create = true, .initial_map_bytes = 1u << 20}));
  WriteBatch scan;
  PutScan(scan, testing::BatchScan(kLayout));
  ASBUILT_RETURN_IF_ERROR(store->Apply(scan).status());
  for (std::uint64_t b = 0; b < kFirstBatches; ++b)
    ASBUILT_RETURN_IF_ERROR(store->Apply(testing::MakeBatch(kLayout, b)).status());
  return Status::Ok();
}

// Submits batches from `first` on through a TileWriter until a commit fails (at most 4096);
// `committed` ends as one past the last batch whose commit was confirmed. Returns the failure.
Status FillUntilError(TileStore& store, std::uint64_t first, std::uint64_t& committed) {
  committed = first;
  TileWriter writer(store, {.queue_bytes = 256u << 10,
                            .max_txn_bytes = 64u << 10,
                            .max_txn_delay = std::chrono::milliseconds(1)});
  for (std::uint64_t b = first; b < first + 4096; ++b) {
    ASBUILT_RETURN_IF_ERROR(
        writer.Submit(testing::MakeBatch(kLayout, b), [&committed, b] { committed = b + 1; }));
    if (b % 16 == 15) ASBUILT_RETURN_IF_ERROR(writer.Flush());
  }
  ASBUILT_RETURN_IF_ERROR(writer.Flush());
  return Status::Internal("4096 batches fitted: the limit never hit");
}

// What the parent checks after the failing writer is gone: the archive reopens, holds batches
// 0..n-1 whole with n >= `confirmed`, verifies clean, and takes a new commit.
void ExpectIntactAfterReopen(const std::string& path, std::uint64_t confirmed,
                             bool can_write_more) {
  auto store = OpenArchive(path, {});
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  std::uint64_t committed = 0;
  {
    auto snapshot = (*store)->Snapshot();
    ASSERT_TRUE(snapshot.ok()) << snapshot.status().ToString();
    const testing::BatchCheck check = testing::CheckBatches(*snapshot, kLayout);
    ASSERT_TRUE(check.ok()) << check.Describe();
    EXPECT_GE(check.committed, confirmed) << "a confirmed commit is missing";
    EXPECT_GT(check.committed, kFirstBatches);
    committed = check.committed;
  }
  const auto report = VerifyArchive(**store);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  EXPECT_TRUE(report->ok()) << report->tile_problems.size() << " bad tiles, "
                            << report->meta_problems.size() << " meta problems";
  EXPECT_EQ(report->tiles_checked, committed * kLayout.tiles_per_batch);
  if (!can_write_more) return;
  ASSERT_TRUE((*store)->Apply(testing::MakeBatch(kLayout, committed)).ok());
  auto snapshot = (*store)->Snapshot();
  ASSERT_TRUE(snapshot.ok());
  const testing::BatchCheck check = testing::CheckBatches(*snapshot, kLayout);
  EXPECT_TRUE(check.ok()) << check.Describe();
  EXPECT_EQ(check.committed, committed + 1);
}

struct FillReport {
  std::uint64_t confirmed = 0;  // batches confirmed committed
  int code = -1;                // StatusCode of the failure
  bool readable_after = false;  // the failing process could still read a consistent archive
  char message[512] = {};
};

FillReport FillAndReport(TileStore& store) {
  FillReport report;
  const Status failure = FillUntilError(store, kFirstBatches, report.confirmed);
  report.code = static_cast<int>(failure.code());
  std::snprintf(report.message, sizeof report.message, "%s", failure.message().c_str());
  if (auto snapshot = store.Snapshot(); snapshot.ok())
    report.readable_after = testing::CheckBatches(*snapshot, kLayout).ok();
  return report;
}

void ExpectClearIoError(const FillReport& report, const std::string& path,
                        const std::string& cause) {
  std::printf("[ full     ] %llu batches confirmed, then: %s\n",
              static_cast<unsigned long long>(report.confirmed), report.message);
  EXPECT_EQ(report.code, static_cast<int>(StatusCode::kIoError)) << report.message;
  EXPECT_NE(std::string(report.message).find(path), std::string::npos)
      << "the error should name the archive: " << report.message;
  EXPECT_NE(std::string(report.message).find(cause), std::string::npos)
      << "the error should say '" << cause << "': " << report.message;
  EXPECT_TRUE(report.readable_after) << "the failing process could not read the archive after";
  EXPECT_GE(report.confirmed, kFirstBatches);
}

TEST(DiskFull, CommitPastTheFileSizeLimitIsAnIoErrorAndKeepsEarlierCommits) {
  TempDir dir;
  const std::string path = dir.Sub("a");
  ASSERT_TRUE(CreateArchiveWithBatches(path).ok());
  const std::uint64_t limit = std::filesystem::file_size(path + "/data.mdb") + (300u << 10);
  ASSERT_EQ(testing::ThreadCount(), 1) << "fork() needs a single-threaded test process";
  Pipe result;
  ChildProcess child([&] {
    result.CloseRead();
    // As the CLI does: without this, the write past the limit would kill the process.
    signal(SIGXFSZ, SIG_IGN);
    const rlimit fsize{limit, limit};
    if (setrlimit(RLIMIT_FSIZE, &fsize) != 0) return 3;
    auto store = OpenArchive(path, {});
    if (!store.ok()) return 4;
    const FillReport report = FillAndReport(**store);
    result.Write(&report, sizeof report);
    return 0;
  });
  result.CloseWrite();
  FillReport report;
  ASSERT_TRUE(result.ReadExactly(&report, sizeof report)) << "the writer child sent no report";
  ASSERT_EQ(child.Wait(), 0) << "the writer child crashed or failed to start";
  ExpectClearIoError(report, path, "file size limit");
  EXPECT_LE(std::filesystem::file_size(path + "/data.mdb"), limit);
  ExpectIntactAfterReopen(path, report.confirmed, /*can_write_more=*/true);
}

TEST(DiskFull, CommitOnAFullFilesystemIsAnIoErrorAndKeepsEarlierCommits) {
  // A 2 MiB tmpfs, mounted in a private mount namespace of a child (it vanishes with the child),
  // which also reopens and checks the archive; the parent asserts on what the child reports.
  TempDir dir;
  const std::string mount_point = dir.Sub("fs"), path = mount_point + "/a";
  std::filesystem::create_directory(mount_point);
  ASSERT_EQ(testing::ThreadCount(), 1) << "fork() needs a single-threaded test process";
  struct ChildReport {
    char skip[256] = {};
    FillReport fill;
    bool full = false;  // the filesystem really had no space left at the failure
    // After closing the store and reopening it (the mount lives only in the child):
    std::uint64_t committed = 0;  // batches 0..committed-1 whole, or 0 with `problem` set
    std::uint64_t bad_tiles = 1;  // VerifyArchive's count
    char problem[512] = {};
  };
  Pipe result;
  ChildProcess child([&] {
    result.CloseRead();
    ChildReport report;
    if (unshare(CLONE_NEWNS) != 0 ||
        mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0 ||
        mount("tmpfs", mount_point.c_str(), "tmpfs", 0, "size=2m") != 0) {
      std::snprintf(report.skip, sizeof report.skip, "%s", std::strerror(errno));
      result.Write(&report, sizeof report);
      return 0;
    }
    if (!CreateArchiveWithBatches(path).ok()) return 4;
    {
      auto store = OpenArchive(path, {});
      if (!store.ok()) return 5;
      report.fill = FillAndReport(**store);
    }
    report.full = std::filesystem::space(mount_point).available < (64u << 10);
    auto store = OpenArchive(path, {});
    if (!store.ok()) {
      std::snprintf(report.problem, sizeof report.problem, "%s", store.status().ToString().c_str());
    } else if (auto snapshot = (*store)->Snapshot(); snapshot.ok()) {
      const testing::BatchCheck check = testing::CheckBatches(*snapshot, kLayout);
      std::snprintf(report.problem, sizeof report.problem, "%s", check.Describe().c_str());
      report.committed = check.committed;
      if (auto verified = VerifyArchive(**store); verified.ok())
        report.bad_tiles = verified->tile_problems.size() + verified->meta_problems.size();
    }
    result.Write(&report, sizeof report);
    return 0;
  });
  result.CloseWrite();
  ChildReport report;
  ASSERT_TRUE(result.ReadExactly(&report, sizeof report)) << "the child sent no report";
  ASSERT_EQ(child.Wait(), 0) << "the child crashed or failed to set up";
  if (report.skip[0] != '\0')
    GTEST_SKIP() << "cannot mount a small tmpfs here (needs root with CAP_SYS_ADMIN): "
                 << report.skip;
  ExpectClearIoError(report.fill, path, "disk full");
  EXPECT_TRUE(report.full) << "the failure came before the filesystem was full";
  EXPECT_EQ(report.problem[0], '\0') << "after reopening: " << report.problem;
  EXPECT_GE(report.committed, report.fill.confirmed) << "a confirmed commit is missing";
  EXPECT_EQ(report.bad_tiles, 0u) << "VerifyArchive found damage after reopening";
}

}  // namespace
}  // namespace asbuilt
