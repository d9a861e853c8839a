// The studio's caches (tiles answered, shadings, decoded cells of views and picks) beside another
// process writing the archive: a CLI `normals` run while the studio serves changes the normals
// tile and view it answers to the new layer's, as a studio started afresh and `asbuilt view`
// give them (the studio checks the archive's write stamp on every request).
#include <gtest/gtest.h>
#include <httplib.h>

#include <fstream>
#include <iterator>
#include <numbers>

#include "index/projection.hpp"
#include "tests/support/server_process.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::ServerProcess;
using testing::TempDir;

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::unique_ptr<ServerProcess> Studio(const TempDir& dir) {
  return std::make_unique<ServerProcess>(
      std::vector<std::string>{ASBUILT_CLI, "studio", dir.Sub("a"), "--listen", "127.0.0.1:0"},
      dir.Sub("studio.err"));
}

httplib::Client Client(const ServerProcess& server) {
  const std::string& address = server.address();
  const auto colon = address.rfind(':');
  httplib::Client client(address.substr(0, colon), std::stoi(address.substr(colon + 1)));
  client.set_read_timeout(120, 0);
  return client;
}

TEST(StudioFresh, ACliWriteBesideTheStudioChangesWhatItServes) {
  TempDir dir;
  const auto made =
      testing::SimulateScan(dir, {.scene = ASBUILT_STUDIO_SCENE, .visitors = {"normals"}});
  ASSERT_EQ(made.exit_code, 0) << made.err;
  auto studio = Studio(dir);
  auto client = Client(*studio);
  // A normals tile of the deepest zoom on the pipe, and a normals view towards it: each asked
  // twice, the second answered from the caches.
  const PixelPos on_pipe =
      web_map::PixelAt(3, {110 * std::numbers::pi / 180, std::numbers::pi / 2});
  const std::string tile = "/api/tiles/0/normals/3/" +
                           std::to_string(static_cast<int>(on_pipe.x) / 256) + "/" +
                           std::to_string(static_cast<int>(on_pipe.y) / 256) + ".png";
  const std::string view = "/api/view?scan=0&yaw=80&pitch=5&fov=60&size=200x150&kind=normals";
  const auto tile_before = client.Get(tile.c_str());
  const auto view_before = client.Get(view.c_str());
  ASSERT_EQ(tile_before->status, 200) << tile_before->body;
  ASSERT_EQ(view_before->status, 200) << view_before->body;
  EXPECT_TRUE(client.Get(tile.c_str())->body == tile_before->body);
  EXPECT_TRUE(client.Get(view.c_str())->body == view_before->body);

  // Another process rewrites the layer (another window) while the studio runs.
  const auto normals = Cli({"normals", dir.Sub("a"), "--window", "7", "-q"});
  ASSERT_EQ(normals.exit_code, 0) << normals.err;
  const auto tile_after = client.Get(tile.c_str());
  const auto view_after = client.Get(view.c_str());
  ASSERT_EQ(tile_after->status, 200);
  ASSERT_EQ(view_after->status, 200);
  EXPECT_TRUE(tile_after->body != tile_before->body) << "the tile cached before the write";
  EXPECT_TRUE(view_after->body != view_before->body) << "the cells cached before the write";
  ASSERT_EQ(Cli({"view", dir.Sub("a"), "--scan", "0", "--yaw", "80", "--pitch", "5", "--fov", "60",
                 "--size", "200x150", "--kind", "normals", "--stretch-tiles", "256", "-o",
                 dir.Sub("view.png")})
                .exit_code,
            0);
  EXPECT_TRUE(view_after->body == ReadFile(dir.Sub("view.png")));
  auto afresh = Studio(dir);
  EXPECT_TRUE(Client(*afresh).Get(tile.c_str())->body == tile_after->body);
}

}  // namespace
}  // namespace asbuilt
