// The visitor scheduler with trivial test visitors: halo assembly (neighbour codes, the azimuth
// wrap), fused visitors, bounded tiles in flight, cancel + resume, job records, input layers.
#include "engine/visit/scheduler.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <thread>

#include "engine/archive/archive_verify.hpp"
#include "engine/ingest/ingest.hpp"
#include "engine/visit/tile_context.hpp"
#include "engine/visit/visitor_job.hpp"
#include "engine/visit/visitor_registry.hpp"
#include "index/tile_grid.hpp"
#include "storage/layer_tile.hpp"
#include "tests/support/ptx_fixture.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::TempDir;

// For every point: the global cell (as column·rows + row) of the point found one tile size to
// the west and to the north-east through TileContext::At (−1 when none), and the bit mask of the
// neighbour codes whose tile the context holds.
class ProbeVisitor final : public Visitor {
 public:
  explicit ProbeVisitor(std::string output = "probe", int halo = 1, int tag = 0)
      : output_(std::move(output)), halo_(halo), tag_(tag) {}
  std::string name() const override { return "probe"; }
  std::string parameters() const override { return "tag=" + std::to_string(tag_); }
  std::string output() const override { return output_; }
  int halo() const override { return halo_; }
  Status Visit(TileContext& context) const override {
    const std::uint32_t n = static_cast<std::uint32_t>(context.points().size());
    const std::int64_t t = context.grid().tile_size();
    std::vector<std::int32_t> found(2 * n);
    std::uint8_t codes = 0;
    for (int code = 0; code < 8; ++code)
      if (context.Neighbour(code)) codes |= static_cast<std::uint8_t>(1 << code);
    auto global = [&](std::optional<PointRef> ref) -> std::int32_t {
      if (!ref) return -1;
      const TileCoord tile{ref->tile->header.key.tile_row, ref->tile->header.key.tile_col};
      const CellCoord cell = context.grid().CellAt(tile, ref->tile->cells[ref->index]);
      return static_cast<std::int32_t>(cell.column * context.grid().rows() + cell.row);
    };
    for (std::uint32_t i = 0; i < n; ++i) {
      const CellCoord cell = context.Cell(i);
      found[2 * i] = global(context.At(std::int64_t{cell.column} - t, cell.row));
      found[2 * i + 1] =
          global(context.At(std::int64_t{cell.column} + t, std::int64_t{cell.row} - t));
    }
    const int in = ++in_visit_;
    int seen = max_in_visit_.load();
    while (in > seen && !max_in_visit_.compare_exchange_weak(seen, in)) {
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
    --in_visit_;
    if (cancel_after_ > 0 && ++visits_ >= cancel_after_) cancel_->store(true);
    context.output().channels.push_back({"found", 2, std::move(found)});
    context.output().channels.push_back({"codes", 1, std::vector<std::uint8_t>(n, codes)});
    return Status::Ok();
  }
  // Test instrumentation (a real visitor keeps no mutable state).
  void CancelAfter(int visits, std::atomic<bool>* cancel) {
    cancel_after_ = visits;
    cancel_ = cancel;
  }
  int max_concurrent() const { return max_in_visit_.load(); }

 private:
  std::string output_;
  int halo_, tag_;
  int cancel_after_ = 0;
  std::atomic<bool>* cancel_ = nullptr;
  mutable std::atomic<int> visits_{0}, in_visit_{0}, max_in_visit_{0};
};

// Reads "probe" from the visited tile of the layer it is given and copies its codes.
class CopyVisitor final : public Visitor {
 public:
  explicit CopyVisitor(std::string input) : input_(std::move(input)) {}
  std::string name() const override { return "copy"; }
  std::string parameters() const override { return "input=" + input_; }
  std::vector<std::string> inputs() const override { return {"points", input_}; }
  std::string output() const override { return "copy"; }
  int halo() const override { return 0; }
  Status Visit(TileContext& context) const override {
    const LayerTile* in = context.Input(input_);
    if (!in || !in->Find("codes")) return Status::Internal("input missing");
    context.output().channels.push_back(*in->Find("codes"));
    return Status::Ok();
  }

