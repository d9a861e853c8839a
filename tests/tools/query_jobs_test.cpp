// The detect and fit jobs through `asbuilt serve`, as other applications run them: `query run
// detect` on a writable server writes the labels layer the CLI writes and returns its
// primitives table, a read-only server refuses it, `query run fit` returns the CLI's fit, and a
// client that cancels a detect job leaves the scan's labels as they were.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "algorithms/labels_layer.hpp"
#include "engine/api/client.hpp"
#include "engine/tiles/scan_reader.hpp"
#include "tests/support/server_process.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::ServerProcess;
using testing::TempDir;

constexpr const char* kToken = "a-token-of-sixteen-bytes";

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

// The primitives table without its timings, which differ from run to run.
nlohmann::json WithoutSeconds(nlohmann::json primitives) {
  for (auto& scan : primitives["scans"])
    scan.erase("seconds");
  return primitives;
}

// The stored blobs of layer `name` of scan 0, by tile; empty when the layer does not exist.
std::map<std::pair<int, int>, std::vector<std::uint8_t>> LayerBlobs(const std::string& archive,
                                                                    std::string_view name) {
  StoreOptions read_only;
  read_only.read_only = true;
  auto store = OpenArchive(archive, read_only).value();
  const ScanInfo scan = ReadScans(*store).value().at(0);
  auto reader = ScanReader::Open(*store, scan, {}).value();
  std::map<std::pair<int, int>, std::vector<std::uint8_t>> blobs;
  const auto layer = reader->FindLayer(name).value();
  if (!layer) return blobs;
  for (std::uint16_t row = 0; row < reader->grid().tile_rows(); ++row)
    for (std::uint16_t col = 0; col < reader->grid().tile_cols(); ++col)
      if (const auto blob = reader->Blob(layer->id, {row, col}).value())
        blobs[{row, col}] = {blob->begin(), blob->end()};
  return blobs;
}

class QueryJobs : public ::testing::Test {
 protected:
  // The simulated hall (1024 × 512) with normals and a mesh: detection takes seconds on it.
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    ASSERT_EQ(Cli({"simulate", "--scene", "hall", "--stations", "1", "--grid", "1024x512", "-o",
                   dir_->Sub("s.ptx"), "-q"})
                  .exit_code,
              0);
    ASSERT_EQ(Cli({"ingest", dir_->Sub("a"), dir_->Sub("s.ptx"), "-q"}).exit_code, 0);
    ASSERT_EQ(Cli({"normals", dir_->Sub("a"), "-q"}).exit_code, 0);
    ASSERT_EQ(Cli({"mesh", dir_->Sub("a"), "-q"}).exit_code, 0);
    std::ofstream(dir_->Sub("token")) << kToken << "\n";
  }
  static void TearDownTestSuite() { delete dir_; }
  // A copy of the hall archive called `name`.
  static std::string Copy(const std::string& name) {
    std::filesystem::copy(dir_->Sub("a"), dir_->Sub(name),
                          std::filesystem::copy_options::recursive);
    return dir_->Sub(name);
  }
  static std::unique_ptr<ServerProcess> Serve(const std::string& archive, bool writable) {
    std::vector<std::string> argv{ASBUILT_CLI, "serve", archive, "--listen", "127.0.0.1:0"};
    if (writable) argv.insert(argv.end(), {"--writable", "--token-file", dir_->Sub("token")});
    return std::make_unique<ServerProcess>(argv, dir_->Sub("serve.err"));
  }
  static TempDir* dir_;
};

TempDir* QueryJobs::dir_ = nullptr;

TEST_F(QueryJobs, DetectThroughAWritableServerWritesTheLabelsAndReturnsThePrimitives) {
  const std::string served = Copy("served"), local = Copy("local");
  {
    auto read_only = Serve(served, false);
    const auto listed = Cli({"query", read_only->address(), "jobs"});
    ASSERT_EQ(listed.exit_code, 0) << listed.err;
    EXPECT_NE(listed.out.find("detect"), std::string::npos) << listed.out;
    EXPECT_NE(listed.out.find("tolerance: a number in [0.0001, 1], default 0.004"),
              std::string::npos)
        << listed.out;
    // The visitors' listing carries their declarations too (smooth's iterations had no flag).
    const auto visitors = Cli({"query", read_only->address(), "visitors"});
    ASSERT_EQ(visitors.exit_code, 0) << visitors.err;
    EXPECT_NE(visitors.out.find("iterations: an integer in [1, 100], default 12"),
              std::string::npos)
        << visitors.out;
    const auto refused = Cli({"query", read_only->address(), "run", "detect", "-o", "-"});
    EXPECT_EQ(refused.exit_code, 1);
    EXPECT_NE(refused.err.find("read-only"), std::string::npos) << refused.err;
    EXPECT_EQ(read_only->Stop(SIGTERM), 0) << read_only->Stderr();
  }
  EXPECT_TRUE(LayerBlobs(served, kLabelsLayer).empty());
  auto server = Serve(served, true);
  const auto bad = Cli({"query", server->address(), "run", "detect", "--param", "angle=0",
                        "--token-file", dir_->Sub("token")});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("parameter angle: '0' is not a number in [1, 90]"), std::string::npos)
      << bad.err;
  const auto ran = Cli({"query", server->address(), "run", "detect", "--token-file",
                        dir_->Sub("token"), "-o", dir_->Sub("served.json")});
  ASSERT_EQ(ran.exit_code, 0) << ran.err;
  EXPECT_NE(ran.out.find("scan 0: "), std::string::npos) << ran.out;
  EXPECT_NE(ran.out.find(" primitives ("), std::string::npos) << ran.out;
  ASSERT_EQ(server->Stop(SIGTERM), 0) << server->Stderr();
  ASSERT_EQ(Cli({"detect", local, "-o", dir_->Sub("local.json"), "-q"}).exit_code, 0);
  const nlohmann::json primitives = ReadJson(dir_->Sub("served.json"));
  EXPECT_GT(primitives["scans"][0]["primitives"].size(), 10u);
  EXPECT_EQ(WithoutSeconds(primitives), WithoutSeconds(ReadJson(dir_->Sub("local.json"))));
  const auto labels = LayerBlobs(served, kLabelsLayer);
  EXPECT_FALSE(labels.empty());
  EXPECT_EQ(labels, LayerBlobs(local, kLabelsLayer));
}

