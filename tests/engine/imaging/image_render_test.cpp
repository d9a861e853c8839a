// Rendering of a synthetic scan whose every cell is known: the reflectance formula (seed 000 §1)
// pixel by pixel, no-return cells, the percentile stretch, the Mercator image, bounded memory,
// perspective views and their pick maps, picking, the tile pyramid and the normals layer.
#include "engine/imaging/image_render.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <set>

#include "engine/imaging/image_pyramid.hpp"
#include "engine/imaging/image_shading.hpp"
#include "engine/imaging/pick.hpp"
#include "engine/imaging/pyramid_tile.hpp"
#include "engine/imaging/view_render.hpp"
#include "index/perspective.hpp"
#include "index/tile_grid.hpp"
#include "storage/layer_tile.hpp"
#include "storage/point_tile.hpp"
#include "tests/engine/imaging/synthetic_scan.hpp"
#include "tests/support/png_file.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::Png;
using testing::TempDir;

using namespace synthetic_scan;  // NOLINT: the scan these tests render

// PNGs read back with libpng's reader (the test kit's), failing the test when one does not read.
Png ReadPng(const std::string& path) {
  std::string error;
  Png png = testing::ReadPng(path, &error);
  if (!error.empty()) ADD_FAILURE() << error;
  return png;
}

std::uint8_t ExpectedReflectance(std::uint32_t c, const Shading& s) {
  // Seed 000 §1: 1 + round(254·(ln I − L_lo)/(L_hi − L_lo)), no return 0.
  const double l = std::log(IntensityOf(c) / 65535.0);
  return static_cast<std::uint8_t>(
      1 + std::lround(254 * std::clamp((l - s.lo) / (s.hi - s.lo), 0.0, 1.0)));
}

// The image of the synthetic scan at its grid's size: pixel x shows column kColumns − 1 − x (the
// grid's azimuth grows along its columns; images show it growing to the left).
std::uint32_t ColumnAtX(std::uint32_t x) {
  return kColumns - 1 - x;
}

TEST(ImageRender, EveryPixelOfTheReflectanceImageFollowsTheFormula) {
  Fixture f;
  f.Build();
  auto store = f.Open();
  ImageOptions options;
  options.size = {kColumns, kRows};
  options.percentiles = Percentiles{0, 100};  // min..max
  options.output = f.dir.Sub("r.png");
  const auto summary = RenderImage(*store, f.scan, options, nullptr);
  ASSERT_TRUE(summary.ok()) << summary.status().ToString();
  EXPECT_NEAR(summary->shading.lo, std::log(200 / 65535.0), 1e-6);
  EXPECT_NEAR(summary->shading.hi, std::log((200 + 300 * 199) / 65535.0), 1e-6);
  const Png png = ReadPng(options.output);
  ASSERT_EQ(png.width, kColumns);
  ASSERT_EQ(png.height, kRows);
  ASSERT_EQ(png.channels, 1u);
  for (std::uint32_t r = 0; r < kRows; ++r)
    for (std::uint32_t x = 0; x < kColumns; ++x) {
      const std::uint32_t c = ColumnAtX(x);
      ASSERT_EQ(png.at(x, r), Returns(c, r) ? ExpectedReflectance(c, summary->shading) : 0)
          << c << "," << r;
    }
  EXPECT_EQ(png.at(ColumnAtX(0), 1), 1);      // the darkest return is 1, not the no-return 0
  EXPECT_EQ(png.at(ColumnAtX(199), 1), 255);  // the brightest
}

