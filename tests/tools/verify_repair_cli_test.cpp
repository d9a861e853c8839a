// `asbuilt verify --repair`: a bad tile of a derived layer is recomputed by the visitor its job
// record names and comes back byte for byte; a bad tile of a scan's points is named, with the
// way back (ingest its source again), and left as it is.
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "storage/archive_meta.hpp"
#include "storage/tile_key.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::SimulateScan;
using testing::TempDir;

std::uint16_t LayerId(const TileStore& store, const std::string& name) {
  auto snapshot = store.Snapshot().value();
  for (const LayerInfo& layer : ReadLayers(snapshot).value())
    if (layer.name == name) return layer.id;
  ADD_FAILURE() << "no layer " << name;
  return 0;
}

// Every stored tile of scan 0's layer, by key (bytes as strings).
std::map<std::string, std::string> Tiles(const std::string& archive, const std::string& layer) {
  auto store = std::move(OpenArchive(archive, {.read_only = true}).value());
  const std::uint16_t id = LayerId(*store, layer);
  std::map<std::string, std::string> tiles;
  auto snapshot = store->Snapshot().value();
  const auto prefix = LayerKeyPrefix(0, id);
  EXPECT_TRUE(snapshot
                  .ForEach(Db::kTiles, prefix,
                           [&](auto key, auto value) {
                             tiles[std::string(key.begin(), key.end())] =
                                 std::string(value.begin(), value.end());
                             return Status::Ok();
                           })
                  .ok());
  return tiles;
}

const std::string kGarbage(64, '\x5a');

void Damage(const std::string& archive, const std::string& key) {
  auto store = std::move(OpenArchive(archive, {}).value());
  WriteBatch batch;
  batch.Put(Db::kTiles, std::string_view(key),
            std::vector<std::uint8_t>(kGarbage.begin(), kGarbage.end()));
  ASSERT_TRUE(store->Apply(batch).ok());
}

TEST(VerifyRepair, BadTilesOfDerivedLayersAreRecomputedAsTheyWere) {
  TempDir dir;
  ASSERT_EQ(SimulateScan(dir, {.scene = "pipe-rack",
                               .grid = "256x128",
                               .ingest = {"--tile", "32"},
                               .visitors = {"normals", "mesh"}})
                .exit_code,
            0);
  const std::string archive = dir.Sub("a");
  const auto normals = Tiles(archive, "normals");
  const auto mesh = Tiles(archive, "mesh");
  ASSERT_GT(normals.size(), 4u);
  ASSERT_GT(mesh.size(), 4u);
  const auto bad_normal = std::next(normals.begin(), 3)->first;
  const auto bad_mesh = std::next(mesh.begin(), 2)->first;
  Damage(archive, bad_normal);
  Damage(archive, bad_mesh);
  const auto found = Cli({"verify", archive, "--progress", "none"});
  EXPECT_EQ(found.exit_code, 3);
  EXPECT_NE(found.err.find("verify --repair"), std::string::npos) << found.err;
  const auto repaired = Cli({"verify", archive, "--repair", "--progress", "none"});
  EXPECT_EQ(repaired.exit_code, 0) << repaired.err;
  EXPECT_NE(repaired.err.find("layer 'normals': 1 tile(s) recomputed by normals"),
            std::string::npos)
      << repaired.err;
  EXPECT_NE(repaired.err.find("layer 'mesh': 1 tile(s) recomputed by mesh"), std::string::npos)
      << repaired.err;
  // Deterministic visitors: what comes back is what was written before the damage.
  EXPECT_EQ(Tiles(archive, "normals"), normals);
  EXPECT_EQ(Tiles(archive, "mesh"), mesh);
}

TEST(VerifyRepair, ABadPointsTileIsNamedWithItsSourceAndLeftAsItIs) {
  TempDir dir;
  ASSERT_EQ(SimulateScan(dir, {.scene = "pipe-rack", .grid = "256x128", .visitors = {"normals"}})
                .exit_code,
            0);
  const std::string archive = dir.Sub("a");
  const auto points = Tiles(archive, "points");
  ASSERT_FALSE(points.empty());
  Damage(archive, points.begin()->first);
  const auto repaired = Cli({"verify", archive, "--repair", "--progress", "none"});
  EXPECT_EQ(repaired.exit_code, 3);
  EXPECT_NE(repaired.err.find("not repaired: 1 bad tile(s) of scan 0 layer 'points'"),
            std::string::npos)
      << repaired.err;
  EXPECT_NE(repaired.err.find("s.ptx again with --replace"), std::string::npos) << repaired.err;
  // Nothing is deleted that is not recomputed: the damaged tile is still there, as it was.
  EXPECT_EQ(Tiles(archive, "points").begin()->second, kGarbage);
}

}  // namespace
}  // namespace asbuilt