TEST_F(QueryJobs, FitThroughTheServerIsTheFitOfTheCli) {
  auto server = Serve(dir_->Sub("a"), false);  // fit only reads
  for (const char* over : {"mesh", "lattice"}) {
    const auto cli = Cli({"fit", dir_->Sub("a"), "--scan", "0", "--seed-pixel", "500,300", "--type",
                          "plane", "--over", over, "--json"});
    ASSERT_EQ(cli.exit_code, 0) << cli.err;
    const std::vector<std::string> remote{"query",   server->address(),
                                          "run",     "fit",
                                          "--scan",  "0",
                                          "--param", "seed_pixel=500,300",
                                          "--param", "type=plane",
                                          "--param", std::string("over=") + over};
    auto as_json = remote;
    as_json.insert(as_json.end(), {"-o", "-", "-q"});
    const auto queried = Cli(as_json);
    ASSERT_EQ(queried.exit_code, 0) << queried.err;
    const nlohmann::json fit = nlohmann::json::parse(cli.out);
    EXPECT_EQ(fit["type"], "plane");
    EXPECT_GT(fit["vertices"].get<int>(), 1000) << over;
    EXPECT_EQ(nlohmann::json::parse(queried.out), fit) << over;
    // Without -o, the lines `asbuilt fit` prints.
    const auto summary = Cli(remote);
    ASSERT_EQ(summary.exit_code, 0) << summary.err;
    EXPECT_EQ(summary.out, Cli({"fit", dir_->Sub("a"), "--scan", "0", "--seed-pixel", "500,300",
                                "--type", "plane", "--over", over})
                               .out);
  }
  const auto no_scan = Cli({"query", server->address(), "run", "fit", "--param", "seed_pixel=1,1"});
  EXPECT_EQ(no_scan.exit_code, 1);
  EXPECT_NE(no_scan.err.find("scan"), std::string::npos) << no_scan.err;
  EXPECT_EQ(server->Stop(SIGTERM), 0) << server->Stderr();
}

TEST_F(QueryJobs, ADetectJobCancelledThroughTheApiLeavesTheLabelsAsTheyWere) {
  const std::string archive = Copy("cancelled");
  auto server = Serve(archive, true);
  client::Client c(server->address());
  const auto jobs = c.Jobs();
  ASSERT_EQ(jobs.size(), 3u);
  EXPECT_TRUE(jobs[0].writes);   // detect
  EXPECT_FALSE(jobs[1].writes);  // fit
  EXPECT_TRUE(jobs[2].writes);   // model_auto
  std::uint64_t tiles_done = 0, tiles_total = 0;
  const auto started = std::chrono::steady_clock::now();
  EXPECT_THROW(c.RunJobAsWriter({"detect", "0", {}}, kToken,
                                [&](const client::JobProgress& p) {
                                  tiles_done = p.tiles_done;
                                  tiles_total = p.tiles_total;
                                  throw std::runtime_error("enough");
                                }),
               std::runtime_error);
  const double cancelled_after =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  EXPECT_GT(tiles_total, 0u);
  EXPECT_LT(tiles_done, tiles_total);
  // The call returned once the job had stopped, and nothing was written.
  const client::ServerStats stats = c.Stats();
  EXPECT_EQ(stats.jobs, 0u);
  EXPECT_EQ(stats.calls_in_flight, 0u);
  EXPECT_EQ(c.Info().layers.size(), 3u) << "points, normals, mesh";
  // The rerun detects from scratch, to the end.
  const auto rerun_started = std::chrono::steady_clock::now();
  const client::JobReport report = c.RunJobAsWriter({"detect", "0", {}}, kToken, nullptr);
  const double whole =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - rerun_started).count();
  EXPECT_LT(cancelled_after, whole) << "the cancelled job ran to its end";
  EXPECT_GT(nlohmann::json::parse(report.json)["scans"][0]["primitives"].size(), 10u);
  ASSERT_EQ(server->Stop(SIGTERM), 0) << server->Stderr();
  EXPECT_FALSE(LayerBlobs(archive, kLabelsLayer).empty());
}

}  // namespace
}  // namespace asbuilt
