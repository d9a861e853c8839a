// `export-points` of the derived layers as a user runs it: the `labels` of `detect` in every
// format that holds them (counts per label against detect's own table), `image --kind labels`
// (one colour per primitive), the smoothed cloud without the outliers smoothing flagged (and
// with them on request), and the warning when PCD's float32 would lose millimetres.
#include <gtest/gtest.h>
#include <png.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>

#include "engine/imaging/image_shading.hpp"
#include "storage/point_tile.hpp"
#include "tests/support/analytic_scan.hpp"
#include "tests/support/ptx_fixture.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::SimulateScan;
using testing::TempDir;
using Counts = std::map<std::uint32_t, std::uint64_t>;

// A small room (six walls, a pipe and a column; 1 mm noise), quick to simulate and detect.
constexpr const char* kRoom = R"({
  "name": "labels-room",
  "scanner": {"grid": [480, 240], "max_range_m": 30, "range_noise_a_m": 0.001},
  "stations": [{"position": [0.4, -0.3, 1.5]}],
  "objects": [
    {"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "albedo": 0.3},
    {"type": "plane", "point": [0, 0, 3], "normal": [0, 0, -1], "albedo": 0.6},
    {"type": "plane", "point": [-4, 0, 0], "normal": [1, 0, 0], "albedo": 0.5},
    {"type": "plane", "point": [4, 0, 0], "normal": [-1, 0, 0], "albedo": 0.5},
    {"type": "plane", "point": [0, -3, 0], "normal": [0, 1, 0], "albedo": 0.4},
    {"type": "plane", "point": [0, 3, 0], "normal": [0, -1, 0], "albedo": 0.4},
    {"type": "cylinder", "start": [-4, 2, 2.2], "end": [4, 2, 2.2], "radius": 0.1},
    {"type": "cylinder", "start": [2, -1.5, 0], "end": [2, -1.5, 3], "radius": 0.2}
  ]
})";

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

// The uint32 `label` of each record of a binary PLY or PCD, found by its header.
Counts BinaryLabels(const std::string& path, bool ply) {
  const std::string file = ReadFile(path);
  const std::string end = ply ? "end_header\n" : "DATA binary\n";
  const std::size_t body = file.find(end) + end.size();
  std::istringstream header(file.substr(0, body));
  std::size_t record = 0, offset = 0;
  bool found = false;
  const std::map<std::string, std::size_t> ply_sizes = {{"char", 1},   {"uchar", 1}, {"short", 2},
                                                        {"ushort", 2}, {"int", 4},   {"uint", 4},
                                                        {"float", 4},  {"double", 8}};
  std::vector<std::string> names;
  for (std::string line; std::getline(header, line);) {
    std::istringstream words(line);
    std::string word;
    words >> word;
    if (ply && word == "property") {
      std::string type, name;
      words >> type >> name;
      if (name == "label") {
        found = true;
        offset = record;
        EXPECT_EQ(type, "uint");
      }
      record += ply_sizes.at(type);
    }
    if (!ply && word == "FIELDS")
      for (std::string n; words >> n;)
        names.push_back(n);
    if (!ply && word == "SIZE")
      for (std::size_t i = 0, size; words >> size; ++i) {
        if (names.at(i) == "label") {
          found = true;
          offset = record;
        }
        record += size;
      }
  }
  EXPECT_TRUE(found) << path;
  Counts counts;
  for (std::size_t at = body; found && at + record <= file.size(); at += record) {
    std::uint32_t label;
    std::memcpy(&label, file.data() + at + offset, 4);
    ++counts[label];
  }
  return counts;
}

// The last column of each XYZ line.
Counts XyzLabels(const std::string& path) {
  std::ifstream in(path);
  Counts counts;
  for (std::string line; std::getline(in, line);)
    ++counts[static_cast<std::uint32_t>(std::stoul(line.substr(line.rfind(' ') + 1)))];
  return counts;
}

