// Jobs and the listings through a real server: `visitors` and `jobs` return each parameter's
// declaration, a job that only reads runs on a read-only server while one that writes needs a
// writer, parameters are checked against the declaration, a client that stops listening
// cancels a job, and a job run through a writer writes what the visitor it wraps writes.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "engine/api/client.hpp"
#include "tests/engine/api/api_fixture.hpp"

namespace asbuilt {
namespace {

using testing::TempDir;

constexpr const char* kToken = "0123456789abcdef-test-token";

class ApiJobCalls : public ::testing::Test {
 protected:
  void SetUp() override { testing::BuildTestArchive(dir_.Sub("a")); }
  std::unique_ptr<testing::ServerProcess> Start(const std::vector<std::string>& extra) {
    return testing::StartTestServer(dir_.Sub("a"), extra, dir_.Sub("server.err"));
  }
  TempDir dir_;
};

// The code of the client::Error that `call` throws (kFailed when it throws none).
template <typename F>
client::ErrorCode CodeOf(F&& call, std::string* message = nullptr) {
  try {
    call();
  } catch (const client::Error& e) {
    if (message) *message = e.what();
    return e.code();
  }
  ADD_FAILURE() << "the call succeeded";
  return client::ErrorCode::kFailed;
}

TEST_F(ApiJobCalls, ListingsReturnEachParametersDeclaration) {
  auto server = Start({});
  client::Client c(server->address());
  const auto visitors = c.Visitors();
  ASSERT_EQ(visitors.size(), 2u);
  EXPECT_EQ(visitors[0].name, "copy_intensity");
  ASSERT_EQ(visitors[0].parameters.size(), 2u);
  const client::ParameterInfo& scale = visitors[0].parameters[0];
  EXPECT_EQ(scale.name, "scale");
  EXPECT_EQ(scale.type, client::ParameterType::kNumber);
  EXPECT_EQ(scale.default_value, "1");
  EXPECT_EQ(scale.min, 0);
  EXPECT_EQ(scale.max, 1000);
  EXPECT_EQ(scale.count, 1u);
  EXPECT_EQ(scale.help, "Factor of the copied intensity");
  EXPECT_EQ(visitors[0].parameters[1].type, client::ParameterType::kInteger);
  EXPECT_TRUE(visitors[1].parameters.empty());
  const auto jobs = c.Jobs();
  ASSERT_EQ(jobs.size(), 2u);
  EXPECT_EQ(jobs[0].name, "count_tiles");
  EXPECT_FALSE(jobs[0].writes);
  ASSERT_EQ(jobs[0].parameters.size(), 1u);
  EXPECT_EQ(jobs[0].parameters[0].name, "delay_ms");
  EXPECT_EQ(jobs[0].parameters[0].max, 10000);
  EXPECT_EQ(jobs[1].name, "copy_layer");
  EXPECT_TRUE(jobs[1].writes);
  EXPECT_EQ(server->Stop(SIGTERM), 0) << server->Stderr();
}

TEST_F(ApiJobCalls, AReadingJobRunsOnAReadOnlyServerAndAWritingOneNeedsAWriter) {
  auto server = Start({});
  client::Client c(server->address());
  std::vector<client::JobProgress> progress;
  const client::JobReport report =
      c.RunJob({"count_tiles", "", {{"delay_ms", "20"}}},
               [&](const client::JobProgress& p) { progress.push_back(p); });
  const auto j = nlohmann::json::parse(report.json);
  ASSERT_EQ(j["scans"].size(), 2u);
  EXPECT_EQ(j["scans"][0]["tiles"], 24);
  EXPECT_EQ(j["scans"][1]["tiles"], 15);
  EXPECT_EQ(
      j["scans"][0]["points"].get<std::uint64_t>() + j["scans"][1]["points"].get<std::uint64_t>(),
      c.Info().points);
  EXPECT_EQ(report.summary, "scan 0: 24 tiles\nscan 1: 15 tiles\n");
  ASSERT_FALSE(progress.empty());  // 39 tiles of 20 ms: several reports
  for (const client::JobProgress& p : progress) {
    EXPECT_EQ(p.scans, 2u);
    EXPECT_LE(p.tiles_done, p.tiles_total);
  }
  std::string message;
  EXPECT_EQ(CodeOf(
                [&] {
                  c.RunJob({"copy_layer", "", {}}, nullptr);
                },
                &message),
            client::ErrorCode::kPermissionDenied);
  EXPECT_NE(message.find("Writer"), std::string::npos) << message;
  EXPECT_EQ(CodeOf(
                [&] {
                  c.RunJobAsWriter({"copy_layer", "", {}}, "", nullptr);
                },
                &message),
            client::ErrorCode::kPermissionDenied);
  EXPECT_NE(message.find("read-only"), std::string::npos) << message;
  EXPECT_EQ(CodeOf(
                [&] {
                  c.RunJob({"count_tiles", "", {{"delay_ms", "-1"}}}, nullptr);
                },
                &message),
            client::ErrorCode::kInvalidArgument);
  EXPECT_NE(message.find("parameter delay_ms: '-1' is not an integer in [0, 10000]"),
            std::string::npos)
      << message;
  EXPECT_EQ(CodeOf([&] {
              c.RunJob({"count_tiles", "7", {}}, nullptr);
            }),
            client::ErrorCode::kNotFound);
  EXPECT_EQ(CodeOf([&] { c.RunJob({"dance", "", {}}, nullptr); }), client::ErrorCode::kNotFound);
  EXPECT_EQ(server->Stop(SIGTERM), 0) << server->Stderr();
}

TEST_F(ApiJobCalls, AClientThatStopsListeningCancelsTheJob) {
  auto server = Start({});
  client::Client c(server->address());
  // 39 tiles of 200 ms: stopped at the first report, long before its end.
  const auto started = std::chrono::steady_clock::now();
  EXPECT_THROW(c.RunJob({"count_tiles", "", {{"delay_ms", "200"}}},
                        [](const client::JobProgress&) { throw std::runtime_error("enough"); }),
               std::runtime_error);
  EXPECT_LT(std::chrono::steady_clock::now() - started, std::chrono::seconds(4));
  // The call ended once the job had stopped: nothing of it is left.
  const client::ServerStats stats = c.Stats();
  EXPECT_EQ(stats.calls_in_flight, 0u);
  EXPECT_EQ(stats.jobs, 0u);
  EXPECT_EQ(
      nlohmann::json::parse(c.RunJob({"count_tiles", "1", {}}, nullptr).json)["scans"][0]["tiles"],
      15);
  EXPECT_EQ(server->Stop(SIGTERM), 0) << server->Stderr();
}

TEST_F(ApiJobCalls, AWritingJobThroughAWriterWritesWhatItsVisitorWrites) {
  auto server = Start({"--writable", "--token", kToken});
  client::Client c(server->address());
  EXPECT_EQ(CodeOf([&] {
              c.RunJobAsWriter({"copy_layer", "", {}}, "wrong", nullptr);
            }),
            client::ErrorCode::kPermissionDenied);
  const client::JobReport report =
      c.RunJobAsWriter({"copy_layer", "", {{"scale", "2"}}}, kToken, nullptr);
  const auto j = nlohmann::json::parse(report.json);
  ASSERT_EQ(j["scans"].size(), 2u);
  EXPECT_EQ(j["scans"][0]["tiles_visited"], 24);
  // The visitor job of the same visitor and parameters finds the layer finished.
  const auto reports = c.RunVisitor({"copy_intensity", "", {{"scale", "2"}}}, kToken, nullptr);
  ASSERT_EQ(reports.size(), 2u);
  EXPECT_EQ(reports[0].tiles_done_before, 24u);
  EXPECT_EQ(reports[1].tiles_done_before, 15u);
  EXPECT_EQ(reports[0].tiles_visited + reports[1].tiles_visited, 0u);
  EXPECT_EQ(server->Stop(SIGTERM), 0) << server->Stderr();
}

}  // namespace
}  // namespace asbuilt
