#include "engine/run/first_error.hpp"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

namespace asbuilt {
namespace {

TEST(FirstError, KeepsTheFirstFailureAndIgnoresOkAndLaterOnes) {
  FirstError error;
  EXPECT_FALSE(error.failed());
  error.Set(Status::Ok());
  EXPECT_FALSE(error.failed());
  error.Set(Status::Corruption("tile 1"));
  error.Set(Status::IoError("disk full"));
  EXPECT_TRUE(error.failed());
  EXPECT_EQ(error.status().code(), StatusCode::kCorruption);
  EXPECT_EQ(error.status().message(), "tile 1");
}

TEST(FirstError, ManyThreadsFailingAtOnceLeaveExactlyOneOfTheirFailures) {
  FirstError error;
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t)
    threads.emplace_back([&, t] { error.Set(Status::BadInput("thread " + std::to_string(t))); });
  for (auto& thread : threads)
    thread.join();
  EXPECT_TRUE(error.failed());
  EXPECT_EQ(error.status().code(), StatusCode::kBadInput);
  EXPECT_EQ(error.status().message().rfind("thread ", 0), 0u);
}

TEST(CancelRequested, IsFalseWithoutAFlagAndFollowsTheFlag) {
  EXPECT_FALSE(CancelRequested(nullptr));
  std::atomic<bool> flag{false};
  EXPECT_FALSE(CancelRequested(&flag));
  flag = true;
  EXPECT_TRUE(CancelRequested(&flag));
}

}  // namespace
}  // namespace asbuilt
