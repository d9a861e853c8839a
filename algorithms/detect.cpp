#include "algorithms/detect.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <numeric>

#include "algorithms/detect_strip.hpp"
#include "engine/run/first_error.hpp"
#include "index/tile_grid.hpp"
#include "storage/blob_codec.hpp"
#include "storage/point_tile.hpp"

namespace asbuilt {
namespace {

constexpr double kDegree = std::numbers::pi / 180;

double Dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
double Distance(const Vec3& a, const Vec3& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}
// Step 3 over the pieces of every strip: merged into primitives, labels remapped to them.
class Merger {
 public:
  Merger(const DetectOptions& options, std::vector<StripResult>& strips)
      : o_(options), strips_(strips) {
    for (std::size_t s = 0; s < strips.size(); ++s) {
      for (RegionPiece& piece : strips[s].pieces) {
        pieces_.push_back(std::move(piece));
        strip_of_.push_back(s);
      }
      strips[s].pieces.clear();
    }
  }

 private:
  static double BoxGap(const DetectedPiece& a, const DetectedPiece& b) {
    double sum = 0;
    for (int k = 0; k < 3; ++k) {
      const double gap = std::max({0.0, a.box_min[k] - b.box_max[k], b.box_min[k] - a.box_max[k]});
      sum += gap * gap;
    }
    return std::sqrt(sum);
  }

  // Pieces of one surface may be this far apart: merge_gap, or half the smaller piece's size (a
  // wall seen between pilasters, a ceiling between arches; not two plinths metres apart).
  double MergeGap(const RegionPiece& a, const RegionPiece& b) const {
    auto size = [](const DetectedPiece& p) {
      return std::hypot(p.box_max[0] - p.box_min[0], p.box_max[1] - p.box_min[1],
                        p.box_max[2] - p.box_min[2]);
    };
    return std::max(o_.merge_gap, 0.5 * std::min(size(a.info), size(b.info)));
  }

  static double AxisAngle(const Vec3& a, const Vec3& b) {
    return std::acos(std::min(1.0, std::abs(Dot(a, b))));
  }

  // Distance from p to the line through `point` along unit `dir`.
  static double LineDistance(const Vec3& p, const Vec3& point, const Vec3& dir) {
    const Vec3 d{p[0] - point[0], p[1] - point[1], p[2] - point[2]};
    const double h = Dot(d, dir);
    return std::sqrt(std::max(0.0, Dot(d, d) - h * h));
  }

  // Same surface: the parameters agree within the tolerances (see the header).
  bool Compatible(const RegionPiece& a, const RegionPiece& b) const {
    if (a.type != b.type) return false;
    const Primitive &p = a.fit.primitive, &q = b.fit.primitive;
    const double tol = 2 * std::max(a.tolerance, b.tolerance);
    const double max_angle = 2 * kDegree;
    switch (a.type) {
      case PrimitiveType::kPlane:
        return AxisAngle(p.normal, q.normal) <= max_angle &&
               std::abs(SignedDistance(p, b.centroid)) <= tol &&
               std::abs(SignedDistance(q, a.centroid)) <= tol;
      case PrimitiveType::kCylinder: {
        const double t = std::max(tol, 0.03 * p.radius);
        return AxisAngle(p.axis_dir, q.axis_dir) <= max_angle &&
               std::abs(p.radius - q.radius) <= t &&
               LineDistance(q.axis_point, p.axis_point, p.axis_dir) <= t &&
               LineDistance(p.axis_point, q.axis_point, q.axis_dir) <= t;
      }
      case PrimitiveType::kCone: {
        const double t = std::max(tol, 0.03 * p.radius);
        return AxisAngle(p.axis_dir, q.axis_dir) <= max_angle &&
               std::abs(p.half_angle - q.half_angle) <= max_angle &&
               std::abs(SignedDistance(p, b.centroid)) <= t &&
               std::abs(SignedDistance(q, a.centroid)) <= t &&
               LineDistance(q.axis_point, p.axis_point, p.axis_dir) <= t;
      }
      case PrimitiveType::kSphere: {
        const double t = std::max(tol, 0.03 * p.radius);
        return Distance(p.center, q.center) <= t && std::abs(p.radius - q.radius) <= t;
      }
      case PrimitiveType::kTorus: {
        const double t = std::max(tol, 0.03 * p.major_radius);
        return Distance(p.center, q.center) <= t &&
               AxisAngle(p.axis_dir, q.axis_dir) <= max_angle &&
               std::abs(p.major_radius - q.major_radius) <= t &&
               std::abs(p.minor_radius - q.minor_radius) <= tol;
      }
    }
    return false;
  }

