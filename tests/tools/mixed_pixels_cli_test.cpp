// `asbuilt mixed` on simulated scans, scored against the simulator's truth of the cells it mixed
// (labels bit 29, tools/simulator/beam_model.hpp; scored by tests/support/mixed_truth.hpp):
// precision and recall of the flag, and a scene whose silhouettes are clean steps gets no flag at
// its edges.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "engine/points/point_query.hpp"
#include "storage/archive_meta.hpp"
#include "tests/support/mixed_truth.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

// A room with what stands in front of its walls as a plant does: a pipe, a column, a panel and a
// beam, seen from one station; `mixed` is the scanner's mixed_pixel_probability.
std::string Scene(double mixed) {
  return R"({
  "scanner": {"grid": [900, 450], "max_range_m": 40, "range_noise_a_m": 0.001,
              "range_noise_b": 0.0001, "outlier_probability": 0,
              "mixed_pixel_probability": )" +
         std::to_string(mixed) + R"(},
  "stations": [{"position": [0.3, -0.2, 1.5]}],
  "objects": [
    {"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "albedo": 0.3},
    {"type": "plane", "point": [0, 0, 4], "normal": [0, 0, -1], "albedo": 0.6},
    {"type": "plane", "point": [-9, 0, 0], "normal": [1, 0, 0], "albedo": 0.5},
    {"type": "plane", "point": [9, 0, 0], "normal": [-1, 0, 0], "albedo": 0.5},
    {"type": "plane", "point": [0, -7, 0], "normal": [0, 1, 0], "albedo": 0.4},
    {"type": "plane", "point": [0, 7, 0], "normal": [0, -1, 0], "albedo": 0.4},
    {"type": "cylinder", "start": [-9, 3, 2.4], "end": [9, 3, 2.4], "radius": 0.1},
    {"type": "box", "center": [4, -2, 2], "size": [0.3, 0.3, 4]},
    {"type": "rectangle", "corner": [-3, -4, 0.5], "u": [2, 0, 0], "v": [0, 0, 2]},
    {"type": "box", "center": [0, 0, 3.2], "size": [12, 0.2, 0.3]}
  ]
})";
}

testing::MixedPixelScore SimulateAndFlag(const testing::TempDir& d, double mixed,
                                         std::string* output) {
  std::ofstream(d.Sub("scene.json")) << Scene(mixed);
  const auto made = testing::SimulateScan(d, {.scene = d.Sub("scene.json")});
  EXPECT_EQ(made.exit_code, 0) << made.err;
  const auto run = testing::Cli({"mixed", d.Sub("a")});
  EXPECT_EQ(run.exit_code, 0) << run.err;
  *output = run.out;
  const auto score = testing::ScoreMixedPixels(d.Sub("a"), d.Sub("l.bin"));
  EXPECT_TRUE(score.ok()) << score.status().ToString();
  return score.ok() ? *score : testing::MixedPixelScore{};
}

TEST(MixedPixelsCli, FlagsTheSimulatorsMixedPixelsWithHighPrecisionAndRecall) {
  testing::TempDir d;
  std::string output;
  const testing::MixedPixelScore s = SimulateAndFlag(d, 0.5, &output);
  const double precision = s.precision(), recall = s.recall();
  std::printf("%s returns, %s mixed, %s flagged, %s of them mixed: precision %.3f, recall %.3f\n",
              std::to_string(s.returns).c_str(), std::to_string(s.mixed).c_str(),
              std::to_string(s.flagged).c_str(), std::to_string(s.flagged_mixed).c_str(), precision,
              recall);
  ASSERT_GT(s.mixed, 500u);
  // What is flagged and not mixed: the grazing points of the pipe's limb and the beam's sides,
  // which lie along the beam at a silhouette as a veil does (see the test below).
  EXPECT_GE(precision, 0.85);
  EXPECT_GE(recall, 0.8);
  // The report line counts what the layer holds.
  EXPECT_NE(output.find(std::to_string(s.flagged) + " points flagged mixed"), std::string::npos)
      << output;
  // The point query carries the flags: over the whole room, the layer's flagged points.
  const auto store = OpenArchive(d.Sub("a"), {.read_only = true}).value();
  PointQuery query;
  query.box = {{-20, -20, -20}, {20, 20, 20}};
  query.flags = true;
  const PointQueryResult all = QueryPointsInBox(*store, query).value();
  ASSERT_EQ(all.scans.size(), 1u);
  std::uint64_t flagged = 0;
  for (const std::uint8_t f : all.scans[0].flags)
    flagged += (f & kFlagMixedPixel) != 0;
  EXPECT_EQ(all.scans[0].flags.size(), all.scans[0].size());
  EXPECT_EQ(flagged, s.flagged);
  query.flags = false;
  EXPECT_TRUE(QueryPointsInBox(*store, query).value().scans[0].flags.empty());
}

