// Round trips of every projection (cell ↔ angles ↔ pixel ↔ ray), the azimuth wrap, the poles and
// the straight-line property of perspective views (seed 000 §3.2).
#include "index/projection.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>

#include "index/perspective.hpp"

namespace asbuilt {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180;

// 360 × 150 cells of 1°: the simulator's default field (θ from 0°, φ from 0° to 150°), cell
// centres at half degrees as ingest estimates them.
ScanLattice FullTurn() {
  return ScanLattice::Create(360, 150, 0.5 * kDeg, kDeg, 0.5 * kDeg, kDeg, true).value();
}

TEST(Projection, DirectionAndAnglesRoundTripIncludingThePoles) {
  for (double zenith = 0; zenith <= 180; zenith += 7.5) {
    for (double azimuth = -179; azimuth <= 180; azimuth += 11) {
      const Angles a{azimuth * kDeg, zenith * kDeg};
      const Vec3 d = UnitDirection(a);
      EXPECT_NEAR(std::hypot(d[0], d[1], d[2]), 1, 1e-15);
      const Angles back = AnglesOf(d);
      EXPECT_NEAR(back.zenith, a.zenith, 1e-12);
      // At the poles every azimuth is the same direction.
      if (zenith > 0 && zenith < 180) {
        EXPECT_NEAR(WrapAzimuth(back.azimuth - a.azimuth), 0, 1e-12);
      }
      EXPECT_NEAR(AngleBetween(UnitDirection(back), d), 0, 1e-12);
    }
  }
  EXPECT_DOUBLE_EQ(WrapAzimuth(kPi), kPi);
  EXPECT_DOUBLE_EQ(WrapAzimuth(-kPi), kPi);
  EXPECT_NEAR(WrapAzimuth(3 * kPi + 0.25), -kPi + 0.25, 1e-12);
}

TEST(Projection, EveryCellRoundTripsThroughItsAngles) {
  for (const bool wraps : {true, false}) {
    for (const double azimuth_step : {kDeg, -kDeg}) {
      const auto lattice =
          ScanLattice::Create(360, 150, 10 * kDeg, azimuth_step, 0.5 * kDeg, kDeg, wraps).value();
      for (std::uint32_t r = 0; r < lattice.rows(); ++r) {
        for (std::uint32_t c = 0; c < lattice.columns(); ++c) {
          const CellPos cell{static_cast<double>(c), static_cast<double>(r)};
          const CellPos back = lattice.CellAt(lattice.AnglesAt(cell));
          ASSERT_NEAR(back.column, c, 1e-9) << c << "," << r << " wraps " << wraps;
          ASSERT_NEAR(back.row, r, 1e-9);
          const auto nearest = lattice.NearestCell(back);
          ASSERT_TRUE(nearest);
          EXPECT_EQ(*nearest, (CellCoord{c, r}));
        }
      }
    }
  }
}

TEST(Projection, AzimuthWrapsAcrossTheSeam) {
  const ScanLattice lattice = FullTurn();
  // Azimuth 0 is the left edge of column 0; just below it is the last column's right edge.
  EXPECT_EQ(*lattice.NearestCell(lattice.CellAt({0.001 * kDeg, 89.7 * kDeg})), (CellCoord{0, 89}));
  EXPECT_EQ(*lattice.NearestCell(lattice.CellAt({-0.001 * kDeg, 89.7 * kDeg})),
            (CellCoord{359, 89}));
  EXPECT_EQ(*lattice.NearestCell(lattice.CellAt({359.999 * kDeg, 89.7 * kDeg})),
            (CellCoord{359, 89}));
  // Integer cells past either end wrap in a full turn and fall off otherwise.
  EXPECT_EQ(*lattice.Cell(-1, 3), (CellCoord{359, 3}));
  EXPECT_EQ(*lattice.Cell(360, 3), (CellCoord{0, 3}));
  EXPECT_FALSE(lattice.Cell(0, 150));
  EXPECT_TRUE(lattice.Contains({359.4, 10}));
  EXPECT_TRUE(lattice.Contains({-7, 10}));  // any column of a full turn
  const auto partial = ScanLattice::Create(90, 150, 0.5 * kDeg, kDeg, 0.5 * kDeg, kDeg, false);
  EXPECT_FALSE(partial->Cell(-1, 3));
  EXPECT_FALSE(partial->Contains(partial->CellAt({200 * kDeg, 89.7 * kDeg})));
  // A direction on the far side of a partial scan lands nearest the grid's middle, outside it.
  const CellPos behind = partial->CellAt({-90 * kDeg, 90 * kDeg});
  EXPECT_NEAR(behind.column, -90.5, 1e-9);  // 135° before column 44.5, not 225° after
}

TEST(Projection, PolesMapToTheEdgeRows) {
  const ScanLattice lattice = FullTurn();
  // Zenith 0 is the top edge of row 0 whatever the azimuth.
  for (double azimuth = -180; azimuth < 180; azimuth += 45) {
    const CellPos cell = lattice.CellAt({azimuth * kDeg, 0});
    EXPECT_NEAR(cell.row, -0.5, 1e-12);
    EXPECT_EQ(lattice.NearestCell(cell)->row, 0u);
  }
  EXPECT_FALSE(lattice.NearestCell(lattice.CellAt({0, 151 * kDeg})));
}

TEST(Projection, EquirectPixelsAreCellsAtTheGridSizeAndRoundTripWhenScaled) {
  const ScanLattice lattice = FullTurn();
  const auto native = EquirectProjection::Create(lattice, 360, 150).value();
  for (std::uint32_t j = 0; j < 150; ++j) {
    for (std::uint32_t i = 0; i < 360; ++i) {
      // Azimuth grows along the columns (Δθ > 0) and to the left in the image: mirrored.
      const CellPos cell = native.CellAt({i + 0.5, j + 0.5});
      ASSERT_DOUBLE_EQ(cell.column, 359 - i);
      ASSERT_DOUBLE_EQ(cell.row, j);
    }
  }
  const auto scaled = EquirectProjection::Create(lattice, 1000, 333).value();
  for (std::uint32_t j = 0; j < 333; ++j) {
    for (std::uint32_t i = 0; i < 1000; ++i) {
      const PixelPos p{i + 0.5, j + 0.5};
      const PixelPos back = scaled.PixelAt(scaled.AnglesAt(p));
      ASSERT_NEAR(back.x, p.x, 1e-9) << i << "," << j;
      ASSERT_NEAR(back.y, p.y, 1e-9);
    }
  }
  EXPECT_FALSE(EquirectProjection::Create(lattice, 0, 10).ok());
}

TEST(Projection, MercatorRoundTripsAndStretchesTowardThePole) {
  const ScanLattice lattice = FullTurn();
  const auto mercator = MercatorProjection::Create(lattice, 720, 400).value();
  double previous_zenith = -1;
  for (std::uint32_t j = 0; j < 400; ++j) {
    for (std::uint32_t i = 0; i < 720; i += 7) {
      const PixelPos p{i + 0.5, j + 0.5};
      const Angles a = mercator.AnglesAt(p);
      const PixelPos back = mercator.PixelAt(a);
      ASSERT_NEAR(back.x, p.x, 1e-9);
      ASSERT_NEAR(back.y, p.y, 1e-8) << j;
    }
    const double zenith = mercator.AnglesAt({0.5, j + 0.5}).zenith;
    EXPECT_GT(zenith, previous_zenith);  // monotonic, top = smallest zenith
    previous_zenith = zenith;
  }
  // The clamp: the image starts at latitude 85°, not at the pole (row −½ is zenith 0).
  EXPECT_NEAR(mercator.AnglesAt({0, 0}).zenith, 5 * kDeg, 1e-12);
  EXPECT_NEAR(mercator.PixelAt(Angles{0, 0}).y, 0, 1e-9);
  EXPECT_NEAR(mercator.PixelAt(Angles{0, 150 * kDeg}).y, 400, 1e-9);
  // Conformal: rows near the horizon cover more zenith than rows near the clamp.
  const double near_top = mercator.AnglesAt({0, 2}).zenith - mercator.AnglesAt({0, 1}).zenith;
  const double middle = mercator.AnglesAt({0, 201}).zenith - mercator.AnglesAt({0, 200}).zenith;
  EXPECT_LT(near_top, middle);
  // m(φ) and its inverse.
  for (double zenith = 5; zenith <= 175; zenith += 5)
    EXPECT_NEAR(MercatorProjection::ZenithOfOrdinate(mercator.Ordinate(zenith * kDeg)),
                zenith * kDeg, 1e-12);
  // Above the limit the ordinate saturates.
  EXPECT_DOUBLE_EQ(mercator.Ordinate(1 * kDeg), mercator.Ordinate(3 * kDeg));
  const auto polar = ScanLattice::Create(360, 2, 0.5 * kDeg, kDeg, 0.5 * kDeg, kDeg, true).value();
  EXPECT_EQ(MercatorProjection::Create(polar, 10, 10).status().code(), StatusCode::kUnsupported);
}

TEST(Projection, WebMapPixelsRoundTripAtEveryZoom) {
  for (int zoom = 0; zoom <= 4; ++zoom) {
    const double n = static_cast<double>(web_map::LevelSize(zoom));
    for (double y = 0.5; y < n; y += n / 64) {
      for (double x = 0.5; x < n; x += n / 64) {
        const PixelPos back = web_map::PixelAt(zoom, web_map::AnglesAt(zoom, {x, y}));
        ASSERT_NEAR(back.x, x, 1e-8);
        ASSERT_NEAR(back.y, y, 1e-8);
      }
    }
  }
  const Angles corner = web_map::AnglesAt(0, {0, 0});
  EXPECT_NEAR(corner.azimuth, kPi, 1e-12);  // −180° wraps to 180°
  EXPECT_NEAR(90 * kDeg - corner.zenith, 85.0511287798 * kDeg, 1e-9);
  EXPECT_NEAR(web_map::AnglesAt(0, {128, 128}).zenith, 90 * kDeg, 1e-12);
  EXPECT_EQ(web_map::NativeZoom(FullTurn()), 1);  // 360 columns: 512 px at zoom 1
}

TEST(Projection, PerspectivePixelRayPixelRoundTripsIncludingThePoles) {
  for (const double pitch : {-90.0, -45.0, 0.0, 30.0, 89.0, 90.0}) {
    for (const double yaw : {-170.0, 0.0, 45.0, 180.0}) {
      const auto camera = PerspectiveCamera::Create(yaw * kDeg, pitch * kDeg, 75 * kDeg, 64, 48);
      ASSERT_TRUE(camera.ok()) << camera.status().ToString();
      for (std::uint32_t j = 0; j < 48; ++j) {
        for (std::uint32_t i = 0; i < 64; ++i) {
          const PixelPos p{i + 0.5, j + 0.5};
          const auto back = camera->PixelAt(camera->RayAt(p));
          ASSERT_TRUE(back);
          ASSERT_NEAR(back->x, p.x, 1e-9) << yaw << " " << pitch;
          ASSERT_NEAR(back->y, p.y, 1e-9);
        }
      }
      // The centre looks along (yaw, 90° − pitch); as seen from the scanner the image's right
      // is decreasing azimuth, its bottom increasing zenith.
      const Vec3 centre = camera->RayAt({32, 24});
      const Vec3 expected = UnitDirection({yaw * kDeg, (90 - pitch) * kDeg});
      EXPECT_NEAR(AngleBetween(centre, expected), 0, 1e-12);
      EXPECT_FALSE(camera->PixelAt({-centre[0], -centre[1], -centre[2]}));
      if (std::abs(pitch) < 90) {
        const Angles left = AnglesOf(camera->RayAt({0.5, 24})),
                     right = AnglesOf(camera->RayAt({63.5, 24}));
        EXPECT_LT(WrapAzimuth(right.azimuth - left.azimuth), 0);
        EXPECT_LT(AnglesOf(camera->RayAt({32, 0.5})).zenith,
                  AnglesOf(camera->RayAt({32, 47.5})).zenith);
      }
    }
  }
  // The horizontal field of view spans the image's width.
  const auto camera = PerspectiveCamera::Create(0, 0, 90 * kDeg, 100, 50).value();
  EXPECT_NEAR(AngleBetween(camera.RayAt({0, 25}), camera.RayAt({100, 25})), 90 * kDeg, 1e-12);
  EXPECT_FALSE(PerspectiveCamera::Create(0, 0, 175 * kDeg, 10, 10).ok());
  EXPECT_FALSE(PerspectiveCamera::Create(0, 91 * kDeg, 60 * kDeg, 10, 10).ok());
  EXPECT_FALSE(PerspectiveCamera::Create(0, 0, 60 * kDeg, 0, 10).ok());
}

// Distance of p from the line through a and b.
double DistanceToLine(PixelPos p, PixelPos a, PixelPos b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  return std::abs(dy * (p.x - a.x) - dx * (p.y - a.y)) / std::hypot(dx, dy);
}

TEST(Projection, StraightLinesStayStraightInAViewButCurveInTheEquirectImage) {
  // A horizontal 3D edge 4 m away, running across the view (seed 000 §3.2, Fig. 6).
  const Vec3 a{4, -3, 1.5}, b{4, 3, 1.5};
  const auto camera = PerspectiveCamera::Create(0, 10 * kDeg, 100 * kDeg, 800, 600).value();
  const auto image = EquirectProjection::Create(FullTurn(), 3600, 1500).value();
  const auto pa = *camera.PixelAt(a), pb = *camera.PixelAt(b);
  const PixelPos ea = image.PixelAt(AnglesOf(a)), eb = image.PixelAt(AnglesOf(b));
  double view_error = 0, equirect_error = 0;
  for (int i = 1; i < 100; ++i) {
    const double s = i / 100.0;
    const Vec3 p{a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]), a[2] + s * (b[2] - a[2])};
    view_error = std::max(view_error, DistanceToLine(*camera.PixelAt(p), pa, pb));
    PixelPos e = image.PixelAt(AnglesOf(p));
    if (e.x > 1800) e.x -= 3600;  // the edge crosses azimuth 0
    PixelPos ea2 = ea, eb2 = eb;
    if (ea2.x > 1800) ea2.x -= 3600;
    if (eb2.x > 1800) eb2.x -= 3600;
    equirect_error = std::max(equirect_error, DistanceToLine(e, ea2, eb2));
  }
  EXPECT_LT(view_error, 1e-6);
  EXPECT_GT(equirect_error, 20);
}