  // Whether nine tenths of a's sample lie on b's surface (b's tolerance, the angle tolerance).
  bool LiesOn(const RegionPiece& a, const RegionPiece& b) const {
    const double cos_angle = std::cos(o_.angle_tolerance_degrees * kDegree);
    std::size_t on = 0;
    for (std::size_t k = 0; k < a.points.size(); ++k) {
      const Vec3& p = a.points[k];
      on += std::abs(SignedDistance(b.fit.primitive, p)) <= b.tolerance &&
            std::abs(Dot(a.normals[k], SurfaceNormal(b.fit.primitive, p))) >= cos_angle;
    }
    return 10 * on >= 9 * a.points.size();
  }

  // Seed 000 §5.2: the cylinder's diameter estimated free on the joint sample, then refitted with
  // the nearest standard one within the tolerance (algorithms/snap_fit.hpp), from its surface.
  void Snap(DetectedPrimitive& prim, std::span<const Vec3> points,
            std::span<const Vec3> normals) const {
    FitOptions warm;
    warm.start = prim.fit.primitive;
    auto snapped = FitSnappedCylinder(points, normals, *o_.snap, warm);
    if (!snapped.ok()) {  // the free fit stands; the report says why it has no snap
      prim.snap_error = snapped.status().ToString();
      return;
    }
    if (snapped->snapped) prim.fit = *snapped->snapped;
    prim.snapped = std::move(snapped).value();
  }

