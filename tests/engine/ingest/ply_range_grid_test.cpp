// PLY range images (formats/ply_range_grid.hpp): the range_grid element gives each vertex its
// cell, ascii and binary; the Stanford bunny bun000.ply ingests as a 512 x 400 lattice with
// every point; a malformed grid is kBadInput naming the file and the line or byte.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "engine/ingest/formats/ply_format.hpp"
#include "engine/ingest/ingest.hpp"
#include "storage/archive_meta.hpp"
#include "storage/tile_store.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::TempDir;
const std::string kReal = std::string(ASBUILT_SHARED_DATA_DIR) + "/real";

// A 3 x 2 range image with four vertices, its items in file order (row 0 of the file first).
std::string AsciiImage(const std::string& items, int item_count = 6, int columns = 3) {
  return "ply\nformat ascii 1.0\nobj_info num_cols " + std::to_string(columns) +
         "\nobj_info num_rows 2\nelement vertex 4\nproperty float x\nproperty float y\n"
         "property float z\nelement range_grid " +
         std::to_string(item_count) +
         "\nproperty list uchar int vertex_indices\nend_header\n"
         "0 0 1\n1 0 1\n0 1 1\n1 1 1\n" +
         items;
}

std::string Without(std::string text, const std::string& part) {
  return text.erase(text.find(part), part.size());
}