TEST(ImageRender, ByDefaultTheImageKeepsTheAngularAspectAndStretchesRobustly) {
  Fixture f;
  f.Build();
  auto store = f.Open();
  ImageOptions options;
  options.output = f.dir.Sub("d.png");
  const auto summary = RenderImage(*store, f.scan, options, nullptr);
  ASSERT_TRUE(summary.ok()) << summary.status().ToString();
  // 1.8° columns and 1.5° rows: 200 pixels across, 100 · 1.5 / 1.8 = 83 down.
  EXPECT_EQ(summary->size.width, 200u);
  EXPECT_EQ(summary->size.height, 83u);
  const Png png = ReadPng(options.output);
  EXPECT_EQ(png.height, 83u);
  // The 1st and 99th percentiles, not the extremes: columns about 2 and 197 of 0..199.
  const auto robust = ComputeShading(*store, f.scan, ImageKind::kReflectance, kDefaultStretch, 1);
  ASSERT_TRUE(robust.ok());
  EXPECT_DOUBLE_EQ(summary->shading.lo, robust->lo);
  EXPECT_DOUBLE_EQ(summary->shading.hi, robust->hi);
  EXPECT_NEAR((std::exp(robust->lo) * 65535 - 200) / 300, 2, 1);
  EXPECT_NEAR((std::exp(robust->hi) * 65535 - 200) / 300, 197, 1);
  // A name that promises another format is refused before any work.
  ImageOptions jpeg;
  jpeg.output = f.dir.Sub("x.jpg");
  const auto refused = RenderImage(*store, f.scan, jpeg, nullptr);
  EXPECT_EQ(refused.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(refused.status().message().find("PNG"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(jpeg.output));
}

TEST(ImageRender, PercentilesStretchBetweenThemAndClipOutside) {
  Fixture f;
  f.Build();
  auto store = f.Open();
  const auto full = ComputeShading(*store, f.scan, ImageKind::kReflectance, Percentiles{0, 100}, 1);
  ASSERT_TRUE(full.ok());
  EXPECT_NEAR(full->lo, std::log(200 / 65535.0), 1e-9);
  EXPECT_NEAR(full->hi, std::log((200 + 300 * 199) / 65535.0), 1e-9);
  ImageOptions options;
  options.percentiles = Percentiles{25, 75};
  options.size = {kColumns, kRows};
  options.output = f.dir.Sub("p.png");
  const auto summary = RenderImage(*store, f.scan, options, nullptr);
  ASSERT_TRUE(summary.ok());
  // Intensity grows with the column, so the quartiles are about columns 50 and 150.
  const double q_lo = std::exp(summary->shading.lo) * 65535,
               q_hi = std::exp(summary->shading.hi) * 65535;
  EXPECT_NEAR((q_lo - 200) / 300, 50, 1.5);
  EXPECT_NEAR((q_hi - 200) / 300, 150, 1.5);
  const Png png = ReadPng(options.output);
  EXPECT_EQ(png.at(ColumnAtX(10), 1), 1);
  EXPECT_EQ(png.at(ColumnAtX(190), 1), 255);
  EXPECT_GT(png.at(ColumnAtX(100), 1), 1);
  EXPECT_LT(png.at(ColumnAtX(100), 1), 255);
  EXPECT_FALSE(ComputeShading(*store, f.scan, ImageKind::kNormals, Percentiles{1, 99}, 1).ok());
}

TEST(ImageRender, SampledStretchComesFromAFewTilesAndAGivenShadingSkipsThePass) {
  Fixture f;
  f.Build();
  auto store = f.Open();
  // 7 x 4 tiles of 32: a sample of the grid's size or more is the whole pass.
  const auto exact = ComputeShading(*store, f.scan, ImageKind::kReflectance, std::nullopt, 1);
  ASSERT_TRUE(exact.ok());
  for (const std::uint32_t sample : {28u, 1000u}) {
    const auto all =
        ComputeShading(*store, f.scan, ImageKind::kReflectance, std::nullopt, 1, sample);
    ASSERT_TRUE(all.ok());
    EXPECT_DOUBLE_EQ(all->lo, exact->lo) << sample;
    EXPECT_DOUBLE_EQ(all->hi, exact->hi) << sample;
  }
  // Half the tiles: the same answer each time, its percentiles within a tile's columns of the
  // whole pass's (intensity grows with the column).
  const auto half = ComputeShading(*store, f.scan, ImageKind::kReflectance, std::nullopt, 1, 14);
  const auto again = ComputeShading(*store, f.scan, ImageKind::kReflectance, std::nullopt, 1, 14);
  ASSERT_TRUE(half.ok());
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(half->lo, again->lo);
  EXPECT_EQ(half->hi, again->hi);
  const auto column = [](double l) { return (std::exp(l) * 65535 - 200) / 300; };
  EXPECT_NEAR(column(half->lo), column(exact->lo), kTile / 2.0);
  EXPECT_NEAR(column(half->hi), column(exact->hi), kTile / 2.0);
  EXPECT_NE(half->hi - half->lo, exact->hi - exact->lo);  // a sample, not the pass
  // The image's stretch_tiles is that sample; a shading given to it is used as it is.
  ImageOptions options;
  options.size = {kColumns, kRows};
  options.stretch_tiles = 14;
  options.output = f.dir.Sub("s.png");
  const auto sampled = RenderImage(*store, f.scan, options, nullptr);
  ASSERT_TRUE(sampled.ok()) << sampled.status().ToString();
  EXPECT_EQ(sampled->shading.lo, half->lo);
  EXPECT_EQ(sampled->shading.hi, half->hi);
  Shading given;
  given.lo = std::log(10000 / 65535.0);
  given.hi = std::log(40000 / 65535.0);
  options.shading = given;
  options.output = f.dir.Sub("g.png");
  const auto shaded = RenderImage(*store, f.scan, options, nullptr);
  ASSERT_TRUE(shaded.ok());
  EXPECT_EQ(shaded->shading.lo, given.lo);
  const Png png = ReadPng(options.output);
  for (const std::uint32_t c : {10u, 60u, 100u, 190u})
    EXPECT_EQ(png.at(ColumnAtX(c), 1), ExpectedReflectance(c, given)) << c;
}

TEST(ImageRender, MercatorAndScaledImagesSampleTheCellUnderEachPixel) {
  Fixture f;
  f.Build();
  auto store = f.Open();
  for (const ImageProjection projection :
       {ImageProjection::kEquirect, ImageProjection::kMercator}) {
    ImageOptions options;
    options.projection = projection;
    options.size = {317, 203};
    options.output = f.dir.Sub("m.png");
    const auto summary = RenderImage(*store, f.scan, options, nullptr);
    ASSERT_TRUE(summary.ok()) << summary.status().ToString();
    const Png png = ReadPng(options.output);
    const ScanLattice lattice = ScanLattice::FromScan(f.scan).value();
    const auto mercator = MercatorProjection::Create(lattice, 317, 203).value();
    const auto equirect = EquirectProjection::Create(lattice, 317, 203).value();
    for (std::uint32_t y = 0; y < 203; ++y) {
      for (std::uint32_t x = 0; x < 317; ++x) {
        const PixelPos p{x + 0.5, y + 0.5};
        const auto cell = lattice.NearestCell(
            projection == ImageProjection::kMercator ? mercator.CellAt(p) : equirect.CellAt(p));
        ASSERT_TRUE(cell);
        const std::uint8_t expected = Returns(cell->column, cell->row)
                                          ? ExpectedReflectance(cell->column, summary->shading)
                                          : 0;
        ASSERT_EQ(png.at(x, y), expected) << x << "," << y;
      }
    }
  }
}

TEST(ImageRender, ResidentTilesStayWithinTwoTileRowsWhateverTheImageSize) {
  Fixture f;
  f.Build();
  auto store = f.Open();
  // Dense channels: log intensity and range, 4 bytes each per cell, two rows of tiles.
  const std::uint64_t two_tile_rows = 2ull * kTile * kColumns * 8;
  std::uint64_t peaks[2] = {};
  int i = 0;
  for (const ImageSize size : {ImageSize{4000, 2000}, ImageSize{100, 50}}) {
    ImageOptions options;
    options.size = size;
    options.sampling = Sampling::kBilinear;
    options.output = f.dir.Sub("big.png");
    const auto summary = RenderImage(*store, f.scan, options, nullptr);
    ASSERT_TRUE(summary.ok());
    EXPECT_LE(summary->peak_window_bytes, two_tile_rows);
    EXPECT_EQ(summary->tiles_read, 28u);  // each of the 4 × 7 tiles read once
    peaks[i++] = summary->peak_window_bytes;
  }
  EXPECT_EQ(peaks[0], peaks[1]);
  // A budget below two tile rows is refused with a clear error rather than exceeded.
  ImageOptions tight;
  tight.memory_bytes = 1000;
  tight.output = f.dir.Sub("tight.png");
  const auto refused = RenderImage(*store, f.scan, tight, nullptr);
  EXPECT_EQ(refused.status().code(), StatusCode::kUnsupported);
  EXPECT_FALSE(std::filesystem::exists(tight.output));
}

TEST(ImageRender, NormalsAndConfidenceNeedTheNormalsLayerAndRenderIt) {
  Fixture f;
  f.Build();
  {
    auto store = f.Open();
    ImageOptions options;
    options.kind = ImageKind::kNormals;
    options.output = f.dir.Sub("n.png");
    const auto missing = RenderImage(*store, f.scan, options, nullptr);
    EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
    EXPECT_NE(missing.status().message().find("'normals'"), std::string::npos);
  }
  Fixture g;
  g.Build(/*normals=*/true);
  auto store = g.Open();
  ImageOptions options;
  options.kind = ImageKind::kNormals;
  options.size = {kColumns, kRows};
  options.output = g.dir.Sub("n.png");
  ASSERT_TRUE(RenderImage(*store, g.scan, options, nullptr).ok());
  const Png normals = ReadPng(options.output);
  ASSERT_EQ(normals.channels, 3u);
  options.kind = ImageKind::kConfidence;
  options.output = g.dir.Sub("k.png");
  const auto shaded = RenderImage(*store, g.scan, options, nullptr);
  ASSERT_TRUE(shaded.ok()) << shaded.status().ToString();
  // The confidence (r / 100, rows 0..99) is stretched between its 1st and 99th percentiles.
  const Shading& k = shaded->shading;
  EXPECT_NEAR(k.lo, 0.01, 0.005);
  EXPECT_NEAR(k.hi, 0.98, 0.005);
  const Png confidence = ReadPng(options.output);
  const ScanLattice lattice = ScanLattice::FromScan(g.scan).value();
  for (std::uint32_t r = 0; r < kRows; r += 3) {
    for (std::uint32_t x = 0; x < kColumns; x += 7) {
      const std::uint32_t c = ColumnAtX(x);
      if (!Returns(c, r)) {
        EXPECT_EQ(normals.at(x, r, 0) + normals.at(x, r, 1) + normals.at(x, r, 2), 0);
        EXPECT_EQ(confidence.at(x, r), 0);
        continue;
      }
      const Vec3 d = UnitDirection(lattice.AnglesAt({double(c), double(r)}));
      for (std::uint32_t j = 0; j < 3; ++j)
        EXPECT_EQ(normals.at(x, r, j), 1 + std::lround(127 * (1 - d[j]))) << c << "," << r;
      const double t =
          std::clamp((static_cast<float>(r) / 100.0f - k.lo) / (k.hi - k.lo), 0.0, 1.0);
      EXPECT_EQ(confidence.at(x, r), 1 + static_cast<int>(254 * t + 0.5)) << c << "," << r;
    }
  }
}

TEST(ImageRender, ViewPickMapHoldsEachPixelsPointOnItsRay) {
  Fixture f;
  f.Build();
  auto store = f.Open();
  const auto camera = PerspectiveCamera::Create(30 * kDeg, 10 * kDeg, 60 * kDeg, 120, 80).value();
  for (const Sampling sampling : {Sampling::kNearest, Sampling::kBilinear}) {
    ViewOptions options;
    options.sampling = sampling;
    options.output = f.dir.Sub("v.png");
    options.pick_map = f.dir.Sub("v.bin");
    const auto summary = RenderView(*store, f.scan, camera, options, nullptr);
    ASSERT_TRUE(summary.ok()) << summary.status().ToString();
    std::ifstream in(options.pick_map, std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
    ASSERT_EQ(bytes.size(), kPickMapHeaderBytes + 120 * 80 * 12);
    EXPECT_EQ(std::memcmp(bytes.data(), "ASBPICK\0", 8), 0);
    std::uint32_t words[4];
    std::memcpy(words, bytes.data() + 8, 16);
    EXPECT_EQ(words[0], 1u);
    EXPECT_EQ(words[1], 120u);
    EXPECT_EQ(words[2], 80u);
    EXPECT_EQ(words[3], 3u);
    double angles[3];
    std::memcpy(angles, bytes.data() + 24, 24);
    EXPECT_NEAR(angles[0], 30, 1e-12);
    EXPECT_NEAR(angles[1], 10, 1e-12);
    EXPECT_NEAR(angles[2], 60, 1e-12);
    const Png png = ReadPng(options.output);
    const ScanLattice lattice = ScanLattice::FromScan(f.scan).value();
    std::uint64_t with_point = 0;
    for (std::uint32_t y = 0; y < 80; ++y) {
      for (std::uint32_t x = 0; x < 120; ++x) {
        float p[3];
        std::memcpy(p, bytes.data() + kPickMapHeaderBytes + (std::size_t{y} * 120 + x) * 12, 12);
        const Vec3 ray = camera.RayAt({x + 0.5, y + 0.5});
        const CellCoord cell = *lattice.NearestCell(lattice.CellAt(AnglesOf(ray)));
        EXPECT_EQ(std::isnan(p[0]), !Returns(cell.column, cell.row)) << x << "," << y;
        EXPECT_EQ(png.at(x, y) == 0, !Returns(cell.column, cell.row));
        if (std::isnan(p[0])) continue;
        ++with_point;
        const Vec3 point{p[0], p[1], p[2]};
        if (sampling == Sampling::kNearest) {
          // The nearest cell's measured point, within the cell's angular half-diagonal.
          EXPECT_LT(AngleBetween(point, ray), 1.2 * kDeg);
          EXPECT_NEAR(std::hypot(p[0], p[1], p[2]), RangeOf(cell.row), 1e-3);
        } else {
          EXPECT_LT(AngleBetween(point, ray), 1e-6);  // on the pixel's own ray
        }
      }
    }
    EXPECT_EQ(with_point, summary->pixels_with_point);
    EXPECT_GT(with_point, 8000u);
  }
}

TEST(ImageRender, PickFindsTheCellInADirectionAcrossTheSeamAndMeetsSurfaces) {
  Fixture f;
  f.Build();
  auto store = f.Open();
  const ScanLattice lattice = ScanLattice::FromScan(f.scan).value();
  for (const CellCoord cell : {CellCoord{0, 50}, CellCoord{199, 49}, CellCoord{77, 3}}) {
    const Vec3 ray = UnitDirection(lattice.AnglesAt({double(cell.column), double(cell.row)}));
    const auto pick = Pick(*store, f.scan, ray, 2, std::nullopt);
    ASSERT_TRUE(pick.ok());
    ASSERT_TRUE(pick->point);
    EXPECT_EQ(pick->point->cell, cell);
    EXPECT_NEAR(pick->point->range, RangeOf(cell.row), 1e-3);
    EXPECT_FLOAT_EQ(pick->point->intensity, IntensityOf(cell.column) / 65535.0f);
    const Vec3& s = pick->point->position;
    EXPECT_NEAR(pick->world[0], -s[1] + 10, 1e-12);  // the pose: 90° about z, then moved
    EXPECT_NEAR(pick->world[1], s[0] + 20, 1e-12);
    EXPECT_NEAR(pick->world[2], s[2] + 1.5, 1e-12);
  }
  // A cell without a return: the nearest returned neighbour in the window, none with window 0.
  const Vec3 hole = UnitDirection(lattice.AnglesAt({13, 0}));
  const auto near_hole = Pick(*store, f.scan, hole, 1, std::nullopt);
  ASSERT_TRUE(near_hole->point);
  EXPECT_NE(near_hole->point->cell, (CellCoord{13, 0}));
  EXPECT_LE(std::abs(int(near_hole->point->cell.column) - 13), 1);
  EXPECT_FALSE(Pick(*store, f.scan, hole, 0, std::nullopt)->point);
  // Base surfaces (seed 000 §5.1): the plane x = 2 and a vertical cylinder of radius 3.
  const Vec3 ray = UnitDirection({20 * kDeg, 80 * kDeg});
  const auto plane = Pick(*store, f.scan, ray, 2, ParsePlane("1,0,0,-2").value());
  ASSERT_TRUE(plane->surface_distance);
  EXPECT_NEAR(plane->surface_scanner[0], 2, 1e-12);
  EXPECT_NEAR(AngleBetween(plane->surface_scanner, ray), 0, 1e-12);
  const auto cylinder = Pick(*store, f.scan, ray, 2, ParseCylinder("0,0,-5,0,0,2,3").value());
  ASSERT_TRUE(cylinder->surface_distance);
  EXPECT_NEAR(std::hypot(cylinder->surface_scanner[0], cylinder->surface_scanner[1]), 3, 1e-12);
  EXPECT_FALSE(IntersectRay({-1, 0, 0}, ParsePlane("1,0,0,-2").value()));  // behind the scanner
  EXPECT_FALSE(IntersectRay({0, 0, 1}, ParseCylinder("0,0,0,0,0,1,3").value()));  // along the axis
  // From inside an offset cylinder the ray meets its far wall.
  const auto far = IntersectRay({1, 0, 0}, ParseCylinder("1,0,0,0,0,1,2").value());
  ASSERT_TRUE(far);
  EXPECT_NEAR(*far, 3, 1e-12);
  EXPECT_FALSE(ParsePlane("0,0,0,1").ok());
  EXPECT_FALSE(ParseCylinder("0,0,0,0,0,1,-1").ok());
  EXPECT_FALSE(ParsePlane("1,2,3").ok());
}

TEST(ImageRender, PyramidTilesAreTransparentWhereThereIsNoReturn) {
  Fixture f;
  f.Build();
  auto store = f.Open();
  PyramidOptions options;
  options.directory = f.dir.Sub("tiles");
  const auto plan = PlanImagePyramid(f.scan, options);
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  const auto summary = WriteImagePyramid(*store, f.scan, options, *plan, nullptr);
  ASSERT_TRUE(summary.ok()) << summary.status().ToString();
  EXPECT_EQ(summary->max_zoom, 0);  // 200 columns fit in the 256 pixels of zoom 0
  EXPECT_EQ(summary->tiles_written, 1u);
  const Png top = ReadPng(f.dir.Sub("tiles/0/0/0.png"));
  ASSERT_EQ(top.width, 256u);
  ASSERT_EQ(top.channels, 2u);
  const ScanLattice lattice = ScanLattice::FromScan(f.scan).value();
  std::uint64_t opaque = 0, checked = 0;
  for (std::uint32_t y = 0; y < 256; ++y) {
    for (std::uint32_t x = 0; x < 256; ++x) {
      const CellPos cell = lattice.CellAt(web_map::AnglesAt(0, {x + 0.5, y + 0.5}));
      const auto nearest = lattice.NearestCell(cell);
      const bool has = nearest && Returns(nearest->column, nearest->row);
      EXPECT_EQ(top.at(x, y, 1), has ? 255 : 0) << x << "," << y;
      if (has) {
        EXPECT_EQ(top.at(x, y, 0), ExpectedReflectance(nearest->column, summary->shading));
        ++checked;
      }
      opaque += top.at(x, y, 1) != 0;
    }
  }
  EXPECT_GT(checked, 10000u);
  // Zoom 2: 16 tiles, a 4 × 4 mean pyramid above; rows below −60° latitude are empty.
  options.directory = f.dir.Sub("tiles2");
  options.max_zoom = 2;
  const auto deeper_plan = PlanImagePyramid(f.scan, options);
  ASSERT_TRUE(deeper_plan.ok()) << deeper_plan.status().ToString();
  const auto deeper = WriteImagePyramid(*store, f.scan, options, *deeper_plan, nullptr);
  ASSERT_TRUE(deeper.ok());
  EXPECT_TRUE(std::filesystem::exists(f.dir.Sub("tiles2/2/3/1.png")));
  EXPECT_FALSE(std::filesystem::exists(f.dir.Sub("tiles2/2/0/3.png")));
  EXPECT_EQ(deeper->tiles_written, 1u + 4u + 12u);
  EXPECT_GT(opaque, 0u);
}

// Tiles with a return of `dir`/zoom, as (x, y).
std::set<std::pair<std::uint32_t, std::uint32_t>> TilesOn(const std::string& dir, int zoom) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> tiles;
  const std::filesystem::path level = std::filesystem::path(dir) / std::to_string(zoom);
  if (!std::filesystem::exists(level)) return tiles;
  for (const auto& column : std::filesystem::directory_iterator(level))
    for (const auto& file : std::filesystem::directory_iterator(column.path()))
      tiles.insert({static_cast<std::uint32_t>(std::stoul(column.path().filename().string())),
                    static_cast<std::uint32_t>(std::stoul(file.path().stem().string()))});
  return tiles;
}

TEST(ImageRender, PyramidCoversTheScansExtentAcrossTheAzimuthSeam) {
  // A 20° × 30° scan from azimuth 170° to 190° (across ±180°, x = 0 of the web map).
  Fixture f;
  f.scan.columns = 40;
  f.scan.rows = 30;
  f.scan.azimuth_wraps = false;
  f.scan.azimuth_start = 170.25 * kDeg;
  f.scan.azimuth_step = 0.5 * kDeg;
  f.scan.zenith_start = 60.5 * kDeg;
  f.scan.zenith_step = 1 * kDeg;
  f.Build();
  auto store = f.Open();
  PyramidOptions options;
  options.directory = f.dir.Sub("seam");
  options.max_zoom = 5;
  const auto plan = PlanImagePyramid(f.scan, options);
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  const PyramidLevel& deepest = plan->levels.back();
  // 20° of the 8192-pixel turn are 455 pixels: 3 tile columns at most, wrapping round x = 0.
  EXPECT_LE(deepest.columns, 3u);
  EXPECT_GT(deepest.x0 + deepest.columns, 32u);
  EXPECT_LE(deepest.rows, 4u);
  const auto summary = WriteImagePyramid(*store, f.scan, options, *plan, nullptr);
  ASSERT_TRUE(summary.ok()) << summary.status().ToString();
  // Every pixel of the zoom-5 tiles in and around the rectangle, against the lattice.
  const ScanLattice lattice = ScanLattice::FromScan(f.scan).value();
  const auto deep = TilesOn(options.directory, 5);
  std::set<std::pair<std::uint32_t, std::uint32_t>> expected;
  for (std::int64_t ty = std::int64_t{deepest.y0} - 1; ty <= deepest.y0 + deepest.rows; ++ty)
    for (std::int64_t t = -1; t <= deepest.columns; ++t) {
      if (ty < 0 || ty >= 32) continue;
      const auto tx = static_cast<std::uint32_t>((deepest.x0 + t + 32) % 32);
      const auto y0 = static_cast<std::uint32_t>(ty);
      const bool inside = deep.count({tx, y0}) > 0;
      const Png png = inside ? ReadPng(options.directory + "/5/" + std::to_string(tx) + "/" +
                                       std::to_string(y0) + ".png")
                             : Png{};
      bool any = false;
      for (std::uint32_t y = 0; y < 256; ++y)
        for (std::uint32_t x = 0; x < 256; ++x) {
          const PixelPos p{tx * 256.0 + x + 0.5, y0 * 256.0 + y + 0.5};
          const auto cell = lattice.NearestCell(lattice.CellAt(web_map::AnglesAt(5, p)));
          const bool has = cell && Returns(cell->column, cell->row);
          any = any || has;
          if (inside) {
            ASSERT_EQ(png.at(x, y, 1), has ? 255 : 0) << tx << "/" << y0 << " " << x << "," << y;
            if (has) {
              ASSERT_EQ(png.at(x, y, 0), ExpectedReflectance(cell->column, summary->shading));
            }
          }
        }
      if (any) expected.insert({tx, y0});
    }
  EXPECT_EQ(deep, expected);
  EXPECT_GE(deep.size(), 2u);  // on both sides of the seam
  // Every coarser zoom has a tile exactly where one of the deepest's falls.
  for (int zoom = 0; zoom < 5; ++zoom) {
    std::set<std::pair<std::uint32_t, std::uint32_t>> parents;
    for (const auto& [x, y] : deep)
      parents.insert({x >> (5 - zoom), y >> (5 - zoom)});
    EXPECT_EQ(TilesOn(options.directory, zoom), parents) << "zoom " << zoom;
  }
  EXPECT_LE(summary->tiles_written, plan->tiles());
}

TEST(ImageRender, APyramidTileOnDemandIsTheTileThePyramidWritesAtItsDeepestZoom) {
  // The seam scan above: zoom 5's tiles on both sides of x = 0, each asked for on its own.
  Fixture f;
  f.scan.columns = 40;
  f.scan.rows = 30;
  f.scan.azimuth_wraps = false;
  f.scan.azimuth_start = 170.25 * kDeg;
  f.scan.azimuth_step = 0.5 * kDeg;
  f.scan.zenith_start = 60.5 * kDeg;
  f.scan.zenith_step = 1 * kDeg;
  f.Build();
  auto store = f.Open();
  PyramidOptions options;
  options.directory = f.dir.Sub("pyramid");
  options.max_zoom = 5;
  const auto plan = PlanImagePyramid(f.scan, options);
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  const auto summary = WriteImagePyramid(*store, f.scan, options, *plan, nullptr);
  ASSERT_TRUE(summary.ok()) << summary.status().ToString();
  const auto written = TilesOn(options.directory, 5);
  ASSERT_GE(written.size(), 2u);
  const PyramidLevel& deepest = plan->levels.back();
  std::size_t compared = 0;
  for (std::uint32_t ty = deepest.y0; ty < deepest.y0 + deepest.rows; ++ty)
    for (std::uint32_t t = 0; t < deepest.columns; ++t) {
      const std::uint32_t tx = (deepest.x0 + t) % 32;
      const auto tile = RenderPyramidTile(*store, f.scan, summary->shading, {5, tx, ty});
      ASSERT_TRUE(tile.ok()) << tile.status().ToString();
      ASSERT_EQ(tile->has_value(), written.count({tx, ty}) > 0) << tx << "/" << ty;
      if (!tile->has_value()) continue;
      std::ifstream in(
          options.directory + "/5/" + std::to_string(tx) + "/" + std::to_string(ty) + ".png",
          std::ios::binary);
      const std::vector<std::uint8_t> file((std::istreambuf_iterator<char>(in)),
                                           std::istreambuf_iterator<char>());
      EXPECT_EQ(**tile, file) << tx << "/" << ty;
      ++compared;
    }
  EXPECT_EQ(compared, written.size());
  // Far from the scan: no tile, and nothing read; outside the level: an error naming it.
  const auto empty = RenderPyramidTile(*store, f.scan, summary->shading, {5, 16, 16});
  ASSERT_TRUE(empty.ok());
  EXPECT_FALSE(empty->has_value());
  const auto outside = RenderPyramidTile(*store, f.scan, summary->shading, {2, 4, 0});
  ASSERT_FALSE(outside.ok());
  EXPECT_NE(outside.status().message().find("outside zoom 2"), std::string::npos);
  // Range, as grey + alpha, has returns where the reflectance has.
  const auto range_shading = ComputeShading(*store, f.scan, ImageKind::kRange, std::nullopt, 0);
  ASSERT_TRUE(range_shading.ok());
  const auto [rx, ry] = *written.begin();
  const auto range = RenderPyramidTile(*store, f.scan, *range_shading, {5, rx, ry});
  ASSERT_TRUE(range.ok() && range->has_value());
}

TEST(ImageRender, PyramidPlanRefusesBandsBeyondTheMemoryAndNamesAZoomThatFits) {
  Fixture f;  // a full turn: every zoom's band is the sphere's width
  PyramidOptions options;
  options.max_zoom = 16;
  options.memory_bytes = 1ull << 30;
  const auto plan = PlanImagePyramid(f.scan, options);
  ASSERT_FALSE(plan.ok());
  EXPECT_NE(plan.status().message().find("--max-zoom 10 fits"), std::string::npos)
      << plan.status().message();
  options.max_zoom = 10;
  const auto fits = PlanImagePyramid(f.scan, options);
  ASSERT_TRUE(fits.ok()) << fits.status().ToString();
  EXPECT_EQ(fits->levels.back().columns, 1024u);
}

}  // namespace
}  // namespace asbuilt