// The extra-bytes field `label` of LAS 1.4 (uint32, data type 5) at the end of each record.
Counts LasLabels(const std::string& path) {
  const std::string file = ReadFile(path);
  std::uint32_t data_offset;
  std::uint16_t record;
  std::uint64_t count;
  std::memcpy(&data_offset, file.data() + 96, 4);
  std::memcpy(&record, file.data() + 105, 2);
  std::memcpy(&count, file.data() + 247, 8);
  // The Extra Bytes descriptor (LAS 1.4 table 24): reserved[2], data_type, options, name[32].
  const std::size_t name = file.find(std::string("label") + std::string(27, '\0'));
  EXPECT_LT(name, data_offset) << "an extra-bytes descriptor named label";
  if (name < data_offset) {
    EXPECT_EQ(file[name - 2], 5) << "uint32";
  }
  Counts counts;
  for (std::uint64_t i = 0; i < count; ++i) {
    std::uint32_t label;
    std::memcpy(&label, file.data() + data_offset + (i + 1) * record - 4, 4);
    ++counts[label];
  }
  return counts;
}

// The simulated room with normals and detection run: the points per label detect reports.
class ExportLabelsCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    std::ofstream(dir_->Sub("room.json")) << kRoom;
    ASSERT_EQ(
        SimulateScan(*dir_, {.scene = dir_->Sub("room.json"), .visitors = {"normals"}}).exit_code,
        0);
    const auto detected = Cli({"detect", dir_->Sub("a"), "-o", dir_->Sub("p.json"), "-q"});
    ASSERT_EQ(detected.exit_code, 0) << detected.err;
    std::ifstream in(dir_->Sub("p.json"));
    const nlohmann::json scan = nlohmann::json::parse(in)["scans"][0];
    expected_ = new Counts();
    std::uint64_t labelled = 0;
    for (const auto& p : scan["primitives"]) {
      (*expected_)[p["id"].get<std::uint32_t>()] = p["points"].get<std::uint64_t>();
      labelled += p["points"].get<std::uint64_t>();
    }
    EXPECT_EQ(labelled, scan["points_labelled"].get<std::uint64_t>());
    (*expected_)[0] = scan["points"].get<std::uint64_t>() - labelled;
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete expected_;
  }
  static std::string Export(const std::string& name, std::vector<std::string> more = {}) {
    std::vector<std::string> args = {"export-points", dir_->Sub("a"), "--scan", "0",
                                     "--layer",       "labels",       "-o",     dir_->Sub(name)};
    args.insert(args.end(), more.begin(), more.end());
    const auto result = Cli(args);
    EXPECT_EQ(result.exit_code, 0) << result.err;
    return dir_->Sub(name);
  }
  static TempDir* dir_;
  static Counts* expected_;
};
TempDir* ExportLabelsCli::dir_ = nullptr;
Counts* ExportLabelsCli::expected_ = nullptr;

TEST_F(ExportLabelsCli, EveryFormatHoldsEachPointsLabelAsDetectCountedThem) {
  ASSERT_GE(expected_->size(), 6u) << "most of the 8 surfaces and the unlabelled";
  EXPECT_EQ(BinaryLabels(Export("l.ply"), true), *expected_);
  EXPECT_EQ(BinaryLabels(Export("l.pcd"), false), *expected_);
  EXPECT_EQ(XyzLabels(Export("l.xyz")), *expected_);
  EXPECT_EQ(LasLabels(Export("l.las")), *expected_);
  const auto e57 = Cli({"export-points", dir_->Sub("a"), "--scan", "0", "--layer", "labels", "-o",
                        dir_->Sub("l.e57")});
  EXPECT_EQ(e57.exit_code, 1);
  EXPECT_NE(e57.err.find("E57 has no field for a label"), std::string::npos) << e57.err;
}

