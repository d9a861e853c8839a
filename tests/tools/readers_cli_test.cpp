// The readers of issue 19 as a user meets them: Leica PTS ingested (blocks, intensity, colour, a
// count that disagrees said), a LAS with a stray LASzip record read and its progress within its
// total, and E57 images listed by info and written out by export-image byte for byte.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/support/e57_writer.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::TempDir;

const std::string kRealPts = std::string(ASBUILT_SHARED_DATA_DIR) + "/real/pts/test.pts";

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(ReadersCli, PtsIngestsWithIntensityAndColourAndSaysACountThatDisagrees) {
  TempDir dir;
  if (std::filesystem::exists(kRealPts)) {
    const auto ingested = Cli({"ingest", dir.Sub("real"), kRealPts});
    ASSERT_EQ(ingested.exit_code, 0) << ingested.err;
    const auto json = nlohmann::json::parse(Cli({"info", dir.Sub("real"), "--json"}).out);
    ASSERT_EQ(json["scans"].size(), 1u);
    EXPECT_EQ(json["scans"][0]["points"], 19);
    EXPECT_EQ(json["scans"][0]["attributes"][0]["name"], "pts_intensity");
  }
  // Two blocks, the first's count wrong, no colour.
  std::ofstream(dir.Sub("two.pts")) << "3\n1 0 0 -100\n0 1 0 100\n2\n0 0 1 0\n1 1 0 0\n";
  const auto two = Cli({"ingest", dir.Sub("a"), dir.Sub("two.pts")});
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_NE(two.out.find("line 1: the PTS count line declares 3 points, 2 follow it"),
            std::string::npos)
      << two.out;
  const auto json = nlohmann::json::parse(Cli({"info", dir.Sub("a"), "--json"}).out);
  EXPECT_EQ(json["scans"][0]["points"], 4);
  // A bad line: exit 2, naming the file, the line and what is wrong.
  std::ofstream(dir.Sub("bad.pts")) << "2\n1 0 0 0\n0 1 zero 0\n";
  const auto bad = Cli({"ingest", dir.Sub("b"), dir.Sub("bad.pts")});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bad.pts: line 3: 'zero' is not a number"), std::string::npos) << bad.err;
}

// The JSON progress lines of the ingest task in `err`: each done ≤ total; the last line's done.
std::uint64_t CheckProgressLines(const std::string& err, std::uint64_t* total_out) {
  std::istringstream lines(err);
  std::string line;
  std::uint64_t last_done = 0;
  int seen = 0;
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] != '{') continue;
    const auto progress = nlohmann::json::parse(line);
    if (progress["task"].get<std::string>().rfind("ingest", 0) != 0) continue;
    ++seen;
    EXPECT_LE(progress["done"].get<std::uint64_t>(), progress["total"].get<std::uint64_t>())
        << line;
    last_done = progress["done"].get<std::uint64_t>();
    *total_out = progress["total"].get<std::uint64_t>();
  }
  EXPECT_GT(seen, 0) << err;
  return last_done;
}

// A LAS file of export-points (the LAS writer) with a "laszip encoded" record spliced in after
// its header while its format byte says uncompressed.
std::string LasWithStrayLaszipRecord(const TempDir& dir) {
  EXPECT_EQ(testing::SimulateScan(dir, {.scene = "pipe-rack", .grid = "256x128"}).exit_code, 0);
  EXPECT_EQ(Cli({"export-points", dir.Sub("a"), "--scan", "0", "-o", dir.Sub("s.las")}).exit_code,
            0);
  std::string bytes = ReadFile(dir.Sub("s.las"));
  std::uint32_t data_offset = 0, vlrs = 0;
  std::memcpy(&data_offset, bytes.data() + 96, 4);
  std::memcpy(&vlrs, bytes.data() + 100, 4);
  std::string vlr(54 + 34, '\0');
  std::memcpy(vlr.data() + 2, "laszip encoded", 14);
  const std::uint16_t record = 22204, length = 34;
  std::memcpy(vlr.data() + 18, &record, 2);
  std::memcpy(vlr.data() + 20, &length, 2);
  bytes.insert(data_offset, vlr);
  data_offset += static_cast<std::uint32_t>(vlr.size());
  ++vlrs;
  std::memcpy(bytes.data() + 96, &data_offset, 4);
  std::memcpy(bytes.data() + 100, &vlrs, 4);
  std::ofstream(dir.Sub("stray.las"), std::ios::binary) << bytes;
  return dir.Sub("stray.las");
}

