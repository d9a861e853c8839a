// Projections of a scan's angular grid: cell ↔ angles ↔ image pixel, for the equirectangular
// image, the Mercator image (latitude clamped) and the web-map (z/x/y) tiling of the sphere.
//
// Owns: the continuous coordinates every image of a scan is computed in, and their conventions.
// - Angles (seed 000 §3.2): azimuth θ = atan2(y, x), zenith φ = acos(z / r) in the scanner frame;
//   direction (cosθ sinφ, sinθ sinφ, cosφ).
// - CellPos: continuous cell coordinates, (c, r) integral at the centre of cell (c, r). The scan's
//   nominal angles (ScanInfo, estimated at ingest) are those of the cell centres:
//   θ = azimuth_start + c·Δθ, φ = zenith_start + r·Δφ (a structured scan's grid is its lattice).
// - PixelPos: continuous image coordinates, pixel (i, j) covers [i, i+1) × [j, j+1), centre
//   (i + ½, j + ½); x to the right, y down.
// - Orientation, for every image and view whatever the scan's lattice direction: as seen from
//   the scanner, like a photograph taken from it — zenith up (the smallest zenith at the top)
//   and azimuth increasing to the LEFT (looking outward with z up, counter-clockwise azimuth
//   runs leftwards). A grid whose Δθ > 0 is therefore mirrored into the image (x runs against
//   its columns) and one whose Δφ < 0 (an E57 whose rows run bottom to top) is flipped.
// - Equirect image W × H: the grid resampled linearly, c = x'·columns/W − ½, r = y'·rows/H − ½
//   with x' = W − x when Δθ > 0 (else x) and y' = H − y when Δφ < 0 (else y).
// - Mercator image W × H (seed 000 §3.1): x as the equirect image; y linear in the Mercator
//   ordinate m(φ) = ln tan(π/4 + λ/2) of latitude λ = π/2 − φ, with λ clamped to ±max_latitude
//   (85° by default), between the grid's top (smallest zenith) and bottom edges:
//   m(y) = m_top + (y/H)(m_bottom − m_top), λ = 2 atan(exp m) − π/2.
// - Web-map tiling (the slippy-map convention, 256 px tiles): zoom z is N = 256·2^z pixels square
//   over the whole sphere; θ = π − 2π x/N (azimuth increasing to the left, as every image),
//   λ = atan(sinh(π(1 − 2y/N))), so |λ| ≤ 85.0511°.
// Thread-safety: immutable value types and pure functions.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "index/tile_grid.hpp"
#include "storage/archive_meta.hpp"
#include "storage/status.hpp"

namespace asbuilt {

using Vec3 = std::array<double, 3>;

struct Angles {
  double azimuth = 0;  // θ, radians
  double zenith = 0;   // φ, radians
};

struct CellPos {
  double column = 0;  // continuous; integral at cell centres
  double row = 0;
};

struct PixelPos {
  double x = 0;  // continuous; pixel i covers [i, i + 1)
  double y = 0;
};

// (cosθ sinφ, sinθ sinφ, cosφ), seed 000 §3.2.
Vec3 UnitDirection(Angles angles);
// θ = atan2(y, x) in (−π, π], φ = acos(z/|d|) in [0, π]; (0, 0) for the zero vector.
Angles AnglesOf(const Vec3& direction);
// The angle in (−π, π].
double WrapAzimuth(double angle);
// The angle between two non-zero vectors, radians.
double AngleBetween(const Vec3& a, const Vec3& b);

// A scan's grid as a lattice of directions: cell centres ↔ angles. Usually angular (a scanner's
// sweep: θ linear in the column, φ in the row, with the azimuth wrap); for a camera's organized
// cloud a pinhole (ScanInfo::camera: cell (c, r) sees the camera's ray (u, v, 1), v = (r − cy)/fy,
// u = (c − cx − skew·v)/fx, which in the scanner frame, x along the optical axis and z up, is
// (1, −u, −v)),
// whose rows and columns are the camera's and whose image is its picture, column 0 at the left.
class ScanLattice {
 public:
  // kUnsupported unless both steps are finite and non-zero and the starts are finite (a scan
  // whose angles could not be estimated at ingest, e.g. a single column); kInvalidArgument for an
  // empty grid.
  static Result<ScanLattice> Create(std::uint32_t columns, std::uint32_t rows, double azimuth_start,
                                    double azimuth_step, double zenith_start, double zenith_step,
                                    bool wraps);
  // kInvalidArgument unless fx, fy > 0 and the principal point is finite.
  static Result<ScanLattice> Pinhole(std::uint32_t columns, std::uint32_t rows,
                                     const PinholeCamera& camera);
  // The scan's camera lattice where it has one, else its angular one.
  static Result<ScanLattice> FromScan(const ScanInfo& scan);