TEST_F(ExportLabelsCli, LabelsImageGivesEachPrimitiveItsOwnColour) {
  ASSERT_EQ(Cli({"image", dir_->Sub("a"), "--scan", "0", "--kind", "labels", "-o",
                 dir_->Sub("l.png"), "-q"})
                .exit_code,
            0);
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  ASSERT_TRUE(png_image_begin_read_from_file(&image, dir_->Sub("l.png").c_str()));
  ASSERT_EQ(PNG_IMAGE_SAMPLE_CHANNELS(image.format), 3u);
  std::vector<std::uint8_t> pixels(PNG_IMAGE_SIZE(image));
  ASSERT_TRUE(png_image_finish_read(&image, nullptr, pixels.data(), 0, nullptr));
  std::map<std::array<std::uint8_t, 3>, std::uint32_t> colour_of;  // colour → label
  for (const auto& [id, points] : *expected_) {
    if (id == 0) continue;
    const auto colour = LabelColour(id);
    EXPECT_TRUE(colour_of.emplace(colour, id).second) << "labels " << id << " share a colour";
  }
  std::map<std::uint32_t, std::uint64_t> pixels_of;
  for (std::size_t i = 0; i < pixels.size(); i += 3) {
    const std::array<std::uint8_t, 3> c = {pixels[i], pixels[i + 1], pixels[i + 2]};
    if (c == std::array<std::uint8_t, 3>{0, 0, 0}) continue;  // no return
    if (c == std::array<std::uint8_t, 3>{kUnlabelledPixel, kUnlabelledPixel, kUnlabelledPixel})
      continue;
    const auto label = colour_of.find(c);
    ASSERT_NE(label, colour_of.end())
        << "a pixel of no label's colour: " << int(c[0]) << " " << int(c[1]) << " " << int(c[2]);
    ++pixels_of[label->second];
  }
  // One pixel per grid column, the rows of the angular aspect: about one pixel per cell.
  for (const auto& [id, points] : *expected_)
    if (id != 0 && points >= 200) {
      EXPECT_GT(pixels_of[id], points / 4) << "label " << id;
    }
  const auto bilinear = Cli({"image", dir_->Sub("a"), "--scan", "0", "--kind", "labels",
                             "--sampling", "bilinear", "-o", dir_->Sub("b.png")});
  EXPECT_EQ(bilinear.exit_code, 1);
  EXPECT_NE(bilinear.err.find("sampled nearest"), std::string::npos) << bilinear.err;
}

TEST(ExportLabelsCliMissing, WithoutDetectionTheLayerIsNamedAndTheCommandToRun) {
  TempDir d;
  testing::WritePtxFile(d.Sub("s.ptx"), {testing::PtxScanSpec{}});
  ASSERT_EQ(Cli({"ingest", d.Sub("a"), d.Sub("s.ptx"), "-q"}).exit_code, 0);
  const auto result =
      Cli({"export-points", d.Sub("a"), "--scan", "0", "--layer", "labels", "-o", d.Sub("l.ply")});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find("asbuilt detect"), std::string::npos) << result.err;
}

std::uint64_t Lines(const std::string& path) {
  std::ifstream in(path);
  std::uint64_t lines = 0;
  for (std::string line; std::getline(in, line);)
    ++lines;
  return lines;
}

// RMS of the distances of an XYZ file's points to the analytic scene's surfaces, each capped at
// 5 cm.
double ClippedRms(const std::string& path) {
  std::ifstream in(path);
  double sum = 0;
  std::size_t n = 0;
  for (std::array<double, 3> p; in >> p[0] >> p[1] >> p[2]; ++n) {
    sum += std::pow(std::min(testing::DistanceToSurfaces(p), 0.05), 2);
    in.ignore(1 << 10, '\n');
  }
  return std::sqrt(sum / static_cast<double>(std::max<std::size_t>(n, 1)));
}

