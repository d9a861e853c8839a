// LatticeSink: column-major points (PTX) close each band at its last cell, and the band's commit
// holds the ledger's resume mark (the reading position after it, the next column, the running
// statistics) until the last band publishes the scan; indexed points that go back a band are bad
// input; bands no point reached are still committed, so the scan is published.
#include "engine/ingest/pipeline/lattice_sink.hpp"

#include <gtest/gtest.h>
#include <oneapi/tbb/task_arena.h>

#include "engine/ingest/pipeline/ingest_ledger.hpp"
#include "storage/archive_meta.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

constexpr std::array<double, 16> kIdentity = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

// A lattice of 6 columns x 4 rows in tiles of 2, the scan's commits through a real store.
struct Fixture {
  testing::TempDir dir;
  std::unique_ptr<TileStore> store = std::move(OpenArchive(dir.Sub("a"), {.create = true}).value());
  TileWriter writer{*store, WriterOptions{}};
  SourceProgress progress;
  tbb::task_arena arena{2};

  ScanInfo Scan() const {
    ScanInfo scan;
    scan.id = 0;
    scan.name = "s-0";
    scan.columns = 6;
    scan.rows = 4;
    scan.tile_size = 2;
    scan.structured = true;
    scan.pose = kIdentity;
    return scan;
  }
  BandSinkSettings Settings() const {
    BandSinkSettings settings;
    settings.cut = {0, 2, 1e-3, kIdentity, true, {}};
    settings.name = "s.ptx";
    return settings;
  }
  SourceProgress Ledger() {
    auto record = ReadSourceProgress(*store, progress.path);
    EXPECT_TRUE(record.ok() && record->has_value());
    return record.ok() && *record ? **record : SourceProgress{};
  }
};

// Points first..first+n of the lattice in column-major order, each cell's point at (1, column,
// row + 1) m, every third one a no-return.
PointBatch ColumnMajor(std::uint64_t first, std::size_t n, std::uint64_t end_offset) {
  PointBatch b;
  b.first_index = first;
  b.end_offset = end_offset;
  b.end_line = end_offset / 10;
  b.first_line = 1;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t index = first + i;
    b.valid.push_back(index % 3 != 2);
    b.q.insert(b.q.end(), {1000, static_cast<std::int64_t>(index / 4) * 1000,
                           static_cast<std::int64_t>(index % 4 + 1) * 1000});
    b.levels.push_back(static_cast<std::uint16_t>(index));
    b.rgb.insert(b.rgb.end(), {0, 0, 0});
  }
  return b;
}

LatticeLayout IndexedColumnBands() {
  LatticeLayout layout;
  layout.order = Lattice::kIndexed;
  layout.placement = Placement::kColumnBands;
  return layout;
}

Status FinishAndCommitAll(LatticeSink& sink, std::vector<BandUnit>& closed) {
  for (BandUnit& unit : closed) {
    ASBUILT_RETURN_IF_ERROR(sink.Finish(unit));
    ASBUILT_RETURN_IF_ERROR(sink.Commit(unit));
  }
  closed.clear();
  return Status::Ok();
}

