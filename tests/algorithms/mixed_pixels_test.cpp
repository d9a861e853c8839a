// The mixed-pixel test on lattice lines (algorithms/mixed_pixels.hpp): a veil between a near and
// a far surface is mixed; a step seen on both sides, a grazing surface and a thin object are not.
#include "algorithms/mixed_pixels.hpp"

#include <gtest/gtest.h>

namespace asbuilt {
namespace {

LatticeLine Line(std::initializer_list<double> ranges) {
  LatticeLine line;
  int k = 0;
  for (const double r : ranges)
    line[k++] = r < 0 ? std::nullopt : std::optional<double>(r);
  return line;
}

TEST(MixedPixels, ARangeBetweenANearAndAFarSurfaceIsMixed) {
  const MixedPixelOptions options;
  // A pipe at 5 m in front of a wall at 8 m; the cell at the silhouette reports 6.3 m.
  EXPECT_TRUE(IsMixedAlongLine(Line({5.0, 5.001, 5.002, 6.3, 8.0, 8.001, 8.002}), options));
  // The same seen the other way along the line.
  EXPECT_TRUE(IsMixedAlongLine(Line({8.002, 8.001, 8.0, 6.3, 5.002, 5.001, 5.0}), options));
  // A veil two cells wide, in either order, tested from each of its cells.
  EXPECT_TRUE(IsMixedAlongLine(Line({5.0, 5.001, 5.002, 7.1, 6.0, 8.0, 8.001}), options));
  EXPECT_TRUE(IsMixedAlongLine(Line({5.0, 5.001, 7.1, 6.0, 8.0, 8.001, 8.002}), options));
}

TEST(MixedPixels, AStepSeenOnBothSidesIsNotMixed) {
  const MixedPixelOptions options;
  // The near surface's last cell and the far surface's first: each lies on its surface.
  EXPECT_FALSE(IsMixedAlongLine(Line({5.0, 5.001, 5.002, 5.003, 8.0, 8.001, 8.002}), options));
  EXPECT_FALSE(IsMixedAlongLine(Line({5.0, 5.001, 5.002, 8.0, 8.001, 8.002, 8.003}), options));
  // A mixed pixel within min_gap of a surface lies on it, nearly: not told apart.
  EXPECT_FALSE(IsMixedAlongLine(Line({5.0, 5.001, 5.002, 5.015, 8.0, 8.001, 8.002}), options));
}

TEST(MixedPixels, AGrazingSurfaceAndAThinObjectAreNotMixed) {
  const MixedPixelOptions options;
  // A floor far away: the range grows by ~1.7 m a cell, smoothly.
  EXPECT_FALSE(IsMixedAlongLine(Line({24.0, 25.6, 27.3, 29.1, 31.0, 33.0, 35.1}), options));
  // A pipe one cell wide at 6 m before a wall at 8 m: nearer than both neighbours.
  EXPECT_FALSE(IsMixedAlongLine(Line({8.0, 8.001, 8.002, 6.0, 8.003, 8.004, 8.005}), options));
  // A surface one cell wide beside the veil (the cell past the near neighbour is the far one):
  // the near side's own step is as large as the jump.
  EXPECT_FALSE(IsMixedAlongLine(Line({8.0, 8.001, 5.0, 6.3, 8.0, 8.001, 8.002}), options));
  // No return on one side.
  EXPECT_FALSE(IsMixedAlongLine(Line({5.0, 5.001, -1, 6.3, 8.0, 8.001, 8.002}), options));
}

TEST(MixedPixels, AFaceSeenEdgeOnGoesOnAlongTheEdgeAndIsNoVeil) {
  const MixedPixelOptions options;
  // Along the row: a wall at 8 m, then a column's flange seen edge on (3.0 m, one cell), the
  // flange's tip at 2.85 m and the web behind it: the row alone reads a veil.
  const LatticeLine row = Line({8.0, 8.001, 8.002, 3.0, 2.85, 2.851, 2.852});
  ASSERT_TRUE(IsMixedAlongLine(row, options));
  // Up the column the flange's face goes on: its cells above and below within a centimetre.
  EXPECT_FALSE(IsMixedPixel(row, Line({2.97, 2.98, 2.99, 3.0, 3.01, 3.02, 3.03}), options));
  // A veil's neighbours along the edge are mixed in other shares of the two surfaces.
  EXPECT_TRUE(IsMixedPixel(row, Line({2.85, 6.1, 4.4, 3.0, 7.2, 2.85, 5.0}), options));
  // One neighbour along the edge alike is not enough (a veil's share may repeat once).
  EXPECT_TRUE(IsMixedPixel(row, Line({2.85, 6.1, 3.01, 3.0, 7.2, 2.85, 5.0}), options));
}

TEST(MixedPixels, ABoxsSideSeenEdgeOnStepsAlongTheEdgeAsItsFrontDoes) {
  const MixedPixelOptions options;
  // A box's front face at 4.005 m, its side seen edge on 2.5 cm behind the front's edge, the wall
  // at 8 m; the scanner looks up at 30°: every surface there steps 1.3 cm from row to row.
  const LatticeLine row = Line({8.0, 8.001, 8.002, 4.03, 4.005, 4.006, 4.007});
  const LatticeLine up = Line({3.99, 4.003, 4.016, 4.03, 4.044, 4.058, 4.07});
  ASSERT_TRUE(IsMixedAlongLine(row, options));
  EXPECT_TRUE(IsMixedPixel(row, up, options));  // a quarter of the 2.5 cm jump alone: too tight
  const SurfaceStep front = [](int dc, int dr) {
    EXPECT_EQ(dc, 1);  // the near surface: the front face beside it
    EXPECT_EQ(dr, 0);
    return 0.013;
  };
  EXPECT_FALSE(IsMixedPixel(row, up, options, front));
}

TEST(MixedPixels, NoiseAsLargeAsTheJumpIsNoVeil) {
  MixedPixelOptions options;
  options.min_gap = 0.005;
  // σ ≈ 5 mm at range: steps of 8–10 mm either side and a 12 mm "jump" are noise.
  EXPECT_FALSE(
      IsMixedAlongLine(Line({40.0, 40.009, 40.001, 40.013, 40.025, 40.016, 40.026}), options));
}

}  // namespace
}  // namespace asbuilt
