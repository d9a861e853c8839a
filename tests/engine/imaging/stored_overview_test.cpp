// The stored overview (engine/imaging/stored_overview.hpp): its tiles are the on-demand tiles,
// read instead of rendered while what they show is unchanged, and rendered again once it changed.
#include "engine/imaging/stored_overview.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <regex>

#include "engine/archive/archive_verify.hpp"
#include "engine/imaging/image_pyramid.hpp"
#include "engine/imaging/pyramid_tile.hpp"
#include "engine/imaging/shading_choice.hpp"
#include "engine/tiles/layer_writer.hpp"
#include "engine/tiles/scan_reader.hpp"
#include "index/projection.hpp"
#include "index/tile_grid.hpp"
#include "storage/layer_tile.hpp"
#include "storage/overview_blob.hpp"
#include "tests/support/scan_archive.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

struct TileId {
  int zoom;
  std::uint32_t x, y;
};

// Every tile of zooms 0..max_zoom over the whole sphere (tiles beyond the scan included: they
// must be none in both).
std::vector<TileId> TilesTo(int max_zoom) {
  std::vector<TileId> tiles;
  for (int z = 0; z <= max_zoom; ++z)
    for (std::uint32_t x = 0; x < (1u << z); ++x)
      for (std::uint32_t y = 0; y < (1u << z); ++y)
        tiles.push_back({z, x, y});
  return tiles;
}

Result<std::optional<std::vector<std::uint8_t>>> Rendered(const TileStore& store,
                                                          const ScanInfo& scan,
                                                          const Shading& shading, TileId t,
                                                          bool stored) {
  PyramidTileRequest request;
  request.zoom = t.zoom;
  request.x = t.x;
  request.y = t.y;
  request.stored_overview = stored;
  return RenderPyramidTile(store, scan, shading, request);
}

// A 1024 × 512 scan round the sphere: its pyramid's native zoom is 2, and its overview zooms 0..2.
testing::ScanArchive MakeArchive(const testing::TempDir& dir) {
  testing::PtxScanSpec spec;
  spec.columns = 1024;
  spec.rows = 512;
  spec.colour = true;
  auto archive = testing::MakeScanArchive(dir.path().string(), spec, 64);
  EXPECT_TRUE(archive.ok()) << archive.status().ToString();
  return std::move(archive).value();
}

