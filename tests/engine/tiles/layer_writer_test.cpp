#include "engine/tiles/layer_writer.hpp"

#include <gtest/gtest.h>

#include <atomic>

#include "engine/tiles/scan_reader.hpp"
#include "storage/layer_tile.hpp"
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

// A value tile for `tile` of `layer` with one float per point of that point tile.
std::vector<std::uint8_t> ValueBlob(const testing::ScanArchive& archive, std::uint16_t layer,
                                    TileCoord tile, float value, std::uint64_t& points) {
  auto reader = std::move(ScanReader::Open(*archive.store, archive.scan, {}).value());
  const PointTile decoded = *reader->ReadPoints(tile).value();
  LayerTile out;
  out.header = {
      {archive.scan.id, layer, tile.row, tile.col}, decoded.header.width, decoded.header.height};
  out.count = static_cast<std::uint32_t>(decoded.size());
  out.channels.push_back({"v", 1, std::vector<float>(decoded.size(), value)});
  points = decoded.size();
  return EncodeLayerTile(out).value();
}

Status PutTile(LayerWriter& writer, const testing::ScanArchive& archive, TileCoord tile,
               float value) {
  std::uint64_t points = 0;
  std::vector<std::vector<std::uint8_t>> blobs;
  blobs.push_back(ValueBlob(archive, writer.outputs()[0].layer.id, tile, value, points));
  return writer.Put(tile, std::move(blobs), points);
}

bool Complete(const testing::ScanArchive& archive, const std::string& producer) {
  auto snapshot = std::move(archive.store->Snapshot().value());
  return LayerComplete(snapshot, archive.scan, "values", producer).value();
}

std::size_t Done(const LayerWriter& writer) {
  const auto done = writer.DoneTiles().value();
  return static_cast<std::size_t>(std::count(done.begin(), done.end(), true));
}

TEST(LayerWriter, ANewLayerIsAllocatedAndCompleteOnlyAfterFinish) {
  TempDir dir;
  const auto archive = SmallArchive(dir);
  std::atomic<std::uint64_t> committed_tiles{0}, committed_points{0};
  LayerWriterOptions options;
  options.committed = [&](std::uint64_t tiles, std::uint64_t points) {
    committed_tiles += tiles;
    committed_points += points;
  };
  auto writer =
      std::move(LayerWriter::Begin(*archive.store, archive.scan,
                                   {{"values", LayerKind::kValues, "test", "a=1"}}, options)
                    .value());
  ASSERT_EQ(writer->outputs().size(), 1u);
  EXPECT_GE(writer->outputs()[0].layer.id, kFirstCustomLayer);
  EXPECT_TRUE(writer->outputs()[0].started_over);
  EXPECT_FALSE(writer->outputs()[0].had_previous);
  for (std::uint16_t c = 0; c < 3; ++c)
    ASSERT_TRUE(PutTile(*writer, archive, {0, c}, 1.0f).ok());
  ASSERT_TRUE(writer->Flush().ok());
  EXPECT_EQ(committed_tiles.load(), 3u);
  EXPECT_EQ(committed_points.load(), 16u * 16 + 16 * 16 + 8 * 16) << "tile columns of 16, 16 and 8";
  EXPECT_FALSE(Complete(archive, "test"));
  ASSERT_TRUE(writer->Finish().ok());
  EXPECT_TRUE(Complete(archive, "test"));
  EXPECT_FALSE(Complete(archive, "another producer"));
}

TEST(LayerWriter, TheSameJobResumesWithItsTilesAndAnotherStartsOverWithoutThem) {
  TempDir dir;
  const auto archive = SmallArchive(dir);
  const LayerJob job{"values", LayerKind::kValues, "test", "a=1"};
  {
    auto writer = std::move(LayerWriter::Begin(*archive.store, archive.scan, {job}, {}).value());
    ASSERT_TRUE(PutTile(*writer, archive, {0, 0}, 1.0f).ok());
    ASSERT_TRUE(PutTile(*writer, archive, {1, 2}, 1.0f).ok());
    ASSERT_TRUE(writer->Flush().ok());  // interrupted: never finished
  }
  {
    auto writer = std::move(LayerWriter::Begin(*archive.store, archive.scan, {job}, {}).value());
    EXPECT_FALSE(writer->outputs()[0].started_over);
    EXPECT_TRUE(writer->outputs()[0].had_previous);
    EXPECT_FALSE(writer->outputs()[0].complete);
    const auto done = writer->DoneTiles().value();
    EXPECT_TRUE(done[0]);
    EXPECT_TRUE(done[1 * 3 + 2]);
    EXPECT_EQ(Done(*writer), 2u);
    ASSERT_TRUE(writer->Finish().ok());
  }
  EXPECT_TRUE(Complete(archive, "test"));
  LayerJob other = job;
  other.parameters = "a=2";
  auto writer = std::move(LayerWriter::Begin(*archive.store, archive.scan, {other}, {}).value());
  EXPECT_TRUE(writer->outputs()[0].started_over);
  EXPECT_TRUE(writer->outputs()[0].had_previous);
  EXPECT_EQ(Done(*writer), 0u) << "the other job's tiles are gone";
  EXPECT_FALSE(Complete(archive, "test")) << "no complete record over another job's tiles";
}

TEST(LayerWriter, StartOverDeletesTheTilesOfTheSameJobToo) {
  TempDir dir;
  const auto archive = SmallArchive(dir);
  const LayerJob job{"values", LayerKind::kValues, "test", "a=1"};
  {
    auto writer = std::move(LayerWriter::Begin(*archive.store, archive.scan, {job}, {}).value());
    ASSERT_TRUE(PutTile(*writer, archive, {0, 0}, 1.0f).ok());
    ASSERT_TRUE(writer->Finish().ok());
  }
  LayerWriterOptions options;
  options.resume = LayerResume::kStartOver;
  auto writer = std::move(LayerWriter::Begin(*archive.store, archive.scan, {job}, options).value());
  EXPECT_TRUE(writer->outputs()[0].started_over);
  EXPECT_EQ(Done(*writer), 0u);
  EXPECT_FALSE(Complete(archive, "test"));
}

TEST(LayerWriter, RefusesThePointsLayerARepeatedNameAndAnExistingLayerOfAnotherKind) {
  TempDir dir;
  const auto archive = SmallArchive(dir);
  const auto points = LayerWriter::Begin(*archive.store, archive.scan,
                                         {{"points", LayerKind::kValues, "t", ""}}, {});
  EXPECT_EQ(points.status().code(), StatusCode::kInvalidArgument);
  const auto twice = LayerWriter::Begin(
      *archive.store, archive.scan,
      {{"a", LayerKind::kValues, "t", ""}, {"a", LayerKind::kMesh, "t", ""}}, {});
  EXPECT_EQ(twice.status().code(), StatusCode::kInvalidArgument);
  {
    auto writer = std::move(LayerWriter::Begin(*archive.store, archive.scan,
                                               {{"values", LayerKind::kValues, "t", ""}}, {})
                                .value());
    ASSERT_TRUE(writer->Finish().ok());
  }
  const auto kind =
      LayerWriter::Begin(*archive.store, archive.scan, {{"values", LayerKind::kMesh, "t", ""}}, {});
  ASSERT_FALSE(kind.ok());
  EXPECT_EQ(kind.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(kind.status().message().find("is not a mesh layer"), std::string::npos);
}

}  // namespace
}  // namespace asbuilt
