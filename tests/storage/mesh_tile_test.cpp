#include "storage/mesh_tile.hpp"

#include <gtest/gtest.h>

#include <random>

namespace asbuilt {
namespace {

MeshTile LatticeSample() {
  MeshTile tile;
  tile.header = {{3, 17, 2, 9}, 8, 6};
  tile.vertex_count = 40;
  tile.encoding = MeshEncoding::kLattice;
  std::mt19937 rng(11);
  tile.quads.resize(48);
  for (std::uint8_t& code : tile.quads)
    code = static_cast<std::uint8_t>(rng() % 16);
  return tile;
}

MeshTile ExplicitSample() {
  MeshTile tile;
  tile.header = {{3, 18, 0, 0}, 16, 16};
  tile.vertex_count = 200;
  tile.encoding = MeshEncoding::kExplicit;
  for (std::uint32_t t = 0; t < 150; ++t) {
    tile.corners.push_back(PackMeshCorner(kOwnTileCode, t));
    tile.corners.push_back(PackMeshCorner(t % 9, t + 1));
    tile.corners.push_back(PackMeshCorner(4, t + 2));
  }
  return tile;
}

TEST(MeshTile, LatticeRoundTripsAndCountsTriangles) {
  const MeshTile tile = LatticeSample();
  std::uint32_t expected = 0;
  for (std::uint8_t code : tile.quads)
    expected += ((code & mesh_quad::kFirst) != 0) + ((code & mesh_quad::kSecond) != 0) +
                ((code & mesh_quad::kLone) != 0);
  EXPECT_EQ(tile.TriangleCount(), expected);
  auto blob = EncodeMeshTile(tile);
  ASSERT_TRUE(blob.ok()) << blob.status().ToString();
  auto back = DecodeMeshTile(*blob);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->header.key, tile.header.key);
  EXPECT_EQ(back->vertex_count, tile.vertex_count);
  EXPECT_EQ(back->encoding, MeshEncoding::kLattice);
  EXPECT_EQ(back->quads, tile.quads);
  EXPECT_TRUE(back->corners.empty());
  EXPECT_EQ(back->TriangleCount(), expected);
}

TEST(MeshTile, ExplicitRoundTripsCornerReferences) {
  const MeshTile tile = ExplicitSample();
  auto blob = EncodeMeshTile(tile);
  ASSERT_TRUE(blob.ok()) << blob.status().ToString();
  auto back = DecodeMeshTile(*blob);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->encoding, MeshEncoding::kExplicit);
  EXPECT_EQ(back->corners, tile.corners);
  EXPECT_EQ(back->TriangleCount(), 150u);
  EXPECT_EQ(MeshCornerTile(back->corners[1]), 0u);
  EXPECT_EQ(MeshCornerId(back->corners[4]), 2u);
}

TEST(MeshTile, QuadTrianglesWindTheSameWay) {
  // Signed area in (column, row) coordinates of each triangle of both splits: all equal signs.
  const int column[4] = {0, 1, 0, 1}, row[4] = {0, 0, 1, 1};
  for (bool diagonal : {false, true})
    for (int which : {0, 1}) {
      const auto t = QuadTriangle(diagonal, which);
      const int area = (column[t[1]] - column[t[0]]) * (row[t[2]] - row[t[0]]) -
                       (row[t[1]] - row[t[0]]) * (column[t[2]] - column[t[0]]);
      EXPECT_EQ(area, 1) << diagonal << which;
    }
  // The two triangles of a split share the diagonal and cover all four corners.
  for (bool diagonal : {false, true}) {
    int seen[4] = {0, 0, 0, 0};
    for (int which : {0, 1})
      for (QuadCorner corner : QuadTriangle(diagonal, which))
        ++seen[corner];
    EXPECT_EQ(seen[diagonal ? kTopRight : kTopLeft], 2);
    EXPECT_EQ(seen[diagonal ? kBottomLeft : kBottomRight], 2);
  }
}

TEST(MeshTile, ValidateRejectsInconsistentTiles) {
  MeshTile bad_bits = LatticeSample();
  bad_bits.quads[5] = 16;
  EXPECT_EQ(EncodeMeshTile(bad_bits).status().code(), StatusCode::kInvalidArgument);
  MeshTile short_codes = LatticeSample();
  short_codes.quads.pop_back();
  EXPECT_FALSE(short_codes.Validate().ok());
  MeshTile repeated = ExplicitSample();
  repeated.corners[2] = repeated.corners[0];
  EXPECT_NE(repeated.Validate().message().find("repeats a vertex"), std::string::npos);
  MeshTile bad_code = ExplicitSample();
  bad_code.corners[3] = PackMeshCorner(9, 1);
  EXPECT_FALSE(bad_code.Validate().ok());
  MeshTile partial = ExplicitSample();
  partial.corners.pop_back();
  EXPECT_FALSE(partial.Validate().ok());
  // More vertices than cells is fine (a cell may hold several points); beyond any tile's is not.
  MeshTile stacked = LatticeSample();
  stacked.vertex_count = 49;
  EXPECT_TRUE(stacked.Validate().ok());
  MeshTile too_many = LatticeSample();
  too_many.vertex_count = static_cast<std::uint32_t>(kMaxTilePoints + 1);
  EXPECT_FALSE(too_many.Validate().ok());
}

TEST(MeshTile, DecodeRejectsDamagedBlobs) {
  auto blob = EncodeMeshTile(LatticeSample());
  ASSERT_TRUE(blob.ok());
  std::vector<std::uint8_t> flipped = *blob;
  flipped[flipped.size() / 2] ^= 0x20;
  EXPECT_EQ(DecodeMeshTile(flipped).status().code(), StatusCode::kCorruption);
  const std::vector<std::uint8_t> truncated(blob->begin(), blob->begin() + blob->size() / 2);
  EXPECT_EQ(DecodeMeshTile(truncated).status().code(), StatusCode::kCorruption);
  EXPECT_EQ(DecodeMeshTile({}).status().code(), StatusCode::kCorruption);
}

}  // namespace
}  // namespace asbuilt