TEST(StoredOverview, TilesAreTheOnDemandTilesReadInsteadOfRenderedWhileTheScanIsUnchanged) {
  const testing::TempDir dir;
  testing::ScanArchive a = MakeArchive(dir);
  TileStore& store = *a.store;
  for (const ImageKind kind : {ImageKind::kReflectance, ImageKind::kColour}) {
    const auto written = WriteStoredOverview(store, a.scan, kind, {});
    ASSERT_TRUE(written.ok()) << written.status().ToString();
    EXPECT_EQ(written->max_zoom, 2);
    EXPECT_GT(written->tiles, 0u);
    // The studio's shading: the same stretch of the same tiles.
    const auto shading =
        ComputeShading(store, a.scan, kind, std::nullopt, 0, kOverviewStretchTiles);
    ASSERT_TRUE(shading.ok());
    EXPECT_EQ(shading->lo, written->shading.lo);
    EXPECT_EQ(shading->hi, written->shading.hi);
    // ... which the head keeps, so a viewer need not compute it.
    const auto kept = StoredOverviewShading(store, a.scan, kind);
    ASSERT_TRUE(kept.ok() && kept->has_value());
    EXPECT_EQ((*kept)->kind, kind);
    EXPECT_EQ((*kept)->lo, shading->lo);
    EXPECT_EQ((*kept)->hi, shading->hi);
    std::uint64_t with_return = 0;
    for (const TileId t : TilesTo(2)) {
      const auto fresh = Rendered(store, a.scan, *shading, t, false);
      const auto stored = StoredOverviewTile(store, a.scan, *shading, t.zoom, t.x, t.y);
      ASSERT_TRUE(fresh.ok() && stored.ok()) << fresh.status().ToString();
      ASSERT_TRUE(stored->has_value()) << t.zoom << "/" << t.x << "/" << t.y;
      // Byte for byte the tile rendered now, and none where no pixel has a return.
      EXPECT_EQ(fresh->has_value(), !(*stored)->empty()) << t.zoom << "/" << t.x << "/" << t.y;
      if (fresh->has_value()) {
        EXPECT_EQ(**fresh, **stored) << t.zoom << "/" << t.x << "/" << t.y;
        ++with_return;
      }
    }
    EXPECT_EQ(with_return, written->tiles);
  }
  const auto shading = ComputeShading(store, a.scan, ImageKind::kReflectance, std::nullopt, 0,
                                      kOverviewStretchTiles);
  ASSERT_TRUE(shading.ok());
  // Read, not rendered: a tile put in its place is what the pyramid answers.
  const TileId t{1, 0, 0};
  const auto fresh = Rendered(store, a.scan, *shading, t, false);
  ASSERT_TRUE(fresh.ok() && fresh->has_value());
  const std::vector<std::uint8_t> marker{'m', 'a', 'r', 'k'};
  WriteBatch batch;
  PutOverviewTile(batch, a.scan.id, static_cast<std::uint8_t>(ImageKind::kReflectance), 1, 0, 0,
                  marker);
  ASSERT_TRUE(store.Apply(batch).ok());
  const auto read = Rendered(store, a.scan, *shading, t, true);
  ASSERT_TRUE(read.ok() && read->has_value());
  EXPECT_EQ(**read, marker);
  // Checksummed as every stored value: verify names a value that does not decode.
  {
    const auto clean = VerifyArchive(store);
    ASSERT_TRUE(clean.ok());
    EXPECT_TRUE(clean->ok());
    WriteBatch bad;
    bad.Put(Db::kMeta, OverviewTileKey(a.scan.id, 0, 1, 1, 0), std::vector<std::uint8_t>(30, 7));
    ASSERT_TRUE(store.Apply(bad).ok());
    const auto damaged = VerifyArchive(store);
    ASSERT_TRUE(damaged.ok());
    ASSERT_EQ(damaged->meta_problems.size(), 1u);
    EXPECT_NE(damaged->meta_problems[0].find("overview of scan " + std::to_string(a.scan.id) +
                                             " kind 0 tile 1/1/0"),
              std::string::npos)
        << damaged->meta_problems[0];
    EXPECT_EQ(StoredOverviewTile(store, a.scan, *shading, 1, 1, 0).status().code(),
              StatusCode::kCorruption);
  }
  // Rendered where the overview does not answer: another shading, bilinear sampling, a zoom it
  // does not hold, a scan whose points changed (a re-ingest changes its statistics).
  Shading other = *shading;
  other.hi += 0.5;
  EXPECT_FALSE(StoredOverviewTile(store, a.scan, other, 1, 0, 0)->has_value());
  PyramidTileRequest bilinear;
  bilinear.zoom = 1;
  bilinear.sampling = Sampling::kBilinear;
  const auto blended = RenderPyramidTile(store, a.scan, *shading, bilinear);
  ASSERT_TRUE(blended.ok() && blended->has_value());
  EXPECT_NE(**blended, marker);
  EXPECT_FALSE(StoredOverviewTile(store, a.scan, *shading, 3, 0, 0)->has_value());
  ScanInfo reingested = a.scan;
  reingested.stats.points -= 1;
  EXPECT_FALSE(StoredOverviewTile(store, reingested, *shading, 1, 0, 0)->has_value());
  EXPECT_FALSE(StoredOverviewShading(store, reingested, ImageKind::kReflectance)->has_value());
  const auto again = Rendered(store, reingested, *shading, t, true);
  ASSERT_TRUE(again.ok() && again->has_value());
  EXPECT_EQ(**again, **fresh);
  // A head of a newer format is not read; nor is anything once the scan's overviews are gone.
  ASSERT_TRUE(DeleteOverviews(store, a.scan.id).ok());
  EXPECT_FALSE(StoredOverviewTile(store, a.scan, *shading, 1, 0, 0)->has_value());
  WriteBatch newer;
  const std::string head = "asbuilt-overview 2\nkind reflectance\n";
  PutOverviewHead(newer, a.scan.id, static_cast<std::uint8_t>(ImageKind::kReflectance),
                  {reinterpret_cast<const std::uint8_t*>(head.data()), head.size()});
  ASSERT_TRUE(store.Apply(newer).ok());
  EXPECT_FALSE(StoredOverviewTile(store, a.scan, *shading, 1, 0, 0)->has_value());
}