// The analytic scene of the smoothing tests with 1 % outliers: smoothed, then exported.
TEST(ExportSmoothedCli, FlaggedOutliersAreLeftOutAndCountedUnlessKept) {
  TempDir d;
  testing::AnalyticScanSpec spec;
  spec.columns = 360;
  spec.rows = 120;
  spec.outlier_probability = 0.01;
  const auto truth = testing::MakeAnalyticScan(spec);
  testing::IngestAnalyticScan(d.Sub("s.ptx"), d.Sub("a"), spec, truth, 32);
  ASSERT_EQ(Cli({"smooth", d.Sub("a"), "-q"}).exit_code, 0);
  const auto cells = testing::ReadLayerCells(d.Sub("a"), "smoothed", "displacement");
  std::uint64_t present = 0, flagged = 0;
  for (std::size_t i = 0; i < cells.present.size(); ++i) {
    if (!cells.present[i]) continue;
    ++present;
    flagged += (cells.flags[i] & kFlagOutlier) != 0;
  }
  ASSERT_GT(flagged, 0u);
  const auto clean = Cli({"export-points", d.Sub("a"), "--scan", "0", "--layer", "smoothed", "-o",
                          d.Sub("clean.xyz")});
  ASSERT_EQ(clean.exit_code, 0) << clean.err;
  EXPECT_NE(clean.err.find(std::to_string(flagged) +
                           " points flagged as outliers by smoothing left out; --keep-flagged "
                           "keeps them"),
            std::string::npos)
      << clean.err;
  EXPECT_EQ(Lines(d.Sub("clean.xyz")), present - flagged);
  const auto all = Cli({"export-points", d.Sub("a"), "--scan", "0", "--layer", "smoothed",
                        "--keep-flagged", "-o", d.Sub("all.ply")});
  ASSERT_EQ(all.exit_code, 0) << all.err;
  EXPECT_EQ(all.err.find("left out"), std::string::npos) << all.err;
  ASSERT_EQ(Cli({"export-points", d.Sub("a"), "--scan", "0", "--layer", "smoothed",
                 "--keep-flagged", "-o", d.Sub("all.xyz"), "-q"})
                .exit_code,
            0);
  EXPECT_EQ(Lines(d.Sub("all.xyz")), present);
  // Leaving the flagged points out is what cleans the cloud: its clipped RMS to the true
  // surfaces (distances capped at 5 cm) drops.
  EXPECT_LT(ClippedRms(d.Sub("clean.xyz")), 0.7 * ClippedRms(d.Sub("all.xyz")));
  const std::string ply = ReadFile(d.Sub("all.ply"));
  EXPECT_NE(ply.find("element vertex " + std::to_string(present) + "\n"), std::string::npos);
  // The PLY header's count is the points it holds when they are left out too.
  ASSERT_EQ(Cli({"export-points", d.Sub("a"), "--scan", "0", "--layer", "smoothed", "-o",
                 d.Sub("clean.ply"), "-q"})
                .exit_code,
            0);
  const std::string clean_ply = ReadFile(d.Sub("clean.ply"));
  EXPECT_NE(clean_ply.find("element vertex " + std::to_string(present - flagged) + "\n"),
            std::string::npos);
  EXPECT_EQ(clean_ply.size() - clean_ply.find("end_header\n") - 11, (present - flagged) * 28);
}

TEST(ExportPcdCli, Float32PastAMillimetreWarnsNamingTheWaysOut) {
  TempDir d;
  testing::PtxScanSpec spec;  // a station at UTM-like coordinates
  spec.pose = {1, 0, 0, 352140, 0, 1, 0, 5601870, 0, 0, 1, 118, 0, 0, 0, 1};
  testing::WritePtxFile(d.Sub("s.ptx"), {spec});
  ASSERT_EQ(Cli({"ingest", d.Sub("a"), d.Sub("s.ptx"), "-q"}).exit_code, 0);
  const auto export_pcd = [&](std::vector<std::string> more) {
    std::vector<std::string> args = {"export-points", d.Sub("a"), "--scan", "0", "-o",
                                     d.Sub("w.pcd")};
    args.insert(args.end(), more.begin(), more.end());
    const auto result = Cli(args);
    EXPECT_EQ(result.exit_code, 0) << result.err;
    return result.err;
  };
  const std::string world = export_pcd({"--frame", "world"});
  std::smatch mm;
  ASSERT_TRUE(std::regex_search(world, mm, std::regex("up to ([0-9.]+) mm"))) << world;
  // float32 steps are 0.5 m at 5.6e6 m: up to a quarter metre off.
  EXPECT_GT(std::stod(mm[1]), 100);
  EXPECT_NE(world.find("--pcd-double"), std::string::npos);
  EXPECT_NE(world.find("--frame scanner"), std::string::npos);
  EXPECT_EQ(export_pcd({"--frame", "world", "--pcd-double"}).find("warning"), std::string::npos);
  EXPECT_EQ(export_pcd({}).find("warning"), std::string::npos) << "the scanner frame is small";
}

}  // namespace
}  // namespace asbuilt