 public:
  Status Merge(DetectResult& result) {
    const std::size_t n = pieces_.size();
    std::vector<std::size_t> parent(n);
    std::iota(parent.begin(), parent.end(), 0);
    auto root = [&](std::size_t x) {
      while (parent[x] != x)
        x = parent[x] = parent[parent[x]];
      return x;
    };
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) {
        if (pieces_[i].type != pieces_[j].type) continue;
        if (BoxGap(pieces_[i].info, pieces_[j].info) > MergeGap(pieces_[i], pieces_[j])) continue;
        if (!Compatible(pieces_[i], pieces_[j])) continue;
        parent[root(j)] = root(i);
      }
    // A piece of one type lying on a larger neighbour of another type is part of it: a short
    // cylinder grown along a torus's tube (an arch) before the torus was found beside it.
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j) {
        if (i == j || pieces_[i].type == pieces_[j].type ||
            pieces_[j].info.points <= pieces_[i].info.points)
          continue;
        if (BoxGap(pieces_[i].info, pieces_[j].info) > o_.merge_gap) continue;
        if (!LiesOn(pieces_[i], pieces_[j])) continue;
        parent[root(i)] = root(j);
        break;
      }
    std::vector<std::vector<std::size_t>> groups(n);
    for (std::size_t i = 0; i < n; ++i)
      groups[root(i)].push_back(i);
    std::vector<DetectedPrimitive> primitives;
    std::vector<std::vector<std::uint32_t>> labels_of;  // per primitive: its pieces' indices
    for (auto& group : groups) {
      if (group.empty()) continue;
      std::sort(group.begin(), group.end(), [&](std::size_t a, std::size_t b) {
        return pieces_[a].info.points > pieces_[b].info.points;
      });
      DetectedPrimitive prim;
      const RegionPiece& first = pieces_[group.front()];
      prim.fit = first.fit;
      prim.distance_tolerance = first.tolerance;
      std::vector<Vec3> points, normals;
      std::vector<std::uint32_t> labels;
      prim.box_min = first.info.box_min;
      prim.box_max = first.info.box_max;
      for (std::size_t i : group) {
        const RegionPiece& piece = pieces_[i];
        points.insert(points.end(), piece.points.begin(), piece.points.end());
        normals.insert(normals.end(), piece.normals.begin(), piece.normals.end());
        labels.push_back(static_cast<std::uint32_t>(i));
        prim.points += piece.info.points;
        prim.pieces.push_back(piece.info);
        prim.distance_tolerance = std::max(prim.distance_tolerance, piece.tolerance);
        for (int k = 0; k < 3; ++k) {
          prim.box_min[k] = std::min(prim.box_min[k], piece.info.box_min[k]);
          prim.box_max[k] = std::max(prim.box_max[k], piece.info.box_max[k]);
        }
      }
      if (group.size() > 1) {
        // From the largest piece's surface: the pieces describe one surface, and a cold start
        // (a torus's especially) may settle elsewhere.
        FitOptions warm;
        warm.start = first.fit.primitive;
        if (auto joint = FitPrimitive(first.type, points, normals, warm); joint.ok())
          prim.fit = *joint;
      }
      if (o_.snap && prim.fit.primitive.type == PrimitiveType::kCylinder)
        Snap(prim, points, normals);
      const Primitive& s = prim.fit.primitive;
      if (s.type == PrimitiveType::kCylinder || s.type == PrimitiveType::kCone) {
        prim.axial_min = INFINITY;
        prim.axial_max = -INFINITY;
        for (std::size_t i : group)
          for (const Vec3& e : {pieces_[i].axial_lo, pieces_[i].axial_hi}) {
            const double h =
                Dot({e[0] - s.axis_point[0], e[1] - s.axis_point[1], e[2] - s.axis_point[2]},
                    s.axis_dir);
            prim.axial_min = std::min(prim.axial_min, h);
            prim.axial_max = std::max(prim.axial_max, h);
          }
      }
      primitives.push_back(std::move(prim));
      labels_of.push_back(std::move(labels));
    }
    std::vector<std::size_t> order(primitives.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return primitives[a].points > primitives[b].points;
    });
    // Per strip: its labels' primitives (0 for a label kept by no piece: undone, discarded).
    std::vector<std::vector<std::uint32_t>> to_primitive(strips_.size());
    for (std::size_t k = 0; k < strips_.size(); ++k)
      to_primitive[k].assign(strips_[k].labels_end, 0);
    for (std::size_t rank = 0; rank < order.size(); ++rank) {
      DetectedPrimitive& prim = primitives[order[rank]];
      prim.id = static_cast<std::uint32_t>(rank + 1);
      for (std::uint32_t i : labels_of[order[rank]])
        to_primitive[strip_of_[i]][pieces_[i].label] = prim.id;
      result.primitives.push_back(std::move(prim));
    }
    // Tile by tile from the strips' labels into the packed result, so the scan's labels are never
    // all unpacked at once. Each tile is one strip's.
    const std::uint32_t tiles = strips_.empty() ? 0 : strips_.front().labels.tile_count();
    result.labels = DetectLabels(tiles);
    for (std::size_t k = 0; k < strips_.size(); ++k)
      for (std::uint32_t t = 0; t < tiles; ++t) {
        ASBUILT_ASSIGN_OR_RETURN(std::vector<std::uint32_t> labels, strips_[k].labels.Tile(t));
        if (labels.empty()) continue;
        for (std::uint32_t& label : labels)
          label = to_primitive[k][label];
        result.labels.Set(t, labels);
        strips_[k].labels.Set(t, {});
      }
    return Status::Ok();
  }

 private:
  const DetectOptions& o_;
  std::vector<StripResult>& strips_;
  std::vector<RegionPiece> pieces_;
  std::vector<std::size_t> strip_of_;
};
}  // namespace

Result<std::vector<std::uint32_t>> DetectLabels::Tile(std::uint32_t t) const {
  std::vector<std::uint32_t> labels(sizes_[t]);
  if (labels.empty()) return labels;
  std::vector<std::uint8_t> raw;
  const Status decoded = DecodeBlob(packed_[t], raw);
  if (!decoded.ok() || raw.size() != 4 * labels.size())
    return Status::Internal("the labels of tile " + std::to_string(t) +
                            " do not unpack: " + decoded.ToString());
  std::memcpy(labels.data(), raw.data(), raw.size());
  return labels;
}