TEST(LatticeSink, ColumnMajorBandsCloseAtTheirLastCellWithTheResumeMark) {
  Fixture f;
  f.progress.path = "/s.ptx";
  ScanWriterSettings writer_settings;
  writer_settings.resumable = PtxHeader{};
  writer_settings.last_in_file = false;
  ScanWriter writer(writer_settings, f.progress, f.writer);
  LatticeLayout layout;
  layout.order = Lattice::kColumnMajor;
  layout.placement = Placement::kColumnBands;
  layout.resumable = true;
  LatticeSink sink(f.Settings(), f.Scan(), std::move(layout), CloudFrame{}, {}, {}, writer, f.arena,
                   nullptr, nullptr);
  // Bands of 2 columns = 8 points: the first batch fills band 0 exactly.
  std::vector<BandUnit> closed;
  PointBatch first = ColumnMajor(0, 8, 800);
  ASSERT_TRUE(sink.Place(first, closed).ok());
  ASSERT_EQ(closed.size(), 1u);
  ASSERT_TRUE(closed[0].mark.has_value());
  EXPECT_EQ(closed[0].mark->offset, 800u);
  EXPECT_EQ(closed[0].mark->line, 80u);
  EXPECT_EQ(closed[0].mark->next_column, 2u);
  ASSERT_TRUE(FinishAndCommitAll(sink, closed).ok());
  ASSERT_TRUE(f.writer.Flush().ok());
  SourceProgress record = f.Ledger();
  EXPECT_TRUE(record.in_scan);
  EXPECT_EQ(record.offset, 800u);
  EXPECT_EQ(record.next_column, 2u);
  EXPECT_EQ(record.stats.points, 6u);  // 8 cells, 2 no-returns
  EXPECT_EQ(record.stats.no_return, 2u);
  EXPECT_FALSE(sink.published());

  // The rest in two batches: the second band closes inside neither, the third at the end.
  PointBatch second = ColumnMajor(8, 12, 2000);
  ASSERT_TRUE(sink.Place(second, closed).ok());
  ASSERT_EQ(closed.size(), 1u);  // band 1 (points 8..15); band 2 is still open
  EXPECT_EQ(closed[0].mark->offset, 2000u);
  ASSERT_TRUE(FinishAndCommitAll(sink, closed).ok());
  PointBatch third = ColumnMajor(20, 4, 2400);
  ASSERT_TRUE(sink.Place(third, closed).ok());
  ASSERT_EQ(closed.size(), 1u);
  ASSERT_TRUE(FinishAndCommitAll(sink, closed).ok());
  ASSERT_TRUE(sink.Close().ok());  // nothing left open
  ASSERT_TRUE(f.writer.Flush().ok());
  EXPECT_TRUE(sink.published());
  EXPECT_EQ(sink.points_committed(), 16u);
  record = f.Ledger();
  EXPECT_FALSE(record.in_scan);
  EXPECT_EQ(record.scans, (std::vector<std::uint32_t>{0}));
  EXPECT_EQ(record.next_column, 0u);  // a published scan leaves no running state
  const auto scans = ReadScans(*f.store);
  ASSERT_TRUE(scans.ok());
  ASSERT_EQ(scans->size(), 1u);
  EXPECT_EQ((*scans)[0].stats.points, 16u);
  EXPECT_EQ((*scans)[0].stats.no_return, 8u);
}

TEST(LatticeSink, IndexedColumnBandsRefuseAPointOfAClosedBandAndCommitTheBandsNoPointReached) {
  Fixture f;
  f.progress.path = "/s.e57";
  ScanWriter writer(ScanWriterSettings{}, f.progress, f.writer);
  LatticeSink sink(f.Settings(), f.Scan(), IndexedColumnBands(), CloudFrame{}, {}, {}, writer,
                   f.arena, nullptr, nullptr);
  PointBatch b;
  auto add = [&](std::uint32_t column, std::uint32_t row) {
    b.valid.push_back(1);
    b.grid_column.push_back(column);
    b.grid_row.push_back(row);
    b.q.insert(b.q.end(), {1000, column * 1000, (row + 1) * 1000});
    b.levels.push_back(1);
  };
  add(1, 0);
  add(0, 3);
  add(2, 1);  // closes band 0
  std::vector<BandUnit> closed;
  ASSERT_TRUE(sink.Place(b, closed).ok());
  EXPECT_EQ(closed.size(), 1u);
  ASSERT_TRUE(FinishAndCommitAll(sink, closed).ok());
  // Band 2 (columns 4, 5) gets no point; Close commits bands 1 and 2 and publishes the scan.
  ASSERT_TRUE(sink.Close().ok());
  ASSERT_TRUE(f.writer.Flush().ok());
  EXPECT_TRUE(sink.published());
  EXPECT_EQ(sink.scan().stats.points, 3u);
  EXPECT_EQ(sink.scan().stats.no_return, 21u);
  EXPECT_EQ(sink.input_points(), 3u);

  LatticeSink late(f.Settings(), f.Scan(), IndexedColumnBands(), CloudFrame{}, {}, {}, writer,
                   f.arena, nullptr, nullptr);
  PointBatch back;
  std::swap(back, b);
  back.grid_column = {3, 0, 0};  // column 0 after band 1 was opened
  const Status status = late.Place(back, closed);
  EXPECT_EQ(status.code(), StatusCode::kBadInput);
  EXPECT_NE(status.message().find("s.ptx: the cells came in another order"), std::string::npos)
      << status.message();
}

}  // namespace
}  // namespace asbuilt
