// Visitor jobs through a writable server: the layer they write equals the in-process job's,
// progress streams back while they run, a client that stops listening cancels the job (its
// finished tiles stay and a rerun resumes), and writes need the token.
#include "engine/visit/visitor_job.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <thread>

#include "engine/api/client.hpp"
#include "index/tile_grid.hpp"
#include "storage/tile_key.hpp"
#include "tests/engine/api/api_fixture.hpp"
#include "tests/engine/api/test_visitor.hpp"

namespace asbuilt {
namespace {

using testing::TempDir;

constexpr const char* kToken = "0123456789abcdef-test-token";

// The blobs of layer `name` of every scan, by key.
std::map<TileKey, std::vector<std::uint8_t>> LayerTiles(const std::string& archive,
                                                        const std::string& name) {
  StoreOptions options;
  options.read_only = true;
  auto store = OpenArchive(archive, options).value();
  const ReadSnapshot snapshot = store->Snapshot().value();
  std::map<TileKey, std::vector<std::uint8_t>> tiles;
  const auto layers = ReadLayers(snapshot).value();
  const auto layer = std::find_if(layers.begin(), layers.end(),
                                  [&](const LayerInfo& l) { return l.name == name; });
  if (layer == layers.end()) return tiles;
  for (const ScanInfo& scan : ReadScans(snapshot).value()) {
    const TileGrid grid =
        TileGrid::Create(scan.columns, scan.rows, scan.tile_size, scan.azimuth_wraps).value();
    for (std::uint16_t row = 0; row < grid.tile_rows(); ++row)
      for (std::uint16_t col = 0; col < grid.tile_cols(); ++col) {
        const TileKey key{scan.id, layer->id, row, col};
        const auto blob = snapshot.Get(Db::kTiles, EncodeTileKey(key)).value();
        if (blob) tiles[key] = {blob->begin(), blob->end()};
      }
  }
  return tiles;
}

class ApiJobs : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::BuildTestArchive(dir_.Sub("built"));
    std::filesystem::copy(dir_.Sub("built"), dir_.Sub("served"),
                          std::filesystem::copy_options::recursive);
    std::filesystem::copy(dir_.Sub("built"), dir_.Sub("local"),
                          std::filesystem::copy_options::recursive);
  }
  std::unique_ptr<testing::ServerProcess> Start() {
    return testing::StartTestServer(dir_.Sub("served"), {"--writable", "--token", kToken},
                                    dir_.Sub("server.err"));
  }
  // The same job in-process, on the local copy.
  void RunLocally(const ParameterTexts& parameters) {
    auto visitor = MakeVisitor(testing::TestVisitors(), "copy_intensity", parameters).value();
    VisitorJobOptions options;
    options.archive = dir_.Sub("local");
    options.progress = ProgressMode::kNone;
    ASSERT_TRUE(RunVisitorJob(options, {visitor.get()}, nullptr).ok());
  }

  TempDir dir_;
};

TEST_F(ApiJobs, AJobWritesWhatTheInProcessJobWritesAndStreamsItsProgress) {
  auto server = Start();
  client::Client c(server->address());
  const client::ServerInfo info = c.Server();
  EXPECT_TRUE(info.writable);
  EXPECT_TRUE(info.token_required);
  std::vector<client::JobProgress> progress;
  const auto reports =
      c.RunVisitor({"copy_intensity", "", {{"scale", "2"}, {"delay_ms", "25"}}}, kToken,
                   [&](const client::JobProgress& p) { progress.push_back(p); });
  ASSERT_EQ(reports.size(), 2u);
  for (const client::VisitorScanReport& r : reports) {
    EXPECT_EQ(r.output_layer, "intensity_copy");
    EXPECT_TRUE(r.restarted);  // other parameters than the layer's earlier job
    EXPECT_EQ(r.tiles_visited, r.tiles);
    EXPECT_GT(r.points_visited, 0u);
  }
  EXPECT_EQ(reports[0].tiles, 24u);
  EXPECT_EQ(reports[1].tiles, 15u);
  ASSERT_FALSE(progress.empty());
  for (std::size_t i = 1; i < progress.size(); ++i) {
    EXPECT_GE(progress[i].scan_index, progress[i - 1].scan_index);
    if (progress[i].scan == progress[i - 1].scan) {
      EXPECT_GE(progress[i].tiles_done, progress[i - 1].tiles_done);
    }
  }
  for (const client::JobProgress& p : progress) {
    EXPECT_EQ(p.scans, 2u);
    EXPECT_LE(p.tiles_done, p.tiles_total);
  }
  ASSERT_EQ(server->Stop(SIGTERM), 0) << server->Stderr();
  RunLocally({{"scale", "2"}});
  const auto served = LayerTiles(dir_.Sub("served"), "intensity_copy");
  EXPECT_EQ(served.size(), 39u);
  EXPECT_EQ(served, LayerTiles(dir_.Sub("local"), "intensity_copy"));
}