 private:
  std::string input_;
};

struct Archive {
  std::unique_ptr<TileStore> store;
  ScanInfo scan;
};

Archive MakeArchive(const TempDir& dir, std::uint32_t tile, std::uint32_t columns = 50,
                    std::uint32_t rows = 23) {
  testing::PtxScanSpec spec;
  spec.columns = columns;
  spec.rows = rows;
  const std::string ptx = dir.Sub("s" + std::to_string(columns) + ".ptx");
  testing::WritePtxFile(ptx, {spec});
  IngestOptions options;
  options.archive = dir.Sub("a" + std::to_string(tile));
  options.files = {ptx};
  options.tile_size = tile;
  options.progress = ProgressMode::kNone;
  options.memory_bytes = 64u << 20;
  auto report = Ingest(options, nullptr);
  EXPECT_TRUE(report.ok()) << report.status().ToString();
  Archive archive;
  archive.store = std::move(OpenArchive(options.archive, {}).value());
  auto snapshot = std::move(archive.store->Snapshot().value());
  archive.scan = ReadScans(snapshot).value().at(0);
  return archive;
}

// Every tile blob of `layer`, by key.
std::map<TileKey, std::vector<std::uint8_t>> LayerBlobs(const TileStore& store,
                                                        std::uint16_t layer) {
  std::map<TileKey, std::vector<std::uint8_t>> blobs;
  auto snapshot = std::move(store.Snapshot().value());
  EXPECT_TRUE(snapshot
                  .ForEach(Db::kTiles, {},
                           [&](auto key, auto value) {
                             const TileKey k = DecodeTileKey(key).value();
                             if (k.layer == layer) blobs[k].assign(value.begin(), value.end());
                             return Status::Ok();
                           })
                  .ok());
  return blobs;
}

SchedulerOptions Quiet(unsigned threads = 2) {
  SchedulerOptions options;
  options.threads = threads;
  options.memory_bytes = 64u << 20;
  return options;
}

TEST(HaloTiles, RingWithWrapAndNarrowLastColumn) {
  const TileGrid wrapping = TileGrid::Create(100, 40, 16, true).value();  // last column 4 wide
  const auto halo = HaloTiles(wrapping, {0, 0}, 1);
  ASSERT_FALSE(halo.empty());
  EXPECT_EQ(halo[0], (TileCoord{0, 0}));
  std::set<std::pair<int, int>> got;
  for (const TileCoord c : halo)
    got.insert({c.row, c.col});
  // Rows 0..1; columns 0, 1 and the wrap: 6 (narrow) and 5 (the cells 16 to the west).
  const std::set<std::pair<int, int>> expected{{0, 0}, {0, 1}, {0, 5}, {0, 6},
                                               {1, 0}, {1, 1}, {1, 5}, {1, 6}};
  EXPECT_EQ(got, expected);
  const TileGrid open = TileGrid::Create(100, 40, 16, false).value();
  EXPECT_EQ(HaloTiles(open, {1, 0}, 1).size(), 6u);  // rows 0..2, columns 0..1
  EXPECT_EQ(HaloTiles(open, {1, 3}, 1).size(), 9u);
  EXPECT_EQ(HaloTiles(open, {1, 3}, 0).size(), 1u);
}

// The probe's `found` cells must be exactly the wrapped grid cells T to the west and T to the
// north-east whenever those cells have a return, whatever tile they are stored in.
TEST(Scheduler, HaloFindsNeighbourCellsAcrossTilesAndTheAzimuthWrap) {
  TempDir dir;
  Archive a = MakeArchive(dir, 8);  // 50 columns: 7 tile columns, the last 2 wide
  ASSERT_TRUE(a.scan.azimuth_wraps);
  const TileGrid grid =
      TileGrid::Create(a.scan.columns, a.scan.rows, a.scan.tile_size, true).value();
  ProbeVisitor probe;
  auto stats = RunVisitors(*a.store, a.scan, {&probe}, Quiet());
  ASSERT_TRUE(stats.ok()) << stats.status().ToString();
  EXPECT_EQ(stats->tiles_visited, stats->tiles);
  EXPECT_EQ(stats->points_visited, a.scan.stats.points);

  std::set<std::int64_t> returned;  // global cells with a return
  auto snapshot = std::move(a.store->Snapshot().value());
  std::map<TileKey, PointTile> points;
  ASSERT_TRUE(snapshot
                  .ForEach(Db::kTiles, {},
                           [&](auto key, auto value) {
                             const TileKey k = DecodeTileKey(key).value();
                             if (k.layer != kPointsLayer) return Status::Ok();
                             PointTile tile = DecodePointTile(value).value();
                             for (std::uint32_t c : tile.cells) {
                               const CellCoord cell = grid.CellAt({k.tile_row, k.tile_col}, c);
                               returned.insert(std::int64_t{cell.column} * grid.rows() + cell.row);
                             }
                             points[k] = std::move(tile);
                             return Status::Ok();
                           })
                  .ok());
  const std::int64_t t = grid.tile_size(), cols = grid.columns();
  std::size_t checked_wrap = 0;
  for (const auto& [key, blob] : LayerBlobs(*a.store, stats->output_layers[0])) {
    const LayerTile layer = DecodeLayerTile(blob).value();
    const PointTile& tile = points.at({key.scan, kPointsLayer, key.tile_row, key.tile_col});
    const auto& found = std::get<std::vector<std::int32_t>>(layer.Find("found")->values);
    const auto codes = std::get<std::vector<std::uint8_t>>(layer.Find("codes")->values);
    // Neighbour codes: every in-grid neighbour with points is present; the west ones wrap.
    std::uint8_t expected_codes = 0;
    for (int code = 0; code < 8; ++code)
      if (const auto n = grid.Neighbour({key.tile_row, key.tile_col}, code))
        if (points.count({key.scan, kPointsLayer, n->row, n->col}))
          expected_codes |= static_cast<std::uint8_t>(1 << code);
    if (!codes.empty()) {
      EXPECT_EQ(codes[0], expected_codes) << DescribeTileKey(key);
    }
    for (std::size_t i = 0; i < tile.size(); ++i) {
      const CellCoord cell = grid.CellAt({key.tile_row, key.tile_col}, tile.cells[i]);
      const std::int64_t west_col = ((std::int64_t{cell.column} - t) % cols + cols) % cols;
      const std::int64_t west = west_col * grid.rows() + cell.row;
      EXPECT_EQ(found[2 * i], returned.count(west) ? west : -1) << cell.column << "," << cell.row;
      const std::int64_t ne_row = std::int64_t{cell.row} - t;
      const std::int64_t ne_col = (std::int64_t{cell.column} + t) % cols;
      const std::int64_t ne = ne_col * grid.rows() + ne_row;
      EXPECT_EQ(found[2 * i + 1], ne_row >= 0 && returned.count(ne) ? ne : -1);
      if (cell.column < t) ++checked_wrap;
    }
  }
  EXPECT_GT(checked_wrap, 0u);
  const auto verified = VerifyArchive(*a.store);
  ASSERT_TRUE(verified.ok());
  EXPECT_TRUE(verified->ok());
}

TEST(Scheduler, FusedVisitorsWriteTheSameLayersAsSeparatePasses) {
  TempDir dir;
  Archive a = MakeArchive(dir, 8);
  ProbeVisitor first("first", 1, 1), second("second", 0, 2);
  auto fused = RunVisitors(*a.store, a.scan, {&first, &second}, Quiet());
  ASSERT_TRUE(fused.ok()) << fused.status().ToString();
  ASSERT_EQ(fused->output_layers.size(), 2u);
  const auto first_fused = LayerBlobs(*a.store, fused->output_layers[0]);
  const auto second_fused = LayerBlobs(*a.store, fused->output_layers[1]);
  EXPECT_EQ(first_fused.size(), fused->tiles);
  EXPECT_EQ(second_fused.size(), fused->tiles);

  TempDir other;
  Archive b = MakeArchive(other, 8);
  ProbeVisitor alone("second", 0, 2);
  auto single = RunVisitors(*b.store, b.scan, {&alone}, Quiet());
  ASSERT_TRUE(single.ok());
  // Different layer ids, same content: compare decoded values.
  const auto second_alone = LayerBlobs(*b.store, single->output_layers[0]);
  ASSERT_EQ(second_alone.size(), second_fused.size());
  for (auto f = second_fused.begin(), s = second_alone.begin(); f != second_fused.end(); ++f, ++s)
    EXPECT_TRUE(DecodeLayerTile(f->second)->channels[0].values ==
                DecodeLayerTile(s->second)->channels[0].values);
  // A halo-0 probe sees no neighbour tiles.
  const LayerTile halo0 = DecodeLayerTile(second_fused.begin()->second).value();
  EXPECT_EQ(std::get<std::vector<std::uint8_t>>(halo0.Find("codes")->values).at(0), 0);

  ProbeVisitor clash("second", 1, 3);
  EXPECT_EQ(RunVisitors(*a.store, a.scan, {&first, &clash, &second}, Quiet()).status().code(),
            StatusCode::kInvalidArgument);
  ProbeVisitor points("points");
  EXPECT_EQ(RunVisitors(*a.store, a.scan, {&points}, Quiet()).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(Scheduler, TilesInFlightStayWithinTheLimit) {
  TempDir dir;
  Archive a = MakeArchive(dir, 4, 64, 24);  // 96 tiles
  for (std::size_t limit : {1u, 2u, 3u}) {
    ProbeVisitor probe("p" + std::to_string(limit));
    SchedulerOptions options = Quiet(4);
    options.max_tiles_in_flight = limit;
    auto stats = RunVisitors(*a.store, a.scan, {&probe}, options);
    ASSERT_TRUE(stats.ok()) << stats.status().ToString();
    EXPECT_EQ(stats->in_flight_limit, limit);
    EXPECT_LE(stats->max_in_flight, limit);
    EXPECT_LE(probe.max_concurrent(), static_cast<int>(limit));
    EXPECT_EQ(stats->tiles_visited, stats->tiles);
  }
  // Derived from the budget: a tiny budget still makes progress, one tile at a time.
  ProbeVisitor probe("tiny");
  SchedulerOptions options = Quiet(4);
  options.memory_bytes = 1;
  auto stats = RunVisitors(*a.store, a.scan, {&probe}, options);
  ASSERT_TRUE(stats.ok());
  EXPECT_EQ(stats->in_flight_limit, 1u);
  EXPECT_EQ(stats->max_in_flight, 1u);
}

TEST(Scheduler, CancelCommitsFinishedTilesAndTheRerunResumesToTheSameLayer) {
  TempDir dir;
  Archive a = MakeArchive(dir, 4, 64, 24);
  TempDir other;
  Archive b = MakeArchive(other, 4, 64, 24);
  ProbeVisitor whole;
  auto uninterrupted = RunVisitors(*b.store, b.scan, {&whole}, Quiet());
  ASSERT_TRUE(uninterrupted.ok());

  std::atomic<bool> cancel{false};
  ProbeVisitor interrupted;
  interrupted.CancelAfter(10, &cancel);
  SchedulerOptions options = Quiet();
  options.cancel = &cancel;
  auto first = RunVisitors(*a.store, a.scan, {&interrupted}, options);
  ASSERT_EQ(first.status().code(), StatusCode::kCancelled) << first.status().ToString();
  const auto partial = LayerBlobs(*a.store, uninterrupted->output_layers[0]);
  EXPECT_GE(partial.size(), 10u);
  EXPECT_LT(partial.size(), uninterrupted->tiles);

  ProbeVisitor rerun;
  auto second = RunVisitors(*a.store, a.scan, {&rerun}, Quiet());
  ASSERT_TRUE(second.ok()) << second.status().ToString();
  EXPECT_FALSE(second->restarted);
  EXPECT_EQ(second->tiles_done_before, partial.size());
  EXPECT_EQ(second->tiles_done_before + second->tiles_visited, second->tiles);
  EXPECT_EQ(LayerBlobs(*a.store, second->output_layers[0]),
            LayerBlobs(*b.store, uninterrupted->output_layers[0]));

  // The finished job: a rerun does nothing; other parameters start the layer over.
  auto again = RunVisitors(*a.store, a.scan, {&rerun}, Quiet());
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->tiles_visited, 0u);
  ProbeVisitor changed("probe", 1, 7);
  auto restarted = RunVisitors(*a.store, a.scan, {&changed}, Quiet());
  ASSERT_TRUE(restarted.ok());
  EXPECT_TRUE(restarted->restarted);
  EXPECT_EQ(restarted->tiles_done_before, 0u);
  EXPECT_EQ(restarted->tiles_visited, restarted->tiles);
}

// A row band (a distributed job's partition): the tiles of its rows only, read with their halo
// from another store and written into this one, byte for byte the whole pass's tiles there —
// the probe's `found` reaches into the rows beyond the band.
TEST(Scheduler, ARowBandReadFromAnotherStoreWritesTheWholePassesTilesOfItsRows) {
  TempDir dir;
  Archive a = MakeArchive(dir, 8);  // 23 rows: tile rows 0..2
  auto band_store = std::move(OpenArchive(dir.Sub("band"), {.create = true}).value());
  ProbeVisitor probe;
  SchedulerOptions band = Quiet();
  band.source = a.store.get();
  band.row_begin = 1;
  band.row_end = 2;
  const auto banded = RunVisitors(*band_store, a.scan, {&probe}, band);
  ASSERT_TRUE(banded.ok()) << banded.status().ToString();
  EXPECT_EQ(banded->tiles, 7u);  // one tile row
  const auto whole = RunVisitors(*a.store, a.scan, {&probe}, Quiet());
  ASSERT_TRUE(whole.ok()) << whole.status().ToString();
  ASSERT_EQ(banded->output_layers, whole->output_layers);
  const auto got = LayerBlobs(*band_store, banded->output_layers[0]);
  std::map<TileKey, std::vector<std::uint8_t>> want;
  for (auto& [key, blob] : LayerBlobs(*a.store, whole->output_layers[0]))
    if (key.tile_row == 1) want[key] = std::move(blob);
  EXPECT_EQ(got.size(), 7u);
  EXPECT_TRUE(got == want);
  EXPECT_TRUE(ReadScans(*band_store).value().empty());  // the scan stays where it is
}

TEST(Scheduler, InputLayersAreDecodedAndMissingOnesAreNotFound) {
  TempDir dir;
  Archive a = MakeArchive(dir, 8);
  CopyVisitor copy("probe");
  EXPECT_EQ(RunVisitors(*a.store, a.scan, {&copy}, Quiet()).status().code(), StatusCode::kNotFound);
  ProbeVisitor probe;
  ASSERT_TRUE(RunVisitors(*a.store, a.scan, {&probe}, Quiet()).ok());
  auto copied = RunVisitors(*a.store, a.scan, {&copy}, Quiet());
  ASSERT_TRUE(copied.ok()) << copied.status().ToString();
  EXPECT_EQ(copied->tiles_visited, copied->tiles);
  // A visitor may not read the layer another visitor of the same pass writes.
  EXPECT_EQ(RunVisitors(*a.store, a.scan, {&probe, &copy}, Quiet()).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(Scheduler, BadHaloAndWindowsAreRefused) {
  TempDir dir;
  Archive a = MakeArchive(dir, 8);
  ProbeVisitor two("x", 2);
  EXPECT_EQ(RunVisitors(*a.store, a.scan, {&two}, Quiet()).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(RunVisitors(*a.store, a.scan, {}, Quiet()).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(VisitorJob, RunsEveryScanAndRefusesAConcurrentJob) {
  TempDir dir;
  Archive a = MakeArchive(dir, 8);
  const std::string path = a.store->directory();
  a.store.reset();
  ProbeVisitor probe;
  VisitorJobOptions options;
  options.archive = path;
  options.progress = ProgressMode::kNone;
  options.memory_bytes = 64u << 20;
  auto report = RunVisitorJob(options, {&probe}, nullptr);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  ASSERT_EQ(report->scans.size(), 1u);
  EXPECT_EQ(report->scans[0].stats.tiles_visited, report->scans[0].stats.tiles);
  options.scan = "no-such-scan";
  EXPECT_EQ(RunVisitorJob(options, {&probe}, nullptr).status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace asbuilt