TEST(Projection, EveryImageLooksFromTheScannerWhateverTheLatticeDirection) {
  // Zenith up and azimuth increasing to the left, for grids running either way in both.
  for (const double da : {1.0, -1.0})
    for (const double dz : {1.0, -1.0}) {
      const ScanLattice lattice =
          ScanLattice::Create(90, 60, da > 0 ? -45 * kDeg : 44 * kDeg, da * kDeg,
                              dz > 0 ? 60 * kDeg : 119 * kDeg, dz * kDeg, false)
              .value();
      const auto equirect = EquirectProjection::Create(lattice, 180, 120).value();
      const auto mercator = MercatorProjection::Create(lattice, 180, 120, 85 * kDeg).value();
      const Angles a{10 * kDeg, 80 * kDeg}, left{20 * kDeg, 80 * kDeg}, below{10 * kDeg, 90 * kDeg};
      for (const auto& pixel :
           {std::function<PixelPos(Angles)>([&](Angles x) { return equirect.PixelAt(x); }),
            std::function<PixelPos(Angles)>([&](Angles x) { return mercator.PixelAt(x); })}) {
        EXPECT_LT(pixel(left).x, pixel(a).x) << da << " " << dz;
        EXPECT_NEAR(pixel(left).y, pixel(a).y, 1e-9);
        EXPECT_GT(pixel(below).y, pixel(a).y) << da << " " << dz;
      }
      const PixelPos p = equirect.PixelAt(a);
      const Angles back = equirect.AnglesAt(p);
      EXPECT_NEAR(back.azimuth, a.azimuth, 1e-12);
      EXPECT_NEAR(back.zenith, a.zenith, 1e-12);
    }
  // The web-map tiling too: azimuth to the left.
  EXPECT_LT(web_map::PixelAt(3, {20 * kDeg, 80 * kDeg}).x,
            web_map::PixelAt(3, {10 * kDeg, 80 * kDeg}).x);
  EXPECT_NEAR(web_map::AnglesAt(3, web_map::PixelAt(3, {10 * kDeg, 80 * kDeg})).azimuth, 10 * kDeg,
              1e-12);
}

