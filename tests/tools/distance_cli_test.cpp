// `asbuilt distance` as a user runs it: a simulated hall's mesh against a STEP box, the report
// against the library's distances of the exported world-frame mesh, the histogram file, a rerun
// that resumes, and the errors of a missing mesh or model.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "algorithms/model/solids/model_export.hpp"
#include "algorithms/update/distance_field.hpp"
#include "algorithms/update/mesh_input.hpp"
#include "algorithms/update/mesh_measures.hpp"
#include "tests/support/png_file.hpp"
#include "tests/support/server_process.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::Cli;

std::string WriteBoxModel(const testing::TempDir& dir) {
  Feature box;
  box.id = 1;
  box.name = "block";
  box.geometry = BoxFeature{{1, 2, -5}, {1, 0, 0}, {0, 1, 0}, {2, 3, 2}};
  const std::string path = dir.Sub("box.step");
  EXPECT_TRUE(ExportModel(std::vector<Feature>{box}, path, ModelFileFormat::kStep).ok());
  return path;
}

TEST(DistanceCli, ReportsTheMeshVerticesDistancesAndResumes) {
  const testing::TempDir dir;
  const auto made =
      testing::SimulateScan(dir, {.scene = "hall", .grid = "360x180", .visitors = {"mesh"}});
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const std::string model = WriteBoxModel(dir);
  const auto run = Cli({"distance", dir.Sub("a"), "--scan", "0", "--model", model, "--histogram",
                        dir.Sub("h.json"), "--bins", "20", "--range", "0,40", "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto report = nlohmann::json::parse(run.out);
  EXPECT_TRUE(report["model"]["signed"].get<bool>());
  EXPECT_NEAR(report["model"]["volume"].get<double>(), 12, 1e-9);

  // The same distances from the library, over the mesh export-mesh writes in the world frame.
  ASSERT_EQ(
      Cli({"export-mesh", dir.Sub("a"), "--scan", "0", "--frame", "world", "-o", dir.Sub("m.ply")})
          .exit_code,
      0);
  const auto sector = ReadSolidMesh(dir.Sub("m.ply")).value();
  const auto box = ReadSolidMesh(model).value();
  const auto tree = DistanceModel::Build(box.mesh).value();
  const auto field = ComputeDistanceField(*tree, sector.mesh).value();
  const auto& stats = report["statistics"];
  EXPECT_EQ(stats["count"].get<std::uint64_t>(), sector.mesh.vertices.size());
  // The layer holds float32, the exported mesh float coordinates: agreement to ~1e-5 m.
  EXPECT_NEAR(stats["min"].get<double>(), field.stats.min, 1e-4);
  EXPECT_NEAR(stats["max"].get<double>(), field.stats.max, 1e-4);
  EXPECT_NEAR(stats["mean"].get<double>(), field.stats.mean, 1e-4);
  // The block lies 4 m under the floor: every surface of the hall is outside it.
  EXPECT_GT(stats["min"].get<double>(), 3.9);

  std::ifstream in(dir.Sub("h.json"));
  const auto histogram = nlohmann::json::parse(in);
  std::uint64_t total =
      histogram["below"].get<std::uint64_t>() + histogram["above"].get<std::uint64_t>();
  for (const auto& c : histogram["counts"])
    total += c.get<std::uint64_t>();
  EXPECT_EQ(total, stats["count"].get<std::uint64_t>());
  EXPECT_EQ(histogram["counts"].size(), 20u);

  const auto again = Cli({"distance", dir.Sub("a"), "--scan", "0", "--model", model, "--json"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const auto second = nlohmann::json::parse(again.out);
  EXPECT_EQ(second["tiles_resumed"], second["tiles"]);
  EXPECT_EQ(second["statistics"]["count"], stats["count"]);
  EXPECT_EQ(second["statistics"]["mean"], stats["mean"]);

  const auto table = Cli({"distance", dir.Sub("a"), "--scan", "0", "--model", model});
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("signed distances"), std::string::npos) << table.out;
}

// The floor of the hall runs through a box around its middle: floor points inside the box have
// K < 0 (blue), the rest K > 0 (red). The image shows every mesh vertex's sign, so the blue
// pixels' share of the returned ones is the share of the vertices inside.
TEST(DistanceCli, TheDistanceImageShowsInsideBlueAndOutsideRed) {
  const testing::TempDir dir;
  const auto made =
      testing::SimulateScan(dir, {.scene = "hall", .grid = "360x180", .visitors = {"mesh"}});
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const auto no_layer =
      Cli({"image", dir.Sub("a"), "--scan", "0", "--kind", "distance", "-o", dir.Sub("none.png")});
  EXPECT_NE(no_layer.exit_code, 0);
  EXPECT_NE(no_layer.err.find("distance"), std::string::npos) << no_layer.err;

  Feature box;
  box.id = 1;
  box.geometry = BoxFeature{{20, 0, 0}, {1, 0, 0}, {0, 1, 0}, {12, 12, 1}};
  const std::string model = dir.Sub("slab.step");
  ASSERT_TRUE(ExportModel(std::vector<Feature>{box}, model, ModelFileFormat::kStep).ok());
  ASSERT_EQ(Cli({"distance", dir.Sub("a"), "--scan", "0", "--model", model}).exit_code, 0);
  const auto run =
      Cli({"image", dir.Sub("a"), "--scan", "0", "--kind", "distance", "-o", dir.Sub("k.png")});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  std::string error;
  const testing::Png png = testing::ReadPng(dir.Sub("k.png"), &error);
  ASSERT_EQ(png.width, 360u) << error;
  ASSERT_EQ(png.channels, 3u);
  std::size_t blue = 0, red = 0, none = 0;
  for (std::uint32_t y = 0; y < png.height; ++y)
    for (std::uint32_t x = 0; x < png.width; ++x) {
      const int r = png.at(x, y, 0), g = png.at(x, y, 1), b = png.at(x, y, 2);
      if (r == 0 && g == 0 && b == 0)
        ++none;
      else if (b == 255 && r < 255)
        ++blue;
      else if (r == 255 && b < 255)
        ++red;
    }
  ASSERT_EQ(
      Cli({"export-mesh", dir.Sub("a"), "--scan", "0", "--frame", "world", "-o", dir.Sub("m.ply")})
          .exit_code,
      0);
  const auto sector = ReadSolidMesh(dir.Sub("m.ply")).value();
  const auto tree = DistanceModel::Build(ReadSolidMesh(model).value().mesh).value();
  std::size_t inside = 0;
  for (const auto& v : sector.mesh.vertices)
    inside += tree->Distance(v) < 0 ? 1 : 0;
  ASSERT_GT(inside, 1000u);
  EXPECT_GT(red, 1000u);
  EXPECT_GT(none, 0u);  // no return above the open parts of the grid, or points off the mesh
  // The query API serves the same bytes.
  {
    testing::ServerProcess server({ASBUILT_CLI, "serve", dir.Sub("a"), "--listen", "127.0.0.1:0"},
                                  dir.Sub("serve.err"));
    const auto served = Cli({"query", server.address(), "image", "--scan", "0", "--kind",
                             "distance", "-o", dir.Sub("q.png")});
    ASSERT_EQ(served.exit_code, 0) << served.err;
    const auto bytes = [](const std::string& path) {
      std::ifstream in(path, std::ios::binary);
      std::stringstream text;
      text << in.rdbuf();
      return text.str();
    };
    EXPECT_EQ(bytes(dir.Sub("q.png")), bytes(dir.Sub("k.png")));
  }
  // The image resamples the grid's rows to the angular aspect: compare shares, not counts.
  const double returned = static_cast<double>(png.width) * png.height - static_cast<double>(none);
  EXPECT_NEAR(static_cast<double>(blue) / returned,
              static_cast<double>(inside) / static_cast<double>(sector.mesh.vertices.size()), 0.01)
      << png.width << "x" << png.height << " red " << red << " none " << none;
}

// Distances are taken in the scan's pose: after the scan moves, a rerun starts the layer over
// (the old tiles would be distances of the old pose) and the statistics follow the move.
TEST(DistanceCli, AScanMovedSinceStartsItsLayerOver) {
  const testing::TempDir dir;
  const auto made =
      testing::SimulateScan(dir, {.scene = "hall", .grid = "180x90", .visitors = {"mesh"}});
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const std::string model = WriteBoxModel(dir);
  const auto first = Cli({"distance", dir.Sub("a"), "--scan", "0", "--model", model, "--json"});
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const auto before = nlohmann::json::parse(first.out);
  const auto listed = Cli({"pose", dir.Sub("a"), "list", "--json"});
  ASSERT_EQ(listed.exit_code, 0) << listed.err;
  // One metre up: every vertex moves away from the block under the floor by up to a metre.
  auto pose =
      nlohmann::json::parse(listed.out)["scans"][0]["pose"]["matrix"].get<std::vector<double>>();
  ASSERT_EQ(pose.size(), 16u);
  pose[11] += 1;
  std::string text;
  for (std::size_t i = 0; i < pose.size(); ++i)
    text += (i ? "," : "") + std::to_string(pose[i]);
  ASSERT_EQ(Cli({"pose", dir.Sub("a"), "set", "--scan", "0", "--pose", text}).exit_code, 0);
  const auto second = Cli({"distance", dir.Sub("a"), "--scan", "0", "--model", model, "--json"});
  ASSERT_EQ(second.exit_code, 0) << second.err;
  const auto after = nlohmann::json::parse(second.out);
  EXPECT_EQ(after["tiles_resumed"].get<std::uint64_t>(), 0u);
  EXPECT_TRUE(after["started_over"].get<bool>());
  EXPECT_GT(after["statistics"]["min"].get<double>(),
            before["statistics"]["min"].get<double>() + 0.9);
}

TEST(DistanceCli, MissingMeshOrModelIsBadInput) {
  const testing::TempDir dir;
  ASSERT_EQ(testing::SimulateScan(dir, {.scene = "hall", .grid = "180x90"}).exit_code, 0);
  const std::string model = WriteBoxModel(dir);
  const auto no_mesh = Cli({"distance", dir.Sub("a"), "--scan", "0", "--model", model});
  EXPECT_EQ(no_mesh.exit_code, 2) << no_mesh.err;
  EXPECT_NE(no_mesh.err.find("mesh"), std::string::npos) << no_mesh.err;
  const auto no_model =
      Cli({"distance", dir.Sub("a"), "--scan", "0", "--model", dir.Sub("none.off")});
  EXPECT_EQ(no_model.exit_code, 2) << no_model.err;
  EXPECT_NE(no_model.err.find("none.off"), std::string::npos) << no_model.err;
  const auto bad_range =
      Cli({"distance", dir.Sub("a"), "--scan", "0", "--model", model, "--range", "1,0"});
  EXPECT_EQ(bad_range.exit_code, 1) << bad_range.err;
}

}  // namespace
}  // namespace asbuilt
