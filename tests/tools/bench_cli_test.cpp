// `asbuilt bench io` as a user runs it: a small run's JSON, its scratch directory removed, and a
// missing --dir refused.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "tests/support/child_process.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::Cli;

TEST(BenchIoCli, SmallRunReportsPositiveFiguresAndRemovesItsScratchDirectory) {
  testing::TempDir parent;
  const auto result = Cli({"bench", "io", "--dir", parent.path().string(), "--size", "8M", "--tile",
                           "32", "--cold", "--json", "--threads", "2"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const auto report = nlohmann::json::parse(result.out);
  EXPECT_EQ(report.at("bench"), "io");
  EXPECT_EQ(report.at("tile_size"), 32);
  EXPECT_GT(report.at("tiles").get<int>(), 0);
  EXPECT_GT(report.at("points").get<std::uint64_t>(), 0u);
  EXPECT_GT(report.at("archive_bytes").get<std::uint64_t>(), 0u);
  EXPECT_LE(report.at("archive_bytes").get<std::uint64_t>() +
                report.at("plain_bytes").get<std::uint64_t>(),
            (8u << 20) + (1u << 20));  // the budget, plus at most one row of tiles
  EXPECT_EQ(report.at("threads"), nlohmann::json::array({1, 2}));
  EXPECT_EQ(report.at("archive_cold_method"), "fadvise");
  const std::string plain_method = report.at("plain_cold_method");
  EXPECT_TRUE(plain_method == "o_direct" || plain_method == "fadvise") << plain_method;
  EXPECT_GE(report.at("resident_after_drop").get<double>(), 0.0);
  EXPECT_TRUE(report.at("cold_effective").is_boolean());

  std::set<std::pair<std::string, unsigned>> seen;
  for (const auto& row : report.at("rows")) {
    EXPECT_GT(row.at("value").get<double>(), 0.0) << row.dump();
    EXPECT_FALSE(row.at("unit").get<std::string>().empty()) << row.dump();
    seen.insert({row.at("measure").get<std::string>(), row.at("threads").get<unsigned>()});
  }
  for (const char* measure :
       {"plain_sequential_write_fsync", "plain_sequential_read_warm", "plain_sequential_read_cold",
        "tile_sequential_read_warm", "tile_sequential_read_cold", "tile_random_read_warm",
        "tile_random_read_warm_p50", "tile_random_read_warm_p99", "tile_random_read_cold",
        "tile_random_read_cold_p99", "tile_decode", "tile_decode_points", "zstd_decode",
        "lmdb_commit", "lmdb_commit_p50", "lmdb_commit_p99"})
    for (unsigned threads : {1u, 2u})
      EXPECT_TRUE(seen.count({measure, threads})) << measure << " at " << threads << " threads";

  const std::string scratch = report.at("scratch_directory");
  EXPECT_EQ(std::filesystem::path(scratch).parent_path(), parent.path());
  EXPECT_FALSE(std::filesystem::exists(scratch)) << scratch;
  EXPECT_TRUE(std::filesystem::is_empty(parent.path()));
}

TEST(BenchIoCli, TablePrintsEveryMeasureWithoutCold) {
  testing::TempDir parent;
  const auto result = Cli({"bench", "io", "--dir", parent.path().string(), "--size", "8M",
                           "--threads", "1", "--progress", "none"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.out.find("sequential write + fsync"), std::string::npos) << result.out;
  EXPECT_NE(result.out.find("Zstd decode"), std::string::npos) << result.out;
  EXPECT_EQ(result.out.find(", cold"), std::string::npos) << result.out;
  EXPECT_TRUE(std::filesystem::is_empty(parent.path()));
}

TEST(BenchIoCli, MissingDirectoryIsBadInput) {
  testing::TempDir parent;
  const std::string missing = parent.Sub("no-such-dir");
  const auto result = Cli({"bench", "io", "--dir", missing, "--size", "8M"});
  EXPECT_EQ(result.exit_code, 2) << result.err;
  EXPECT_NE(result.err.find(missing), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("no such directory"), std::string::npos) << result.err;
  EXPECT_FALSE(std::filesystem::exists(missing));
}

TEST(BenchIoCli, InterruptExits130AndRemovesTheScratchDirectory) {
  testing::TempDir parent;
  const std::string dir = parent.path().string();
  testing::ChildProcess child([&dir] {
    execl(ASBUILT_CLI, ASBUILT_CLI, "bench", "io", "--dir", dir.c_str(), "--size", "512M", "-q",
          "--progress", "none", static_cast<char*>(nullptr));
    return 98;
  });
  // Interrupt once the scratch directory exists and the run is under way.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::filesystem::is_empty(parent.path()) && std::chrono::steady_clock::now() < deadline)
    usleep(10000);
  ASSERT_FALSE(std::filesystem::is_empty(parent.path())) << "no scratch directory appeared";
  usleep(200000);
  child.Kill(SIGINT);
  EXPECT_EQ(child.Wait(), 130);
  EXPECT_TRUE(std::filesystem::is_empty(parent.path()));
}

TEST(BenchIoCli, BenchWithoutABenchmarkIsAUsageError) {
  const auto result = Cli({"bench"});
  EXPECT_EQ(result.exit_code, 1) << result.err;
}

}  // namespace
}  // namespace asbuilt
