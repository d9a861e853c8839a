// RunJob: parameters are validated against the job's declaration before it runs, a job that
// writes holds the archive lock (a second writer is refused, naming the holder) and is refused
// on a read-only store, a job that only reads takes no lock, and a raised cancel flag stops a
// job before it starts.
#include "engine/jobs/job.hpp"

#include <gtest/gtest.h>

#include "engine/run/archive_lock.hpp"
#include "storage/archive_meta.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

constexpr ParameterSpec kSpecs[] = {
    {.name = "answer",
     .type = ParameterType::kInteger,
     .default_text = "42",
     .help = "what to answer",
     .min = 0,
     .max = 100},
};

// Answers its parameter, and whether it could take the archive lock itself while it ran.
Result<JobResult> Answer(const JobContext& context) {
  const bool lock_free = ArchiveLock::Acquire(context.store.directory(), "probe").ok();
  return JobResult{"{\"answer\":" + std::to_string(context.parameters.Integer("answer")) + "}",
                   lock_free ? "unlocked\n" : "locked\n"};
}

constexpr JobEntry kWriting{"write", "a job that writes", true, kSpecs, Answer};
constexpr JobEntry kReading{"read", "a job that reads", false, kSpecs, Answer};

class Jobs : public ::testing::Test {
 protected:
  void SetUp() override {
    StoreOptions create;
    create.create = true;
    ASSERT_TRUE(OpenArchive(dir_.Sub("a"), create).ok());
  }
  testing::TempDir dir_;
};

TEST_F(Jobs, AJobGetsItsValidatedParametersAndAWritingJobHoldsTheLock) {
  const auto written = RunJob(dir_.Sub("a"), kWriting, {{"answer", "7"}}, {}, nullptr, nullptr);
  ASSERT_TRUE(written.ok()) << written.status().ToString();
  EXPECT_EQ(written->json, "{\"answer\":7}");
  EXPECT_EQ(written->summary, "locked\n");
  const auto read = RunJob(dir_.Sub("a"), kReading, {}, {}, nullptr, nullptr);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(read->json, "{\"answer\":42}");
  EXPECT_EQ(read->summary, "unlocked\n");
}

TEST_F(Jobs, BadParametersAreRefusedBeforeTheJobRuns) {
  // The archive does not exist: the parameters are refused first.
  const auto refused =
      RunJob(dir_.Sub("absent"), kWriting, {{"answer", "101"}}, {}, nullptr, nullptr);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(refused.status().message(),
            "job write: parameter answer: '101' is not an integer in [0, 100]");
  const auto unknown = RunJob(dir_.Sub("a"), kReading, {{"question", "1"}}, {}, nullptr, nullptr);
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("known: answer"), std::string::npos);
}

TEST_F(Jobs, ASecondWriterAndAReadOnlyStoreAreRefused) {
  auto held = ArchiveLock::Acquire(dir_.Sub("a"), "ingest");
  ASSERT_TRUE(held.ok());
  const auto second = RunJob(dir_.Sub("a"), kWriting, {}, {}, nullptr, nullptr);
  ASSERT_FALSE(second.ok());
  EXPECT_NE(second.status().message().find("ingest"), std::string::npos)
      << second.status().message();
  EXPECT_TRUE(RunJob(dir_.Sub("a"), kReading, {}, {}, nullptr, nullptr).ok());
  StoreOptions read_only;
  read_only.read_only = true;
  auto store = OpenArchive(dir_.Sub("a"), read_only);
  ASSERT_TRUE(store.ok());
  const auto refused = RunJob(**store, kWriting, {}, {}, nullptr, nullptr);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("read-only"), std::string::npos);
}

TEST_F(Jobs, ACancelledJobDoesNotStartAndAnEmptyArchiveHasNoScans) {
  const std::atomic<bool> cancel{true};
  const auto cancelled = RunJob(dir_.Sub("a"), kReading, {}, {}, &cancel, nullptr);
  ASSERT_FALSE(cancelled.ok());
  EXPECT_EQ(cancelled.status().code(), StatusCode::kCancelled);
  auto store = OpenArchive(dir_.Sub("a"), {});
  ASSERT_TRUE(store.ok());
  const auto scans = SelectScans(**store, "");
  ASSERT_FALSE(scans.ok());
  EXPECT_EQ(scans.status().code(), StatusCode::kNotFound);
  constexpr JobEntry kTable[] = {kWriting, kReading};
  EXPECT_EQ(*FindJob(kTable, "read"), &kTable[1]);
  const auto missing = FindJob(kTable, "fly");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("write, read"), std::string::npos);
}

}  // namespace
}  // namespace asbuilt