TEST_F(ApiJobs, AClientThatStopsListeningCancelsTheJobAndARerunResumes) {
  auto server = Start();
  client::Client c(server->address());
  const client::VisitorQuery query{"copy_intensity", "0", {{"scale", "3"}, {"delay_ms", "100"}}};
  EXPECT_THROW(c.RunVisitor(query, kToken,
                            [](const client::JobProgress& p) {
                              if (p.tiles_done > 0) throw std::runtime_error("enough");
                            }),
               std::runtime_error);
  // The call ended once the job had stopped (after its tiles in flight): nothing of it is left.
  const client::ServerStats stats = c.Stats();
  EXPECT_EQ(stats.calls_in_flight, 0u);
  EXPECT_EQ(stats.jobs, 0u);
  // A job of the server and a second one at once: the archive's visitor lock refuses one.
  std::thread first([&] {
    client::Client other(server->address());
    const auto reports = other.RunVisitor(query, kToken, nullptr);
    ASSERT_EQ(reports.size(), 1u);
    EXPECT_GT(reports[0].tiles_done_before, 0u);  // the cancelled run's tiles were kept
    EXPECT_LT(reports[0].tiles_done_before, 24u);
    EXPECT_FALSE(reports[0].restarted);
    EXPECT_EQ(reports[0].tiles_done_before + reports[0].tiles_visited, 24u);
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  try {
    c.RunVisitor(query, kToken, nullptr);
    ADD_FAILURE() << "two jobs ran at once";
  } catch (const client::Error& e) {
    EXPECT_EQ(e.code(), client::ErrorCode::kInvalidArgument) << e.what();
    EXPECT_NE(std::string(e.what()).find("another job is writing"), std::string::npos) << e.what();
  }
  first.join();
  ASSERT_EQ(server->Stop(SIGTERM), 0) << server->Stderr();
  RunLocally({{"scale", "3"}});
  const auto served = LayerTiles(dir_.Sub("served"), "intensity_copy");
  const auto local = LayerTiles(dir_.Sub("local"), "intensity_copy");
  for (const auto& [key, blob] : local) {
    if (key.scan == 0) {
      EXPECT_EQ(served.at(key), blob) << DescribeTileKey(key);
    }
  }
}

TEST_F(ApiJobs, WritesNeedTheRightToken) {
  auto server = Start();
  client::Client c(server->address());
  for (const char* token : {"", "0123456789abcdef-test-tokeX", "0123456789abcdef-test-token-"}) {
    try {
      c.RunVisitor({"copy_intensity", "", {}}, token, nullptr);
      ADD_FAILURE() << "token '" << token << "' was taken";
    } catch (const client::Error& e) {
      EXPECT_EQ(e.code(), client::ErrorCode::kPermissionDenied) << e.what();
    }
  }
  try {
    c.RunVisitor({"no_such_visitor", "", {}}, kToken, nullptr);
    ADD_FAILURE() << "an unknown visitor ran";
  } catch (const client::Error& e) {
    EXPECT_EQ(e.code(), client::ErrorCode::kNotFound) << e.what();
  }
  try {
    c.RunVisitor({"copy_intensity", "", {{"colour", "red"}}}, kToken, nullptr);
    ADD_FAILURE() << "an unknown parameter was taken";
  } catch (const client::Error& e) {
    EXPECT_EQ(e.code(), client::ErrorCode::kInvalidArgument) << e.what();
  }
  EXPECT_EQ(server->Stop(SIGTERM), 0) << server->Stderr();
}

}  // namespace
}  // namespace asbuilt