TEST(Projection, ARegionOfTheEquirectImageBecomesAViewHoldingIt) {
  const auto image = EquirectProjection::Create(FullTurn(), 360, 150).value();
  const auto camera = PerspectiveCamera::FitRegion(image, {100, 40}, {160, 80}, 0, 0);
  ASSERT_TRUE(camera.ok()) << camera.status().ToString();
  EXPECT_EQ(camera->width(), 60u);
  // x = 130 is column 229.5 of the mirrored image: azimuth 230° = −130°.
  EXPECT_NEAR(camera->yaw(), -130 * kDeg, 1e-9);
  EXPECT_NEAR(camera->pitch(), 30 * kDeg, 1e-9);
  // Every point of the region's outline is inside the view, and the outline touches its border.
  double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9;
  for (int i = 0; i <= 60; ++i) {
    for (const PixelPos q :
         {PixelPos{100.0 + i, 40}, PixelPos{100.0 + i, 80}, PixelPos{100, 40 + i * 40.0 / 60},
          PixelPos{160, 40 + i * 40.0 / 60}}) {
      const auto p = camera->PixelAt(UnitDirection(image.AnglesAt(q)));
      ASSERT_TRUE(p);
      min_x = std::min(min_x, p->x);
      max_x = std::max(max_x, p->x);
      min_y = std::min(min_y, p->y);
      max_y = std::max(max_y, p->y);
    }
  }
  EXPECT_GE(min_x, -1e-6);
  EXPECT_LE(max_x, camera->width() + 1e-6);
  EXPECT_GE(min_y, -1e-6);
  EXPECT_LE(max_y, camera->height() + 1e-6);
  const double slack = std::min({std::abs(min_x), std::abs(max_x - camera->width()),
                                 std::abs(min_y), std::abs(max_y - camera->height())});
  EXPECT_LT(slack, 1.0);  // the field of view is no wider than the region needs
  // Across the seam of a full turn: u1 < u0.
  const auto seam = PerspectiveCamera::FitRegion(image, {350, 60}, {10, 90}, 320, 240);
  ASSERT_TRUE(seam.ok()) << seam.status().ToString();
  EXPECT_NEAR(WrapAzimuth(seam->yaw()), 0, 1e-9);
  EXPECT_FALSE(PerspectiveCamera::FitRegion(image, {10, 10}, {10, 20}, 0, 0).ok());
  EXPECT_FALSE(PerspectiveCamera::FitRegion(image, {0, 10}, {400, 20}, 0, 0).ok());
  EXPECT_FALSE(PerspectiveCamera::FitRegion(image, {0, 10}, {300, 140}, 0, 0).ok());  // too wide
}

TEST(Projection, LatticeRejectsScansWithoutAngles) {
  EXPECT_EQ(ScanLattice::Create(10, 10, 0, 0, 0, 0.1, false).status().code(),
            StatusCode::kUnsupported);
  EXPECT_EQ(ScanLattice::Create(0, 10, 0, 0.1, 0, 0.1, false).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace asbuilt