  // θ = θ0 + c·Δθ (wrapped into (−π, π]), φ = φ0 + r·Δφ; a camera's: the angles of its ray.
  Angles AnglesAt(CellPos cell) const;
  // The inverse. The column is reduced modulo the turn (2π/|Δθ| columns): into [−½, columns − ½)
  // when the scan wraps (a direction in the sliver a slightly short turn leaves is given to the
  // nearer edge), otherwise to the representative nearest the grid's middle column. A camera's:
  // the pixel the direction projects to (NaN behind the camera).
  CellPos CellAt(Angles angles) const;
  // Inside the grid's cells: rows in [−½, rows − ½) and, unless the scan wraps, columns alike.
  bool Contains(CellPos cell) const;
  // The integer cell at (column, row) with the azimuth wrap applied, or none outside the grid.
  std::optional<CellCoord> Cell(std::int64_t column, std::int64_t row) const;
  // The cell whose centre is nearest, or none outside the grid.
  std::optional<CellCoord> NearestCell(CellPos cell) const;

  std::uint32_t columns() const { return columns_; }
  std::uint32_t rows() const { return rows_; }
  bool wraps() const { return wraps_; }
  double azimuth_start() const { return azimuth_start_; }
  double azimuth_step() const { return azimuth_step_; }
  double zenith_start() const { return zenith_start_; }
  double zenith_step() const { return zenith_step_; }
  // Columns in one full turn of azimuth, 2π/|Δθ|.
  double turn_columns() const { return turn_columns_; }
  // A camera's lattice: its steps are those at the principal point (−1/fx, 1/fy: column 0 at
  // the left, row 0 at the top of every image, as the camera's picture).
  const std::optional<PinholeCamera>& camera() const { return camera_; }

 private:
  std::uint32_t columns_ = 0, rows_ = 0;
  bool wraps_ = false;
  double azimuth_start_ = 0, azimuth_step_ = 0, zenith_start_ = 0, zenith_step_ = 0;
  double turn_columns_ = 0;
  std::optional<PinholeCamera> camera_;
};

// The equirectangular image of a scan: its grid resampled to width × height.
class EquirectProjection {
 public:
  // kInvalidArgument for a zero size.
  static Result<EquirectProjection> Create(const ScanLattice& lattice, std::uint32_t width,
                                           std::uint32_t height);
  CellPos CellAt(PixelPos pixel) const;
  PixelPos PixelAt(CellPos cell) const;
  Angles AnglesAt(PixelPos pixel) const { return lattice_.AnglesAt(CellAt(pixel)); }
  // The pixel position of a direction (the column reduced as ScanLattice::CellAt does).
  PixelPos PixelAt(Angles angles) const { return PixelAt(lattice_.CellAt(angles)); }
  // The separable parts: the column of image x and the row of image y.
  double ColumnAt(double x) const;
  double RowAt(double y) const;

  const ScanLattice& lattice() const { return lattice_; }
  std::uint32_t width() const { return width_; }
  std::uint32_t height() const { return height_; }

 private:
  ScanLattice lattice_;
  std::uint32_t width_ = 0, height_ = 0;
};

// The Mercator image of a scan (seed 000 §3.1) with the latitude clamped to ±max_latitude.
class MercatorProjection {
 public:
  static constexpr double kDefaultMaxLatitude = 85.0 * 3.14159265358979323846 / 180.0;

  // kInvalidArgument for a zero size or max_latitude outside (0, 89.9°]; kUnsupported when the
  // whole grid lies beyond the latitude limit (its image would have no height) or the lattice is
  // a camera's (its rows are not of one zenith).
  static Result<MercatorProjection> Create(const ScanLattice& lattice, std::uint32_t width,
                                           std::uint32_t height,
                                           double max_latitude = kDefaultMaxLatitude);

  // m(φ) = ln tan(π/4 + λ/2), λ = π/2 − φ clamped to ±max_latitude.
  double Ordinate(double zenith) const;
  // The inverse on the clamped range: φ = π/2 − (2 atan(exp m) − π/2).
  static double ZenithOfOrdinate(double ordinate);

  Angles AnglesAt(PixelPos pixel) const;
  CellPos CellAt(PixelPos pixel) const { return lattice_.CellAt(AnglesAt(pixel)); }
  PixelPos PixelAt(Angles angles) const;
  double ColumnAt(double x) const;
  double RowAt(double y) const;

  const ScanLattice& lattice() const { return lattice_; }
  std::uint32_t width() const { return width_; }
  std::uint32_t height() const { return height_; }
  double max_latitude() const { return max_latitude_; }

 private:
  ScanLattice lattice_;
  std::uint32_t width_ = 0, height_ = 0;
  double max_latitude_ = kDefaultMaxLatitude;
  double top_ = 0, bottom_ = 0;  // Mercator ordinates of the image's top and bottom edges
};

// The web-map (slippy map, z/x/y) tiling of the sphere: 256-pixel tiles, zoom z is 2^z × 2^z
// tiles. Pixel coordinates are those of the whole zoom level.
namespace web_map {
inline constexpr std::uint32_t kTileSize = 256;
inline constexpr int kMaxZoom = 16;
// Pixels along each side of zoom level z: 256·2^z.
std::uint64_t LevelSize(int zoom);
Angles AnglesAt(int zoom, PixelPos pixel);
PixelPos PixelAt(int zoom, Angles angles);
// The smallest zoom whose pixels are no wider than the lattice's columns (at most kMaxZoom).
int NativeZoom(const ScanLattice& lattice);
}  // namespace web_map

}  // namespace asbuilt
