#include "engine/tiles/value_layer_pass.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <vector>

#include "engine/tiles/scan_reader.hpp"
#include "tests/support/scan_archive.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::TempDir;

testing::ScanArchive SmallArchive(const TempDir& dir) {
  testing::PtxScanSpec spec;
  spec.columns = 40;
  spec.rows = 30;
  spec.no_return_fraction = 0;
  return std::move(testing::MakeScanArchive(dir.path().string(), spec, 16).value());  // 3 x 2 tiles
}

// Each point's value: its tile's index times 1000 plus its index in the tile.
ValueLayerTiles Counting(std::vector<TileCoord>* computed, std::vector<TileCoord>* resumed) {
  ValueLayerTiles tiles;
  tiles.compute = [computed](TileCoord coord,
                             const PointTile& points) -> Result<std::vector<LayerChannel>> {
    computed->push_back(coord);
    std::vector<float> values(points.size());
    for (std::size_t i = 0; i < values.size(); ++i)
      values[i] = static_cast<float>((coord.row * 3 + coord.col) * 1000 + i);
    std::vector<LayerChannel> channels;
    channels.push_back({"v", 1, std::move(values)});
    return channels;
  };
  tiles.resumed = [resumed](TileCoord coord, const LayerTile& stored) -> Status {
    const auto& values = std::get<std::vector<float>>(stored.channels.at(0).values);
    if (values.at(1) != static_cast<float>((coord.row * 3 + coord.col) * 1000 + 1))
      return Status::Corruption("resumed tile holds other values");
    resumed->push_back(coord);
    return Status::Ok();
  };
  return tiles;
}

TEST(ValueLayerPass, WritesEveryTileAndAResumedRunComputesOnlyTheRest) {
  TempDir dir;
  const auto archive = SmallArchive(dir);
  const LayerJob job{"values", LayerKind::kValues, "test", "a=1"};
  std::vector<TileCoord> computed, resumed;
  std::atomic<bool> cancel{false};
  ValueLayerPassOptions options;
  options.task = "test";
  options.cancel = &cancel;
  options.progress = [&](std::uint64_t done, std::uint64_t) {
    if (done == 2) cancel = true;
  };
  const auto cut =
      WriteValueLayer(*archive.store, archive.scan, job, Counting(&computed, &resumed), options);
  EXPECT_EQ(cut.status().code(), StatusCode::kCancelled);
  EXPECT_EQ(cut.status().message(), "test: interrupted");
  EXPECT_EQ(computed.size(), 2u);
  cancel = false;
  options.progress = nullptr;
  computed.clear();
  const auto rest =
      WriteValueLayer(*archive.store, archive.scan, job, Counting(&computed, &resumed), options);
  ASSERT_TRUE(rest.ok()) << rest.status().ToString();
  EXPECT_EQ(rest->tiles, 6u);
  EXPECT_EQ(rest->tiles_resumed, 2u);
  EXPECT_EQ(resumed.size(), 2u);  // read back, not computed again
  EXPECT_EQ(computed.size(), 4u);
  EXPECT_EQ(rest->points, 40u * 30);
  auto reader = std::move(ScanReader::Open(*archive.store, archive.scan, {}).value());
  const auto layer = reader->RequireLayer("values", LayerKind::kValues);
  ASSERT_TRUE(layer.ok());
  const auto last = reader->ReadValues(*layer, {1, 2}, 8 * 14);
  ASSERT_TRUE(last.ok()) << last.status().ToString();
  EXPECT_EQ(std::get<std::vector<float>>(last->channels[0].values)[3], 5003.0f);
}

TEST(ValueLayerPass, AFailingTileStopsThePassAndKeepsTheTilesBefore) {
  TempDir dir;
  const auto archive = SmallArchive(dir);
  const LayerJob job{"values", LayerKind::kValues, "test", "a=1"};
  std::vector<TileCoord> computed, resumed;
  ValueLayerTiles failing = Counting(&computed, &resumed);
  const auto counting = failing.compute;
  failing.compute = [&](TileCoord coord,
                        const PointTile& points) -> Result<std::vector<LayerChannel>> {
    if (coord.row == 1 && coord.col == 0) return Status::InvalidArgument("tile 1,0 is bad");
    return counting(coord, points);
  };
  const auto failed = WriteValueLayer(*archive.store, archive.scan, job, failing, {});
  EXPECT_EQ(failed.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(computed.size(), 3u);  // the first tile row
  computed.clear();
  const auto rest =
      WriteValueLayer(*archive.store, archive.scan, job, Counting(&computed, &resumed), {});
  ASSERT_TRUE(rest.ok()) << rest.status().ToString();
  EXPECT_EQ(rest->tiles_resumed, 3u);
  EXPECT_EQ(computed.size(), 3u);
  // Another job's parameters start the layer over.
  computed.clear();
  const auto other =
      WriteValueLayer(*archive.store, archive.scan, {"values", LayerKind::kValues, "test", "a=2"},
                      Counting(&computed, &resumed), {});
  ASSERT_TRUE(other.ok());
  EXPECT_TRUE(other->started_over);
  EXPECT_EQ(other->tiles_resumed, 0u);
  EXPECT_EQ(computed.size(), 6u);
}

}  // namespace
}  // namespace asbuilt