void DetectLabels::Set(std::uint32_t t, std::span<const std::uint32_t> labels) {
  packed_bytes_ -= packed_[t].size();
  packed_[t].clear();
  sizes_[t] = static_cast<std::uint32_t>(labels.size());
  if (!labels.empty())
    packed_[t] = EncodeBlob(
        {reinterpret_cast<const std::uint8_t*>(labels.data()), 4 * labels.size()}, kTileZstdLevel);
  packed_[t].shrink_to_fit();
  packed_bytes_ += packed_[t].size();
}

namespace {

// Detection grows over the lattice (each cell's nearest point). A point stacked behind one
// (storage/point_tile.hpp) takes its cell's primitive when it lies on that primitive within
// the primitive's distance tolerance — a second return off the same surface, not the wall
// seen through a gap behind it.
Status LabelStackedPoints(SurfaceTiles& tiles, DetectResult& result) {
  for (std::uint32_t t = 0; t < result.labels.tile_count(); ++t) {
    ASBUILT_ASSIGN_OR_RETURN(std::vector<std::uint32_t> labels, result.labels.Tile(t));
    if (labels.empty()) continue;
    ASBUILT_ASSIGN_OR_RETURN(const auto tile, tiles.Tile(t));
    if (!tile) continue;
    std::uint32_t lattice_label = 0;
    bool changed = false;
    for (std::size_t i = 0; i < tile->size(); ++i) {
      if (i == 0 || tile->cells[i] != tile->cells[i - 1]) {
        lattice_label = labels[i];
        continue;
      }
      if (lattice_label == 0) continue;
      const DetectedPrimitive& prim = result.primitives[lattice_label - 1];
      if (std::abs(SignedDistance(prim.fit.primitive, tile->positions[i])) <=
          prim.distance_tolerance) {
        labels[i] = lattice_label;
        changed = true;
        ++result.stats.points_labelled;
      }
    }
    if (changed) result.labels.Set(t, labels);
  }
  return Status::Ok();
}

// kInvalidArgument when `budget` cannot hold the maps of a tile and its eight neighbours.
Status CheckBudget(const ScanInfo& scan, const DetectOptions& options, std::uint64_t budget) {
  const std::uint64_t tile_points = std::uint64_t{scan.tile_size} * scan.tile_size;
  const std::uint64_t needed = 9 * 8 * std::min(scan.stats.points, tile_points);
  if (needed > budget)
    return Status::InvalidArgument(
        "detection over scan " + std::to_string(scan.id) + " needs at least " +
        std::to_string((needed + (1 << 20) - 1) >> 20) +
        " MiB for the label maps of a tile and its eight neighbours (8 bytes a point, tiles of " +
        std::to_string(scan.tile_size) + "²) but is given " + std::to_string(budget >> 20) +
        " MiB: raise --memory");
  if (options.seed_stride == 0 || options.min_points == 0 || options.strip_points == 0)
    return Status::InvalidArgument(
        "seed stride, minimum region size and strip size must be positive");
  return Status::Ok();
}

// The strips of a scan: about strip_points points each, whole tile columns, from the scan's size
// alone (so the result does not depend on the threads that run them).
std::vector<StripRange> Strips(const ScanInfo& scan, std::uint32_t tile_cols,
                               const DetectOptions& options) {
  const std::uint64_t wanted = std::max<std::uint64_t>(1, scan.stats.points / options.strip_points);
  const auto count = static_cast<std::uint32_t>(std::min<std::uint64_t>(wanted, tile_cols));
  std::vector<StripRange> strips;
  for (std::uint32_t k = 0; k < count; ++k)
    strips.push_back({tile_cols * k / count, tile_cols * (k + 1) / count});
  return strips;
}

// Merges the strips' pieces and finishes the result.
Result<DetectResult> Finish(SurfaceTiles& tiles, const DetectOptions& options,
                            std::vector<StripResult>& strips) {
  DetectResult result;
  DetectStats& s = result.stats;
  for (const StripResult& strip : strips) {
    const DetectStats& t = strip.stats;
    s.plane_seeds += t.plane_seeds;
    s.curved_seeds += t.curved_seeds;
    s.regions += t.regions;
    s.undone_planes += t.undone_planes;
    s.edge_on += t.edge_on;
    s.points_labelled += t.points_labelled;
    s.maps_peak_bytes += t.maps_peak_bytes;
    s.maps_packs += t.maps_packs;
    s.tiles_decoded += t.tiles_decoded;
  }
  Merger merger(options, strips);
  ASBUILT_RETURN_IF_ERROR(merger.Merge(result));
  if (tiles.scan().stats.stacked > 0) ASBUILT_RETURN_IF_ERROR(LabelStackedPoints(tiles, result));
  s.points = tiles.scan().stats.points;
  return result;
}

}  // namespace