TEST(MixedPixelsCli, CleanStepsAtSilhouettesAreNotFlagged) {
  testing::TempDir d;
  std::string output;
  const testing::MixedPixelScore s = SimulateAndFlag(d, 0.0, &output);
  std::printf("%s returns, %s edge cells, %s flagged (%s at edges)\n",
              std::to_string(s.returns).c_str(), std::to_string(s.edge_cells).c_str(),
              std::to_string(s.flagged).c_str(), std::to_string(s.flagged_edge_cells).c_str());
  ASSERT_EQ(s.mixed, 0u);
  ASSERT_GT(s.edge_cells, 2000u);
  auto on = [&](std::int32_t object) {
    const auto it = s.false_by_object.find(object);
    return it == s.false_by_object.end() ? std::uint64_t{0} : it->second;
  };
  // The panel in front of the wall, a step seen on both sides: no flag on it.
  EXPECT_EQ(on(8), 0u);
  // The room's walls, floor and ceiling face the scanner: at most a stray cell or two.
  EXPECT_LE(on(0) + on(1) + on(2) + on(3) + on(4) + on(5), 4u);
  // What is flagged lies at silhouettes, on surfaces seen edge on where the edge runs across the
  // lattice (the pipe's limb, the beam's sides: their grazing points along the beam), and is a
  // small part of the edges.
  EXPECT_GE(s.flagged_edge_cells + 8, s.flagged);
  EXPECT_LE(s.flagged * 50, s.edge_cells);
}

// Real scans: an indoor laser scan's silhouettes (room_scan1, binned around the sensor) flag a few
// tenths of a percent; a range image of an object against nothing behind it (the Stanford bunny:
// no return past its silhouette, so no far neighbour) flags none.
TEST(MixedPixelsCli, ARealRoomScanFlagsAFewOfItsPointsAndABunnyAgainstNothingNone) {
  const std::string data = std::string(ASBUILT_SHARED_DATA_DIR) + "/real";
  const std::string room = data + "/pcd/room_scan1.pcd", bunny = data + "/ply-range/bun000.ply";
  if (!std::filesystem::exists(room) || !std::filesystem::exists(bunny))
    GTEST_SKIP() << data << " lacks room_scan1.pcd or bun000.ply";
  testing::TempDir d;
  ASSERT_EQ(testing::Cli({"ingest", d.Sub("a"), room, bunny, "-q"}).exit_code, 0);
  const auto run = testing::Cli({"mixed", d.Sub("a")});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  auto flagged = [&](const std::string& scan) {
    const auto at = run.out.find(scan);
    EXPECT_NE(at, std::string::npos) << run.out;
    const auto count = run.out.find("; ", at);
    return std::stoull(run.out.substr(count + 2));
  };
  const auto in_room = flagged("room_scan1"), on_bunny = flagged("bun000");
  std::printf("room_scan1: %s points flagged of 112586; bun000: %s\n",
              std::to_string(in_room).c_str(), std::to_string(on_bunny).c_str());
  EXPECT_GE(in_room, 100u);
  EXPECT_LE(in_room, 112586u * 2 / 100);
  EXPECT_EQ(on_bunny, 0u);
}

}  // namespace
}  // namespace asbuilt