TEST(StoredOverview, ALayersOverviewHoldsWhileItsJobRecordIsTheOneItWasRenderedFrom) {
  const testing::TempDir dir;
  testing::ScanArchive a = MakeArchive(dir);
  TileStore& store = *a.store;
  // A `normals` layer written by job `parameters`: every point's normal up, its confidence 1/2,
  // finished or left incomplete.
  const auto run = [&](const std::string& parameters, bool finish) {
    LayerJob job{"normals", LayerKind::kValues, "test", parameters};
    auto writer = LayerWriter::Begin(store, a.scan, {job}, {});
    ASSERT_TRUE(writer.ok()) << writer.status().ToString();
    if (!finish) {
      ASSERT_TRUE((*writer)->Flush().ok());
      return;
    }
    auto reader = std::move(ScanReader::Open(store, a.scan, {}).value());
    const TileGrid grid =
        TileGrid::Create(a.scan.columns, a.scan.rows, a.scan.tile_size, a.scan.azimuth_wraps)
            .value();
    for (std::uint16_t row = 0; row < grid.tile_rows(); ++row)
      for (std::uint16_t col = 0; col < grid.tile_cols(); ++col) {
        const auto points = reader->ReadPoints({row, col});
        ASSERT_TRUE(points.ok());
        if (!points->has_value()) continue;
        const std::size_t n = (*points)->size();
        LayerTile out;
        out.header = {{a.scan.id, (*writer)->outputs()[0].layer.id, row, col},
                      (*points)->header.width,
                      (*points)->header.height};
        out.count = static_cast<std::uint32_t>(n);
        std::vector<float> normal(3 * n, 0.0f);
        for (std::size_t i = 0; i < n; ++i)
          normal[3 * i + 2] = 1;
        out.channels.push_back({"normal", 3, std::move(normal)});
        out.channels.push_back({"confidence", 1, std::vector<float>(n, 0.5f)});
        std::vector<std::vector<std::uint8_t>> blobs;
        blobs.push_back(EncodeLayerTile(out).value());
        ASSERT_TRUE((*writer)->Put({row, col}, std::move(blobs), n).ok());
      }
    ASSERT_TRUE((*writer)->Finish().ok());
  };
  // No layer: none to render.
  EXPECT_EQ(WriteStoredOverview(store, a.scan, ImageKind::kNormals, {}).status().code(),
            StatusCode::kNotFound);
  run("k=1", true);
  const auto written = WriteStoredOverview(store, a.scan, ImageKind::kNormals, {});
  ASSERT_TRUE(written.ok()) << written.status().ToString();
  EXPECT_GT(written->tiles, 0u);
  const auto stored = StoredOverviewTile(store, a.scan, written->shading, 0, 0, 0);
  ASSERT_TRUE(stored.ok() && stored->has_value());
  const auto fresh = Rendered(store, a.scan, written->shading, {0, 0, 0}, false);
  ASSERT_TRUE(fresh.ok() && fresh->has_value());
  EXPECT_EQ(**stored, **fresh);
  // The layer being rewritten by another job: not complete, so neither read nor written.
  run("k=2", false);
  EXPECT_FALSE(StoredOverviewTile(store, a.scan, written->shading, 0, 0, 0)->has_value());
  const auto refused = WriteStoredOverview(store, a.scan, ImageKind::kNormals, {});
  EXPECT_EQ(refused.status().code(), StatusCode::kBadInput);
  EXPECT_NE(refused.status().message().find("not complete"), std::string::npos);
  // Finished by that other job: another record, so the old overview no longer answers.
  run("k=2", true);
  EXPECT_FALSE(StoredOverviewTile(store, a.scan, written->shading, 0, 0, 0)->has_value());
  // The reflectance overview is another kind's and unaffected.
  ASSERT_TRUE(WriteStoredOverview(store, a.scan, ImageKind::kReflectance, {}).ok());
  EXPECT_TRUE(WriteStoredOverview(store, a.scan, ImageKind::kNormals, {}).ok());
  EXPECT_TRUE(StoredOverviewTile(store, a.scan, written->shading, 0, 0, 0)->has_value());
}

