// The studio's stored overview and mesh blocks on the simulated pipe rack: ingest stores the
// reflectance overview and the studio answers its tiles from it; `GET /api/mesh` is the mesh
// `asbuilt export-mesh --rect --frame world` writes.
#include <gtest/gtest.h>
#include <httplib.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/imaging/stored_overview.hpp"
#include "storage/archive_meta.hpp"
#include "tests/support/server_process.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::ServerProcess;
using testing::TempDir;

struct OffMesh {
  std::vector<std::array<double, 3>> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

OffMesh ReadOff(const std::string& path) {
  std::ifstream in(path);
  OffMesh mesh;
  std::string line;
  std::getline(in, line);  // OFF
  std::size_t v = 0, f = 0;
  while (std::getline(in, line) && (line.empty() || line[0] == '#')) {
  }
  std::istringstream(line) >> v >> f;
  mesh.vertices.resize(v);
  for (auto& p : mesh.vertices)
    in >> p[0] >> p[1] >> p[2];
  mesh.triangles.resize(f);
  for (auto& t : mesh.triangles) {
    int n = 0;
    in >> n >> t[0] >> t[1] >> t[2];
  }
  return mesh;
}

class StudioMesh : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const auto made =
        testing::SimulateScan(*dir_, {.scene = ASBUILT_STUDIO_SCENE, .visitors = {"mesh"}});
    ASSERT_EQ(made.exit_code, 0) << made.err;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::unique_ptr<ServerProcess> Studio() {
    return std::make_unique<ServerProcess>(
        std::vector<std::string>{ASBUILT_CLI, "studio", dir_->Sub("a"), "--listen", "127.0.0.1:0"},
        dir_->Sub("studio.err"));
  }
  static httplib::Client Client(const ServerProcess& server) {
    const std::string& address = server.address();
    const auto colon = address.rfind(':');
    httplib::Client client(address.substr(0, colon), std::stoi(address.substr(colon + 1)));
    client.set_read_timeout(120, 0);
    return client;
  }
  static TempDir* dir_;
};

TempDir* StudioMesh::dir_ = nullptr;

TEST_F(StudioMesh, IngestStoresTheReflectanceOverviewAndTheStudioAnswersItsTiles) {
  auto store = std::move(OpenArchive(dir_->Sub("a"), {.read_only = true}).value());
  const ScanInfo scan = std::move(ReadScans(*store).value()).front();
  const auto shading = StoredOverviewShading(*store, scan, ImageKind::kReflectance);
  ASSERT_TRUE(shading.ok() && shading->has_value());
  const auto server = Studio();
  auto client = Client(*server);
  int compared = 0;
  for (std::uint32_t x = 0; x < 4; ++x)
    for (std::uint32_t y = 0; y < 4; ++y) {
      const auto stored = StoredOverviewTile(*store, scan, **shading, 2, x, y);
      ASSERT_TRUE(stored.ok() && stored->has_value());
      const auto got = client.Get("/api/tiles/0/reflectance/2/" + std::to_string(x) + "/" +
                                  std::to_string(y) + ".png");
      ASSERT_TRUE(got);
      if ((*stored)->empty()) {
        EXPECT_EQ(got->status, 404);
        continue;
      }
      ASSERT_EQ(got->status, 200);
      EXPECT_EQ(got->body, std::string((*stored)->begin(), (*stored)->end()));
      ++compared;
    }
  EXPECT_GT(compared, 0);
  // `--no-overview` stores none; `tiles --overview` stores it afterwards, and other kinds too.
  const auto again = Cli({"ingest", dir_->Sub("b"), dir_->Sub("s.ptx"), "--no-overview"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  {
    auto b = std::move(OpenArchive(dir_->Sub("b"), {.read_only = true}).value());
    EXPECT_FALSE(StoredOverviewShading(*b, scan, ImageKind::kReflectance)->has_value());
  }
  const auto tiles =
      Cli({"tiles", dir_->Sub("b"), "--scan", "0", "--overview", "--kinds", "reflectance,range"});
  ASSERT_EQ(tiles.exit_code, 0) << tiles.err;
  EXPECT_NE(tiles.err.find("range: zoom 0..3"), std::string::npos) << tiles.err;
  auto b = std::move(OpenArchive(dir_->Sub("b"), {.read_only = true}).value());
  EXPECT_TRUE(StoredOverviewShading(*b, scan, ImageKind::kReflectance)->has_value());
  EXPECT_TRUE(StoredOverviewShading(*b, scan, ImageKind::kRange)->has_value());
  EXPECT_NE(Cli({"tiles", dir_->Sub("b"), "--scan", "0"}).exit_code,
            0);  // neither -o nor --overview
}

TEST_F(StudioMesh, AMeshBlockIsTheMeshExportMeshWritesForItsRectangle) {
  const std::string rect = "600,200,664,264";
  const auto exported = Cli({"export-mesh", dir_->Sub("a"), "--scan", "0", "--rect", rect,
                             "--frame", "world", "-o", dir_->Sub("m.off")});
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  const OffMesh expected = ReadOff(dir_->Sub("m.off"));
  ASSERT_GT(expected.triangles.size(), 1000u);
  const auto server = Studio();
  auto client = Client(*server);
  const auto got = client.Get("/api/mesh?scan=0&rect=" + rect);
  ASSERT_TRUE(got);
  ASSERT_EQ(got->status, 200) << got->body;
  const std::string& b = got->body;
  std::uint32_t head[4];
  double origin[3];
  ASSERT_GE(b.size(), 40u);
  std::memcpy(head, b.data(), 16);
  std::memcpy(origin, b.data() + 16, 24);
  EXPECT_EQ(head[0], 0x534d5341u);  // "ASMS"
  ASSERT_EQ(head[1], expected.vertices.size());
  ASSERT_EQ(head[2], expected.triangles.size());
  const std::size_t nv = head[1], nt = head[2];
  ASSERT_EQ(b.size(), 40 + nv * 13 + nt * 12);
  for (std::size_t i = 0; i < nv; ++i) {
    float xyz[3];
    std::memcpy(xyz, b.data() + 40 + i * 12, 12);
    for (int a = 0; a < 3; ++a)
      ASSERT_NEAR(origin[a] + xyz[a], expected.vertices[i][a], 1e-4) << "vertex " << i;
  }
  std::vector<std::array<std::uint32_t, 3>> triangles(nt);
  std::memcpy(triangles.data(), b.data() + 40 + nv * 13, nt * 12);
  EXPECT_EQ(triangles, expected.triangles);
  // Bad rectangles and a block over its triangle budget are refused, each with its status.
  EXPECT_EQ(client.Get("/api/mesh?scan=0&rect=5,5,5,9")->status, 400);
  EXPECT_EQ(client.Get("/api/mesh?scan=0&rect=0,0,99999,10")->status, 400);
  EXPECT_EQ(client.Get("/api/mesh?scan=0")->status, 400);
  EXPECT_EQ(client.Get("/api/mesh?scan=0&rect=" + rect + "&max_triangles=10")->status, 413);
  EXPECT_EQ(client.Get("/api/mesh?scan=0&rect=" + rect + "&layer=nomesh")->status, 404);
}

}  // namespace
}  // namespace asbuilt