namespace asbuilt {
namespace {

// Seed 001 Fig 4.5a's colour map: blue inside the model, white on it, red outside, saturating at
// ±K_s; no value is the no-return black.
TEST(ImageShading, DistanceIsADivergingRampOverPlusMinusTheScale) {
  Shading shading;
  shading.kind = ImageKind::kDistance;
  shading.lo = -0.1;
  shading.hi = 0.1;
  ASSERT_EQ(PixelBytes(ImageKind::kDistance), 3);
  const auto shade = [&](float k) {
    std::array<std::uint8_t, 3> rgb{};
    shading.Shade(&k, rgb.data());
    return rgb;
  };
  EXPECT_EQ(shade(0), (std::array<std::uint8_t, 3>{255, 255, 255}));
  EXPECT_EQ(shade(-0.1f), (std::array<std::uint8_t, 3>{1, 1, 255}));
  EXPECT_EQ(shade(-5), (std::array<std::uint8_t, 3>{1, 1, 255}));
  EXPECT_EQ(shade(0.1f), (std::array<std::uint8_t, 3>{255, 1, 1}));
  EXPECT_EQ(shade(0.05f), (std::array<std::uint8_t, 3>{255, 128, 128}));
  std::array<std::uint8_t, 3> none{9, 9, 9};
  shading.Shade(nullptr, none.data());
  EXPECT_EQ(none, (std::array<std::uint8_t, 3>{0, 0, 0}));
  EXPECT_EQ(ParseImageKind("distance").value(), ImageKind::kDistance);
  EXPECT_EQ(ChannelOf(ImageKind::kDistance), CellChannel::kDistance);
}

}  // namespace
}  // namespace asbuilt