Result<DetectResult> DetectPrimitives(SurfaceTiles& tiles, const DetectOptions& options,
                                      std::uint64_t label_budget_bytes, ProgressReporter* progress,
                                      const std::atomic<bool>* cancel) {
  ASBUILT_RETURN_IF_ERROR(CheckBudget(tiles.scan(), options, label_budget_bytes));
  std::vector<StripResult> strips;
  for (const StripRange& strip : Strips(tiles.scan(), tiles.grid().tile_cols(), options)) {
    ASBUILT_ASSIGN_OR_RETURN(
        StripResult done, DetectStrip(tiles, options, strip, label_budget_bytes, progress, cancel));
    strips.push_back(std::move(done));
  }
  ASBUILT_ASSIGN_OR_RETURN(DetectResult result, Finish(tiles, options, strips));
  result.stats.tiles_decoded = tiles.tiles_decoded();
  return result;
}

Result<DetectResult> DetectPrimitives(const TileStore& store, const ScanInfo& scan,
                                      const DetectOptions& options, const DetectMemory& memory,
                                      int threads, ProgressReporter* progress,
                                      const std::atomic<bool>* cancel) {
  ASBUILT_ASSIGN_OR_RETURN(
      const TileGrid grid,
      TileGrid::Create(scan.columns, scan.rows, scan.tile_size, scan.azimuth_wraps));
  const std::vector<StripRange> ranges = Strips(scan, grid.tile_cols(), options);
  // Each strip running at once has its share of the budgets.
  const std::size_t running =
      std::max<std::size_t>(1, std::min<std::size_t>(ranges.size(), std::max(threads, 1)));
  const std::uint64_t maps_budget = memory.maps_bytes / running;
  ASBUILT_RETURN_IF_ERROR(CheckBudget(scan, options, maps_budget));
  std::vector<StripResult> strips(ranges.size());
  std::vector<std::uint64_t> decoded(ranges.size(), 0);
  FirstError first;
  tbb::task_arena arena(static_cast<int>(running));
  arena.execute([&] {
    tbb::parallel_for(
        std::size_t{0}, ranges.size(),
        [&](std::size_t k) {
          if (first.failed()) return;
          auto strip_tiles = SurfaceTiles::Open(store, scan, memory.cache_bytes / running);
          if (!strip_tiles.ok()) return first.Set(strip_tiles.status());
          auto done = DetectStrip(**strip_tiles, options, ranges[k], maps_budget, progress, cancel);
          if (!done.ok()) return first.Set(done.status());
          decoded[k] = (*strip_tiles)->tiles_decoded();
          strips[k] = std::move(done).value();
        },
        tbb::simple_partitioner());
  });
  ASBUILT_RETURN_IF_ERROR(first.status());
  // The strips' readers are gone: the merge's (stacked points) has the whole cache.
  ASBUILT_ASSIGN_OR_RETURN(auto tiles, SurfaceTiles::Open(store, scan, memory.cache_bytes));
  ASBUILT_ASSIGN_OR_RETURN(DetectResult result, Finish(*tiles, options, strips));
  for (std::uint64_t d : decoded)
    result.stats.tiles_decoded += d;
  result.stats.tiles_decoded += tiles->tiles_decoded();
  return result;
}

}  // namespace asbuilt
