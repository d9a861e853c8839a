// QueryPointsInBox: the stored points of an archive inside a world-frame box, across scans, with
// a limit and a decimation step — what the query API's `points` call answers.
//
// Owns: choosing the tiles a box can touch and filtering their points. Per scan, the box's
// corners are taken into the scanner frame (inverse pose); the azimuth and zenith ranges its
// scanner-frame bounding box spans (from the origin; the whole sphere when the origin is inside)
// pick the tiles whose cells' nominal directions come within kPruneMarginCells of those ranges;
// every point of those tiles is then tested exactly in the world frame. A scan without an angular
// lattice (its angles could not be estimated) has every tile read.
// Order: scans by id, their tiles in key order (row-major), points in tile order; the step
// counts the points inside the box in that order across scans (the 1st, (1+step)th, ...).
// Flags (PointQuery::flags): the `mixed` layer's tile is read beside each points tile that has one
// (a scan never flagged, or a tile the visitor has not reached, gives the points tile's flags).
// Memory: the answer (29 bytes a point, 32 with colour, one more with flags) plus one decoded
// tile.
// Thread-safety: reads one snapshot; safe beside a writer.
#pragma once

#include <atomic>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "index/projection.hpp"
#include "index/tile_grid.hpp"
#include "storage/archive_meta.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

// A point's nominal cell direction and its own may differ by this many cells (a structured
// lattice is fitted to the measured angles at ingest; binned cells are exact to half a cell).
inline constexpr int kPruneMarginCells = 8;

struct WorldBox {
  Vec3 min{}, max{};  // inclusive
  bool Contains(const Vec3& p) const {
    return p[0] >= min[0] && p[0] <= max[0] && p[1] >= min[1] && p[1] <= max[1] && p[2] >= min[2] &&
           p[2] <= max[2];
  }
};

// The tiles of a scan a world box can touch, as tile rows × tile columns: those whose cells'
// nominal directions come within kPruneMarginCells of the directions the box spans from the
// scanner (every tile when nothing can be pruned: no angular lattice, a camera, the scanner inside
// the box); `none` when the box misses the scan's bounding box. A point inside the box lies in a
// selected tile. What QueryPointsInBox reads, and what a mesh export of a box visits.
struct BoxTiles {
  std::vector<bool> rows, cols;
  bool none = false;
  bool Contains(TileCoord tile) const { return !none && rows[tile.row] && cols[tile.col]; }
};
BoxTiles TilesNearBox(const ScanInfo& scan, const TileGrid& grid, const WorldBox& box);

struct PointQuery {
  WorldBox box;
  std::vector<std::string> scans;  // ids or names; empty: every scan
  std::uint64_t limit = 1000000;   // points returned at most
  std::uint32_t step = 1;          // keep every step-th point inside the box
  // Each point's flags too (ScanPointSet::flags): its points tile's, with kFlagMixedPixel where
  // the scan's `mixed` layer (`asbuilt mixed`, algorithms/mixed_pixels.hpp) flags it.
  bool flags = false;
};

struct ScanPointSet {
  std::uint32_t scan = 0;
  std::vector<double> x, y, z;      // world frame, metres
  std::vector<float> intensity;     // 0..1
  std::vector<std::uint8_t> rgb;    // 3 per point when the scan has colour, else empty
  std::vector<std::uint8_t> flags;  // 1 per point when the query asked for flags, else empty
  std::size_t size() const { return x.size(); }
};

struct PointQueryResult {
  std::uint64_t snapshot = 0;       // the LMDB transaction read
  std::vector<ScanPointSet> scans;  // scans with points in the box, by id
  bool truncated = false;           // the limit stopped the query before the last point
  std::uint64_t tiles_read = 0;
  std::uint64_t points() const;
};

// Bytes one answered point occupies (coordinates, intensity, colour).
inline constexpr std::uint64_t kQueryPointBytes = 3 * 8 + 4;

// kInvalidArgument for a box with min > max or non-finite corners, a zero step or limit;
// kNotFound for a scan that is not in the archive; kCorruption for a tile that does not decode;
// kCancelled when `cancel` turns true (checked between tiles).
Result<PointQueryResult> QueryPointsInBox(const TileStore& store, const PointQuery& query,
                                          const std::atomic<bool>* cancel = nullptr);
// The same query over several stores seen as one archive — a federated archive's base and
// shards (engine/archive/archive_federation.hpp), which hold disjoint scans: scans of every
// store in id order, the step and the limit counted across them, so the answer is the merged
// archive's but for `snapshot` (the first store's). REQUIRES: at least one store.
Result<PointQueryResult> QueryPointsInBox(std::span<const TileStore* const> stores,
                                          const PointQuery& query,
                                          const std::atomic<bool>* cancel = nullptr);

}  // namespace asbuilt