TEST(ReadersCli, LasWithAStrayLaszipRecordIsReadAndItsProgressStaysWithinItsTotal) {
  TempDir dir;
  const std::string las = LasWithStrayLaszipRecord(dir);
  const auto ingested = Cli({"ingest", dir.Sub("b"), las, "--progress", "json"});
  ASSERT_EQ(ingested.exit_code, 0) << ingested.err;
  EXPECT_NE(ingested.out.find("a stray LASzip record (\"laszip encoded\" 22204) although the "
                              "point data format byte says uncompressed: read as uncompressed"),
            std::string::npos)
      << ingested.out;
  std::uint64_t total = 0;
  EXPECT_EQ(CheckProgressLines(ingested.err, &total), total);  // both passes, every record
}

TEST(ReadersCli, ProgressOfASeveralScanPtxStaysWithinItsTotal) {
  TempDir dir;
  ASSERT_EQ(Cli({"simulate", "--scene", "pipe-rack", "--stations", "2", "--grid", "128x64", "-o",
                 dir.Sub("two.ptx")})
                .exit_code,
            0);
  const auto ingested = Cli({"ingest", dir.Sub("a"), dir.Sub("two.ptx"), "--progress", "json"});
  ASSERT_EQ(ingested.exit_code, 0) << ingested.err;
  std::uint64_t total = 0;
  const std::uint64_t done = CheckProgressLines(ingested.err, &total);
  // Each scan counts its point lines (the second no longer counts the first's again); the two
  // headers' 20 lines are all that is left out.
  EXPECT_EQ(total, std::filesystem::file_size(dir.Sub("two.ptx")));
  EXPECT_GT(done, total * 99 / 100);
}

TEST(ReadersCli, E57ImagesAreListedAndExportedAsTheFilesTheyAre) {
  TempDir dir;
  testing::E57TestScan scan;
  scan.name = "hall";
  scan.guid = "{hall}";
  scan.records = 2000;
  scan.point = [](std::uint64_t i) {
    testing::E57TestPoint p;
    p.a = 3 + 0.001 * static_cast<double>(i);
    p.b = 0.002 * static_cast<double>(i % 40);
    p.c = 0.002 * static_cast<double>(i / 40);
    return p;
  };
  testing::E57TestImage photo{"photo",
                              "pinhole",
                              "png",
                              "{hall}",
                              64,
                              48,
                              std::string("\x89PNG\r\n\x1a\n", 8) + std::string(900, 'p')};
  testing::E57TestImage pano{"pano",
                             "spherical",
                             "jpeg",
                             "",
                             8000,
                             4000,
                             "\xFF\xD8\xFF\xE0" + std::string(5000, 'j') + "\xFF\xD9"};
  testing::WriteE57File(dir.Sub("hall.e57"), {scan}, {photo, pano});
  ASSERT_EQ(Cli({"ingest", dir.Sub("a"), dir.Sub("hall.e57")}).exit_code, 0);
  const auto info = Cli({"info", dir.Sub("a")});
  EXPECT_NE(info.out.find("image 'photo': pinhole 64 x 48 png, 908 B, kept"), std::string::npos)
      << info.out;
  EXPECT_NE(info.out.find("image 'pano': spherical 8000 x 4000 jpeg"), std::string::npos)
      << info.out;
  const auto json = nlohmann::json::parse(Cli({"info", dir.Sub("a"), "--json"}).out);
  EXPECT_EQ(json["scans"][0]["images"][0]["stored"], true);

  const auto png = Cli({"export-image", dir.Sub("a"), "photo", "-o", dir.Sub("photo.png")});
  ASSERT_EQ(png.exit_code, 0) << png.err;
  EXPECT_EQ(ReadFile(dir.Sub("photo.png")), photo.bytes);
  ASSERT_EQ(
      Cli({"export-image", dir.Sub("a"), "pano", "--scan", "hall-0", "-o", dir.Sub("pano.JPEG")})
          .exit_code,
      0);
  EXPECT_EQ(ReadFile(dir.Sub("pano.JPEG")), pano.bytes);
  // A name that says another type is refused, and nothing is written.
  const auto wrong = Cli({"export-image", dir.Sub("a"), "photo", "-o", dir.Sub("photo.jpg")});
  EXPECT_EQ(wrong.exit_code, 1);
  EXPECT_NE(wrong.err.find("image 'photo' is png: name the output *.png"), std::string::npos)
      << wrong.err;
  EXPECT_FALSE(std::filesystem::exists(dir.Sub("photo.jpg")));
  const auto missing = Cli({"export-image", dir.Sub("a"), "nope", "-o", dir.Sub("x.png")});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("no image 'nope'; images: 'photo' (scan 0 hall-0), 'pano'"),
            std::string::npos)
      << missing.err;
}

}  // namespace
}  // namespace asbuilt