void Write(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

struct Cells {
  Status status;
  CloudHeader header;
  std::vector<std::uint32_t> columns, rows;
};

Cells ReadCells(const std::string& path) {
  Cells out;
  auto reader = OpenPlyReader(path, "img.ply");
  if (!reader.ok()) {
    out.status = reader.status();
    return out;
  }
  out.header = (*reader)->header();
  RawChunk chunk;
  PointBatch batch;
  for (;;) {
    auto more = (*reader)->ReadChunk(chunk, 16);
    if (!more.ok() || !*more) {
      out.status = more.status();
      return out;
    }
    out.status = (*reader)->ParseChunk(chunk, batch);
    if (!out.status.ok()) return out;
    out.columns.insert(out.columns.end(), batch.grid_column.begin(), batch.grid_column.end());
    out.rows.insert(out.rows.end(), batch.grid_row.begin(), batch.grid_row.end());
  }
}

TEST(PlyRangeGrid, EachVertexGetsItsCellWithTheFilesFirstRowAtTheBottom) {
  TempDir dir;
  // Items: (c0,r0) v1, (c1,r0) empty, (c2,r0) v0, (c0,r1) v3, (c1,r1) v2, (c2,r1) empty.
  Write(dir.Sub("a.ply"), AsciiImage("1 1\n0\n1 0\n1 3\n1 2\n0\n"));
  const Cells cells = ReadCells(dir.Sub("a.ply"));
  ASSERT_TRUE(cells.status.ok()) << cells.status.ToString();
  EXPECT_EQ(cells.header.lattice, Lattice::kIndexed);
  EXPECT_EQ(cells.header.width, 3u);
  EXPECT_EQ(cells.header.height, 2u);
  EXPECT_EQ(cells.columns, (std::vector<std::uint32_t>{2, 0, 1, 0}));
  EXPECT_EQ(cells.rows, (std::vector<std::uint32_t>{1, 1, 0, 0}));
}

TEST(PlyRangeGrid, BinaryBigEndianGivesTheSameCells) {
  TempDir dir;
  std::string text =
      "ply\nformat binary_big_endian 1.0\nobj_info num_cols 3\nobj_info num_rows 2\n"
      "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "element range_grid 6\nproperty list uchar int vertex_indices\nend_header\n";
  for (int v = 0; v < 4; ++v)
    for (const float f : {float(v % 2), float(v / 2), 1.0f}) {
      char b[4];
      std::memcpy(b, &f, 4);
      std::reverse(b, b + 4);
      text.append(b, 4);
    }
  for (const int index : {1, -1, 0, 3, 2, -1}) {
    text.push_back(index < 0 ? '\0' : '\1');
    if (index >= 0) text += std::string("\0\0\0", 3) + static_cast<char>(index);
  }
  Write(dir.Sub("b.ply"), text);
  const Cells cells = ReadCells(dir.Sub("b.ply"));
  ASSERT_TRUE(cells.status.ok()) << cells.status.ToString();
  EXPECT_EQ(cells.columns, (std::vector<std::uint32_t>{2, 0, 1, 0}));
  EXPECT_EQ(cells.rows, (std::vector<std::uint32_t>{1, 1, 0, 0}));
}

TEST(PlyRangeGrid, AMalformedGridIsBadInputNamingTheFileAndTheLine) {
  TempDir dir;
  struct Case {
    std::string name, text, expected;
  };
  const std::vector<Case> cases = {
      {"out of range", AsciiImage("1 1\n0\n1 7\n1 3\n1 2\n0\n"),
       "img.ply: line 18: range_grid item 2 names vertex 7, but the file has 4 vertices"},
      {"negative", AsciiImage("1 1\n0\n1 -1\n1 3\n1 2\n0\n"),
       "img.ply: line 18: range_grid item 2"},
      {"wrong count", AsciiImage("1 1\n0\n1 0\n1 3\n1 2\n", 5),
       "img.ply: line 9: the 'range_grid' element has 5 items, but num_cols x num_rows = 3 x 2 = "
       "6"},
      {"twice", AsciiImage("1 1\n0\n1 1\n1 3\n1 2\n1 0\n"),
       "img.ply: line 18: range_grid item 2 names vertex 1, which an earlier item already placed"},
      {"missing", AsciiImage("1 1\n0\n0\n1 3\n1 2\n0\n"),
       "img.ply: line 9: vertex 0 is in no item of the 'range_grid'"},
      {"short item", AsciiImage("1 1\n0\n2 0\n1 3\n1 2\n0\n"),
       "img.ply: line 18: a 'range_grid' item is a count and that many indices"},
      {"no size", Without(AsciiImage("1 1\n0\n1 0\n1 3\n1 2\n0\n"), "obj_info num_cols 3\n"),
       "img.ply: line 8: a 'range_grid' element needs 'obj_info num_cols' and 'obj_info "
       "num_rows'"},
  };
  for (const Case& c : cases) {
    Write(dir.Sub("c.ply"), c.text);
    const Cells cells = ReadCells(dir.Sub("c.ply"));
    EXPECT_EQ(cells.status.code(), StatusCode::kBadInput) << c.name;
    EXPECT_NE(cells.status.message().find(c.expected), std::string::npos)
        << c.name << ": " << cells.status.message();
  }
}

TEST(PlyRangeGrid, StanfordBunnyKeepsItsLatticeAndEveryPoint) {
  const std::string bunny = kReal + "/ply-range/bun000.ply";
  if (!std::filesystem::exists(bunny)) GTEST_SKIP() << bunny << " is absent";
  TempDir dir;
  IngestOptions options;
  options.archive = dir.Sub("a");
  options.files = {bunny};
  options.progress = ProgressMode::kNone;
  options.memory_bytes = 64u << 20;
  auto report = Ingest(options, nullptr);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  auto store = std::move(OpenArchive(dir.Sub("a"), {.read_only = true}).value());
  auto snapshot = std::move(store->Snapshot().value());
  const auto scans = std::move(ReadScans(snapshot).value());
  ASSERT_EQ(scans.size(), 1u);
  const ScanInfo& scan = scans[0];
  EXPECT_TRUE(scan.structured);
  EXPECT_EQ(scan.columns, 512u);
  EXPECT_EQ(scan.rows, 400u);
  EXPECT_EQ(scan.stats.records, 40256u);
  EXPECT_EQ(scan.stats.points, 40256u);
  EXPECT_EQ(scan.stats.stacked, 0u);
  EXPECT_EQ(scan.stats.no_return, 512u * 400u - 40256u);
  // PLY has no pose: the points stay in the file's frame.
  for (int k = 0; k < 16; ++k)
    EXPECT_EQ(scan.pose[static_cast<std::size_t>(k)], k % 5 == 0 ? 1.0 : 0.0) << k;
}

}  // namespace
}  // namespace asbuilt
