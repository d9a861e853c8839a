#include "engine/points/point_query.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include "engine/imaging/pick.hpp"
#include "engine/run/first_error.hpp"
#include "engine/tiles/scan_reader.hpp"
#include "engine/tiles/tile_decode.hpp"
#include "engine/tiles/well_known_layers.hpp"
#include "index/tile_grid.hpp"
#include "storage/point_tile.hpp"

namespace asbuilt {
namespace {

constexpr double kPi = std::numbers::pi;

// The inverse of the pose's linear part and its translation: scanner = A⁻¹ (world − t).
struct InversePose {
  double m[9];
  Vec3 t;
};

std::optional<InversePose> Invert(const std::array<double, 16>& pose) {
  const double a = pose[0], b = pose[1], c = pose[2];
  const double d = pose[4], e = pose[5], f = pose[6];
  const double g = pose[8], h = pose[9], i = pose[10];
  const double det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
  if (!(std::abs(det) > 1e-12) || !std::isfinite(det)) return std::nullopt;
  InversePose inverse;
  const double s = 1 / det;
  const double m[9] = {(e * i - f * h) * s, (c * h - b * i) * s, (b * f - c * e) * s,
                       (f * g - d * i) * s, (a * i - c * g) * s, (c * d - a * f) * s,
                       (d * h - e * g) * s, (b * g - a * h) * s, (a * e - b * d) * s};
  std::copy(std::begin(m), std::end(m), inverse.m);
  inverse.t = {pose[3], pose[7], pose[11]};
  return inverse;
}

BoxTiles AllTiles(const TileGrid& grid) {
  return {std::vector<bool>(grid.tile_rows(), true), std::vector<bool>(grid.tile_cols(), true)};
}

}  // namespace

BoxTiles TilesNearBox(const ScanInfo& scan, const TileGrid& grid, const WorldBox& box) {
  const auto inverse = Invert(scan.pose);
  const auto lattice = ScanLattice::FromScan(scan);
  // A camera's rows and columns are not of one zenith and azimuth: nothing is pruned.
  if (!inverse || !lattice.ok() || lattice->camera()) return AllTiles(grid);
  // The scanner-frame bounding box of the world box's corners.
  Vec3 lo{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 w{(corner & 1 ? box.max : box.min)[0] - inverse->t[0],
                 (corner & 2 ? box.max : box.min)[1] - inverse->t[1],
                 (corner & 4 ? box.max : box.min)[2] - inverse->t[2]};
    for (int r = 0; r < 3; ++r) {
      const double v =
          inverse->m[3 * r] * w[0] + inverse->m[3 * r + 1] * w[1] + inverse->m[3 * r + 2] * w[2];
      lo[r] = std::min(lo[r], v);
      hi[r] = std::max(hi[r], v);
    }
  }
  BoxTiles selection{std::vector<bool>(grid.tile_rows(), false),
                     std::vector<bool>(grid.tile_cols(), false)};
  if (scan.stats.has_bbox) {
    const auto& b = scan.stats.bbox_scanner;
    for (int r = 0; r < 3; ++r)
      if (hi[r] < b[r] || lo[r] > b[3 + r]) {
        selection.none = true;
        return selection;
      }
  }
  const bool origin_inside =
      lo[0] <= 0 && hi[0] >= 0 && lo[1] <= 0 && hi[1] >= 0 && lo[2] <= 0 && hi[2] >= 0;
  if (origin_inside) return AllTiles(grid);
  // Horizontal distance from the z axis: nearest point of the xy rectangle and farthest corner.
  const double near_x = std::clamp(0.0, lo[0], hi[0]), near_y = std::clamp(0.0, lo[1], hi[1]);
  const double rho_min = std::hypot(near_x, near_y);
  const double rho_max = std::hypot(std::max(-lo[0], hi[0]), std::max(-lo[1], hi[1]));
  // φ = atan2(ρ, z) falls with z, and rises with ρ where z > 0 (falls where z < 0).
  const double zenith_min = std::atan2(hi[2] >= 0 ? rho_min : rho_max, hi[2]);
  const double zenith_max = std::atan2(lo[2] > 0 ? rho_max : rho_min, lo[2]);
  // Azimuth: a rectangle off the axis spans less than half a turn, its extremes at corners.
  double azimuth_centre = 0, azimuth_half = kPi;
  if (rho_min > 0) {
    azimuth_centre = std::atan2((lo[1] + hi[1]) / 2, (lo[0] + hi[0]) / 2);
    double low = 0, high = 0;
    for (int corner = 0; corner < 4; ++corner) {
      const double a = WrapAzimuth(
          std::atan2(corner & 2 ? hi[1] : lo[1], corner & 1 ? hi[0] : lo[0]) - azimuth_centre);
      low = std::min(low, a);
      high = std::max(high, a);
    }
    azimuth_centre = WrapAzimuth(azimuth_centre + (low + high) / 2);
    azimuth_half = (high - low) / 2;
  }
  const double zenith_centre = (zenith_min + zenith_max) / 2;
  const double zenith_half = (zenith_max - zenith_min) / 2;
  const double step_az = std::abs(lattice->azimuth_step()),
               step_ze = std::abs(lattice->zenith_step());
  const std::uint32_t t = grid.tile_size();
  for (std::uint16_t row = 0; row < grid.tile_rows(); ++row) {
    const double height = grid.TileHeight({row, 0});
    const double centre =
        lattice->zenith_start() + (row * double(t) + (height - 1) / 2) * lattice->zenith_step();
    const double half = (height / 2 + kPruneMarginCells) * step_ze;
    selection.rows[row] = std::abs(centre - zenith_centre) <= half + zenith_half;
  }
  for (std::uint16_t col = 0; col < grid.tile_cols(); ++col) {
    const double width = grid.TileWidth({0, col});
    const double centre =
        lattice->azimuth_start() + (col * double(t) + (width - 1) / 2) * lattice->azimuth_step();
    const double half = (width / 2 + kPruneMarginCells) * step_az;
    selection.cols[col] = half + azimuth_half >= kPi ||
                          std::abs(WrapAzimuth(centre - azimuth_centre)) <= half + azimuth_half;
  }
  return selection;
}

namespace {

Status CheckQuery(const PointQuery& query) {
  for (int r = 0; r < 3; ++r)
    if (!std::isfinite(query.box.min[r]) || !std::isfinite(query.box.max[r]) ||
        query.box.min[r] > query.box.max[r])
      return Status::InvalidArgument("the box needs finite corners with min <= max on each axis");
  if (query.step == 0) return Status::InvalidArgument("the decimation step must be at least 1");
  if (query.limit == 0) return Status::InvalidArgument("the point limit must be at least 1");
  return Status::Ok();
}

}  // namespace

std::uint64_t PointQueryResult::points() const {
  std::uint64_t total = 0;
  for (const ScanPointSet& set : scans)
    total += set.size();
  return total;
}

Result<PointQueryResult> QueryPointsInBox(const TileStore& store, const PointQuery& query,
                                          const std::atomic<bool>* cancel) {
  const TileStore* stores[] = {&store};
  return QueryPointsInBox(stores, query, cancel);
}

Result<PointQueryResult> QueryPointsInBox(std::span<const TileStore* const> stores,
                                          const PointQuery& query,
                                          const std::atomic<bool>* cancel) {
  ASBUILT_RETURN_IF_ERROR(CheckQuery(query));
  // One snapshot per store, each scan with the store that holds it (ids are disjoint).
  std::vector<ReadSnapshot> snapshots;
  std::vector<ScanInfo> all;
  std::vector<std::size_t> holder;  // of all[i], in snapshots
  for (const TileStore* store : stores) {
    ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store->Snapshot());
    ASBUILT_ASSIGN_OR_RETURN(std::vector<ScanInfo> some, ReadScans(snapshot));
    for (ScanInfo& scan : some) {
      all.push_back(std::move(scan));
      holder.push_back(snapshots.size());
    }
    snapshots.push_back(std::move(snapshot));
  }
  {  // by id, as one store lists them (FindScan's error lists them in this order)
    std::vector<std::size_t> order(all.size());
    for (std::size_t i = 0; i < order.size(); ++i)
      order[i] = i;
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return all[a].id < all[b].id; });
    std::vector<ScanInfo> sorted;
    std::vector<std::size_t> held;
    for (const std::size_t i : order) {
      sorted.push_back(std::move(all[i]));
      held.push_back(holder[i]);
    }
    all = std::move(sorted);
    holder = std::move(held);
  }
  std::vector<std::size_t> chosen;  // indices into all, by scan id
  if (query.scans.empty()) {
    for (std::size_t i = 0; i < all.size(); ++i)
      chosen.push_back(i);
  } else {
    for (const std::string& name : query.scans) {
      ASBUILT_ASSIGN_OR_RETURN(const ScanInfo scan, FindScan(all, name));
      const auto i = static_cast<std::size_t>(
          std::find_if(all.begin(), all.end(), [&](const ScanInfo& s) { return s.id == scan.id; }) -
          all.begin());
      if (std::find(chosen.begin(), chosen.end(), i) == chosen.end()) chosen.push_back(i);
    }
  }
  std::sort(chosen.begin(), chosen.end(),
            [&](std::size_t a, std::size_t b) { return all[a].id < all[b].id; });
  PointQueryResult result;
  result.snapshot = snapshots.front().txn_id();
  std::uint64_t inside = 0;  // points inside the box so far, for the step
  std::uint64_t kept = 0;
  for (const std::size_t i : chosen) {
    const ScanInfo& scan = all[i];
    ASBUILT_ASSIGN_OR_RETURN(
        const TileGrid grid,
        TileGrid::Create(scan.columns, scan.rows, scan.tile_size, scan.azimuth_wraps));
    const ScanReader reader(snapshots[holder[i]], scan, grid, {.recent = 0});
    const BoxTiles selection = TilesNearBox(scan, grid, query.box);
    if (selection.none) continue;
    ScanPointSet set;
    set.scan = scan.id;
    std::optional<LayerInfo> mixed;  // the scan's mixed-pixel flags, where stored
    if (query.flags) {
      ASBUILT_ASSIGN_OR_RETURN(mixed, reader.FindLayer(layers::kMixed));
    }
    for (std::uint16_t row = 0; row < grid.tile_rows() && !result.truncated; ++row) {
      if (!selection.rows[row]) continue;
      for (std::uint16_t col = 0; col < grid.tile_cols() && !result.truncated; ++col) {
        if (!selection.cols[col]) continue;
        if (CancelRequested(cancel)) return Status::Cancelled("point query cancelled");
        ASBUILT_ASSIGN_OR_RETURN(const std::optional<PointTile> tile,
                                 reader.ReadPoints({row, col}));
        if (!tile) continue;  // a tile without returns is not stored
        ++result.tiles_read;
        const bool colour = scan.has_colour && tile->rgb.size() == 3 * tile->size();
        LayerTile mixed_tile;
        const std::vector<std::uint8_t>* mixed_flags = nullptr;
        std::optional<std::span<const std::uint8_t>> stored;
        if (mixed) {
          ASBUILT_ASSIGN_OR_RETURN(stored, reader.Blob(mixed->id, {row, col}));
        }
        if (stored) {
          ASBUILT_ASSIGN_OR_RETURN(
              mixed_tile,
              reader.ReadValues(*mixed, {row, col}, static_cast<std::uint32_t>(tile->size())));
          ASBUILT_ASSIGN_OR_RETURN(mixed_flags, Uint8Channel(mixed_tile, channels::kFlags, 1));
        }
        for (std::size_t p = 0; p < tile->size(); ++p) {
          const Vec3 world = ToWorld(scan, tile->Position(p));
          if (!query.box.Contains(world)) continue;
          if (inside++ % query.step != 0) continue;
          if (kept == query.limit) {
            result.truncated = true;
            break;
          }
          ++kept;
          set.x.push_back(world[0]);
          set.y.push_back(world[1]);
          set.z.push_back(world[2]);
          set.intensity.push_back(static_cast<float>(tile->intensity[p]) / 65535.0f);
          if (colour) set.rgb.insert(set.rgb.end(), &tile->rgb[3 * p], &tile->rgb[3 * p + 3]);
          if (query.flags)
            set.flags.push_back(
                static_cast<std::uint8_t>(tile->flags[p] | (mixed_flags ? (*mixed_flags)[p] : 0)));
        }
      }
    }
    if (set.size() > 0) result.scans.push_back(std::move(set));
    if (result.truncated) break;
  }
  return result;
}

}  // namespace asbuilt