// Every render takes its shading from ChooseShading: the one given; else, for the overview's
// stretch, the current overview's head — read: a head rewritten with another lo is what it
// answers —; else the pass (other percentiles, every tile, no overview).
TEST(StoredOverview, ARendersShadingIsTheGivenOneElseTheCurrentOverviewsElseThePass) {
  const testing::TempDir dir;
  testing::ScanArchive a = MakeArchive(dir);
  TileStore& store = *a.store;
  const auto choose = [&](std::optional<Shading> given, std::optional<Percentiles> p,
                          std::uint32_t tiles) {
    auto chosen = ChooseShading(store, a.scan, ImageKind::kReflectance, given, p, 0, tiles);
    EXPECT_TRUE(chosen.ok()) << chosen.status().ToString();
    return chosen.ok() ? *chosen : Shading{};
  };
  const auto pass = [&](std::optional<Percentiles> p, std::uint32_t tiles) {
    return ComputeShading(store, a.scan, ImageKind::kReflectance, p, 0, tiles).value();
  };
  const Shading sampled = pass(std::nullopt, kOverviewStretchTiles);
  EXPECT_EQ(choose(std::nullopt, std::nullopt, kOverviewStretchTiles).lo, sampled.lo);  // none
  Shading given;
  given.lo = -7;
  given.hi = -0.5;
  EXPECT_EQ(choose(given, std::nullopt, kOverviewStretchTiles).lo, -7);
  ASSERT_TRUE(WriteStoredOverview(store, a.scan, ImageKind::kReflectance, {}).ok());
  const auto code = static_cast<std::uint8_t>(ImageKind::kReflectance);  // its overview key
  auto head = ReadOverviewHead(store.Snapshot().value(), a.scan.id, code).value();
  ASSERT_TRUE(head.has_value());
  char lo[64];
  std::snprintf(lo, sizeof lo, "\nlo %a\n", sampled.lo - 0.5);
  const std::string text =
      std::regex_replace(std::string(head->begin(), head->end()), std::regex("\nlo [^\n]*\n"), lo);
  ASSERT_NE(text, std::string(head->begin(), head->end()));
  WriteBatch batch;
  PutOverviewHead(batch, a.scan.id, code, std::vector<std::uint8_t>(text.begin(), text.end()));
  ASSERT_TRUE(store.Apply(batch).ok());
  EXPECT_EQ(choose(std::nullopt, std::nullopt, kOverviewStretchTiles).lo, sampled.lo - 0.5);
  EXPECT_EQ(choose(given, std::nullopt, kOverviewStretchTiles).lo, -7);
  EXPECT_EQ(choose(std::nullopt, Percentiles{2, 98}, kOverviewStretchTiles).lo,
            pass(Percentiles{2, 98}, kOverviewStretchTiles).lo);
  EXPECT_EQ(choose(std::nullopt, std::nullopt, 0).lo, pass(std::nullopt, 0).lo);
}

}  // namespace
}  // namespace asbuilt
