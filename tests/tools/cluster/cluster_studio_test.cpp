// `asbuilt studio` over an archive a `--cluster` ingest left unmerged (issue 24): each worker
// stored its scans' reflectance overviews in its shard, the studio answers the first screen from
// them, and every read route answers as over the same archive merged; writes of layers are
// refused naming `merge`.
#include <gtest/gtest.h>
#include <httplib.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/imaging/stored_overview.hpp"
#include "storage/archive_meta.hpp"
#include "storage/shard_catalogue.hpp"
#include "tests/support/server_process.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"
#include "tests/tools/cluster/cluster_fixture.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::IngestArgs;
using testing::ServerProcess;
using testing::SimulatedScans;
using testing::TempDir;

constexpr const char* kToken = "cluster-studio-token-16-bytes";

std::unique_ptr<ServerProcess> Studio(const TempDir& dir, const std::string& archive,
                                      bool writable) {
  std::vector<std::string> argv{ASBUILT_CLI, "studio", archive, "--listen", "127.0.0.1:0"};
  if (writable) argv.insert(argv.end(), {"--writable", "--token-file", dir.Sub("token")});
  return std::make_unique<ServerProcess>(argv, archive + ".studio.err");
}

std::unique_ptr<httplib::Client> Client(const ServerProcess& server) {
  const std::string& address = server.address();
  const auto colon = address.rfind(':');
  auto client = std::make_unique<httplib::Client>(address.substr(0, colon),
                                                  std::stoi(address.substr(colon + 1)));
  client->set_read_timeout(120, 0);
  return client;
}

TEST(ClusterStudio, AnUnmergedArchiveIsServedFromTheShardsOverviewsAsTheMergedOne) {
  TempDir dir;
  std::ofstream(dir.Sub("token")) << kToken << "\n";
  const auto files = SimulatedScans(dir, 4, "180x90");
  const std::string archive = dir.Sub("cluster"), merged = dir.Sub("merged");
  const auto job = Cli(IngestArgs(archive, files, {"--cluster", "local:2"}));
  ASSERT_EQ(job.exit_code, 0) << job.out << job.err;
  // One process over the shards: the mesh layer beside each scan's points.
  const auto mesh = Cli({"mesh", archive, "--progress", "none", "-q"});
  ASSERT_EQ(mesh.exit_code, 0) << mesh.err;

  // Each shard holds its scans' current reflectance overviews, written by its worker.
  std::vector<std::pair<std::string, ScanInfo>> held;  // shard directory, scan
  for (std::uint32_t k = 0; k < 2; ++k) {
    const std::string shard = ShardDirectory(archive, k);
    auto store = std::move(OpenArchive(shard, {.read_only = true}).value());
    for (const ScanInfo& scan : ReadScans(*store).value()) {
      const auto shading = StoredOverviewShading(*store, scan, ImageKind::kReflectance);
      ASSERT_TRUE(shading.ok()) << shading.status().ToString();
      EXPECT_TRUE(shading->has_value()) << "scan " << scan.id << " in " << shard;
      held.emplace_back(shard, scan);
    }
  }
  ASSERT_EQ(held.size(), 4u);
  // More workers than files: a worker given none has no shard to store overviews in.
  const auto lone = Cli(IngestArgs(dir.Sub("one"), {files[0]}, {"--cluster", "local:2"}));
  EXPECT_EQ(lone.exit_code, 0) << lone.out << lone.err;
  EXPECT_EQ(Cli({"verify", dir.Sub("one")}).exit_code, 0);

  std::filesystem::copy(archive, merged, std::filesystem::copy_options::recursive);
  const auto folded = Cli({"merge", merged, "-q"});
  ASSERT_EQ(folded.exit_code, 0) << folded.err;

  const auto sharded_studio = Studio(dir, archive, true);
  const auto merged_studio = Studio(dir, merged, false);
  auto a = Client(*sharded_studio), b = Client(*merged_studio);
  // The status both answered, after comparing them.
  const auto same = [&](const std::string& path) -> int {
    const auto one = a->Get(path), other = b->Get(path);
    if (!one || !other) {
      ADD_FAILURE() << path << ": no answer";
      return 0;
    }
    EXPECT_EQ(one->status, other->status) << path << ": " << one->body;
    EXPECT_EQ(one->body, other->body) << path;
    return one->status;
  };
  EXPECT_EQ(same("/api/scans"), 200);
  int stored_tiles = 0;
  for (const auto& [shard, scan] : held) {
    const std::string id = std::to_string(scan.id);
    // The overview's tiles as stored in the shard are what the studio answers.
    auto store = std::move(OpenArchive(shard, {.read_only = true}).value());
    const auto shading = StoredOverviewShading(*store, scan, ImageKind::kReflectance).value();
    ASSERT_TRUE(shading.has_value());
    for (int zoom = 0; zoom <= 3; ++zoom)
      for (std::uint32_t x = 0; x < (1u << zoom); ++x)
        for (std::uint32_t y = 0; y < (1u << zoom); ++y) {
          const std::string path = "/api/tiles/" + id + "/reflectance/" + std::to_string(zoom) +
                                   "/" + std::to_string(x) + "/" + std::to_string(y) + ".png";
          const auto stored = StoredOverviewTile(*store, scan, *shading, zoom, x, y);
          ASSERT_TRUE(stored.ok()) << stored.status().ToString();
          if (!stored->has_value()) continue;  // a zoom or tile the overview does not hold
          same(path);
          if ((*stored)->empty()) continue;  // no return there
          const auto got = a->Get(path);
          ASSERT_TRUE(got);
          EXPECT_EQ(got->body, std::string((*stored)->begin(), (*stored)->end())) << path;
          ++stored_tiles;
        }
    same("/api/tiles/" + id + "/range/1/0/0.png");
    EXPECT_EQ(same("/api/image?scan=" + id + "&size=256x128"), 200);
    EXPECT_EQ(same("/api/view?scan=" + id + "&yaw=20&pitch=0&fov=60&size=96x64"), 200);
    EXPECT_EQ(same("/api/pick?scan=" + id + "&azimuth=15&zenith=95"), 200);
    EXPECT_EQ(same("/api/points?scan=" + id + "&box=-50,-50,-5,50,50,10&step=5"), 200);
    EXPECT_EQ(same("/api/mesh?scan=" + id + "&rect=20,20,60,50"), 200);
    same("/api/fit?scan=" + id + "&seed_rect=80,60,90,70&type=plane");
  }
  EXPECT_GT(stored_tiles, 0);

  // A job writing a scan's layer is refused on the shards, naming merge.
  const nlohmann::json body = {
      {"job", "normals"}, {"scan", "0"}, {"parameters", nlohmann::json::object()}};
  const auto refused = a->Post("/api/jobs", {{"Authorization", std::string("Bearer ") + kToken}},
                               body.dump(), "application/json");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 422) << refused->body;
  EXPECT_NE(refused->body.find("asbuilt merge"), std::string::npos) << refused->body;

  // `tiles --overview` stores a scan's overview in the store holding it, a shard here.
  const auto& [shard, scan] = held.back();
  const auto range = Cli({"tiles", archive, "--scan", std::to_string(scan.id), "--overview",
                          "--kinds", "range", "-q"});
  ASSERT_EQ(range.exit_code, 0) << range.err;
  auto store = std::move(OpenArchive(shard, {.read_only = true}).value());
  EXPECT_TRUE(StoredOverviewShading(*store, scan, ImageKind::kRange).value().has_value());
}

}  // namespace
}  // namespace asbuilt
