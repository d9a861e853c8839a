#include "algorithms/detect_merge.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <numeric>
#include <utility>

#include "storage/vec3.hpp"

namespace asbuilt {
namespace {

constexpr double kDegree = std::numbers::pi / 180;
constexpr std::size_t kNone = SIZE_MAX;

using vec3::Dot;
double Distance(const Vec3& a, const Vec3& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}
Vec3 ToVec(const std::array<float, 3>& v) {
  return {v[0], v[1], v[2]};
}

// Counts of keys that come in runs (a piece's points lie together in a tile), into a map.
template <class Key>
struct Tally {
  std::map<Key, std::uint64_t> counts;
  Key last{};
  std::uint64_t run = 0;
  void Add(const Key& key) {
    if (run > 0 && key == last) {
      ++run;
      return;
    }
    Flush();
    last = key;
    run = 1;
  }
  void Flush() {
    if (run > 0) counts[last] += run;
    run = 0;
  }
  std::uint64_t At(const Key& key) const {
    const auto it = counts.find(key);
    return it == counts.end() ? 0 : it->second;
  }
};

// One tile's labels by strip: the strips that labelled it, its own strip first, the others in
// strip order.
using TileLabels = std::vector<std::pair<std::size_t, std::vector<std::uint32_t>>>;

class Merger {
 public:
  Merger(const DetectOptions& options, std::span<const StripRange> ranges, std::uint32_t tile_cols,
         std::vector<StripResult>& strips)
      : o_(options),
        tile_cols_(tile_cols),
        strips_(strips),
        piece_of_(strips.size()),
        owner_(tile_cols, 0) {
    for (std::size_t s = 0; s < strips.size(); ++s) {
      piece_of_[s].assign(strips[s].labels_end, kNone);
      for (RegionPiece& piece : strips[s].pieces) {
        piece_of_[s][piece.label] = pieces_.size();
        pieces_.push_back(std::move(piece));
        strip_of_.push_back(s);
      }
      strips[s].pieces.clear();
    }
    for (std::size_t s = 0; s < ranges.size(); ++s)
      for (std::uint32_t c = ranges[s].first_col; c < ranges[s].end_col && c < tile_cols; ++c)
        owner_[c] = s;
  }

  Status Merge(DetectResult& result);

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
      const Vec3 p = ToVec(a.points[k]);
      on += std::abs(SignedDistance(b.fit.primitive, p)) <= b.tolerance &&
            std::abs(Dot(ToVec(a.normals[k]), SurfaceNormal(b.fit.primitive, p))) >= cos_angle;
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

  // Tile t's labels of every strip that labelled it, its own strip first.
  Status LabelsOf(std::uint32_t t, TileLabels& out) const {
    out.clear();
    const std::size_t own = owner_[t % tile_cols_];
    for (std::size_t s = 0; s < strips_.size(); ++s) {
      if (strips_[s].labels.tile_count() <= t) continue;
      ASBUILT_ASSIGN_OR_RETURN(std::vector<std::uint32_t> labels, strips_[s].labels.Tile(t));
      if (labels.empty()) continue;
      if (!out.empty() && labels.size() != out.front().second.size())
        return Status::Internal("two strips' labels of tile " + std::to_string(t) +
                                " differ in size");
      out.emplace_back(s, std::move(labels));
      if (s == own) std::rotate(out.begin(), out.end() - 1, out.end());
    }
    return Status::Ok();
  }

  std::size_t PieceOf(std::size_t strip, std::uint32_t label) const {
    return label < piece_of_[strip].size() ? piece_of_[strip][label] : kNone;
  }

  // The piece that labels each point of a tile (kNone for none): its own strip's, else the
  // first other strip's that kept a piece there.
  void Sources(const TileLabels& labels, std::vector<std::size_t>& sources) const {
    sources.assign(labels.empty() ? 0 : labels.front().second.size(), kNone);
    for (std::size_t i = 0; i < sources.size(); ++i)
      for (const auto& [strip, values] : labels)
        if (const std::size_t piece = PieceOf(strip, values[i]); piece != kNone) {
          sources[i] = piece;
          break;
        }
  }

  // Pieces of two strips that share the points of the tiles both labelled — at least a quarter
  // of min_points, and half the points either has there, the smaller — are one surface grown
  // from both sides of a border (each strip's growth reaches into the other's columns).
  template <class Unite>
  Status UniteOverlaps(Unite&& unite) const {
    Tally<std::pair<std::size_t, std::size_t>> shared, in_zone;  // (a, b); (piece, other strip)
    TileLabels labels;
    const std::uint32_t tiles = strips_.empty() ? 0 : strips_.front().labels.tile_count();
    for (std::uint32_t t = 0; t < tiles; ++t) {
      ASBUILT_RETURN_IF_ERROR(LabelsOf(t, labels));
      for (std::size_t x = 0; x < labels.size(); ++x)
        for (std::size_t y = x + 1; y < labels.size(); ++y) {
          const auto& [sx, lx] = labels[x];
          const auto& [sy, ly] = labels[y];
          for (std::size_t i = 0; i < lx.size(); ++i) {
            const std::size_t a = PieceOf(sx, lx[i]), b = PieceOf(sy, ly[i]);
            if (a != kNone) in_zone.Add({a, sy});
            if (b != kNone) in_zone.Add({b, sx});
            if (a != kNone && b != kNone) shared.Add({std::min(a, b), std::max(a, b)});
          }
        }
    }
    shared.Flush();
    in_zone.Flush();
    for (const auto& [pair, count] : shared.counts) {
      const auto [a, b] = pair;
      const std::uint64_t smaller =
          std::min(in_zone.At({a, strip_of_[b]}), in_zone.At({b, strip_of_[a]}));
      if (4 * count >= o_.min_points && 2 * count >= smaller) unite(a, b);
    }
    return Status::Ok();
  }

  // Each tile's final labels (sources → primitive ids, 0 for none) into `result`, the strips'
  // labels released as it goes.
  Status WriteLabels(const std::vector<std::uint32_t>& id_of_piece, DetectResult& result) {
    const std::uint32_t tiles = strips_.empty() ? 0 : strips_.front().labels.tile_count();
    result.labels = DetectLabels(tiles);
    TileLabels labels;
    std::vector<std::size_t> sources;
    std::vector<std::uint32_t> out;
    for (std::uint32_t t = 0; t < tiles; ++t) {
      ASBUILT_RETURN_IF_ERROR(LabelsOf(t, labels));
      if (labels.empty()) continue;
      Sources(labels, sources);
      out.assign(sources.size(), 0);
      for (std::size_t i = 0; i < sources.size(); ++i)
        if (sources[i] != kNone) out[i] = id_of_piece[sources[i]];
      result.stats.points_labelled +=
          sources.size() - static_cast<std::size_t>(std::count(out.begin(), out.end(), 0u));
      result.labels.Set(t, out);
      for (StripResult& strip : strips_)
        if (t < strip.labels.tile_count()) strip.labels.Set(t, {});
    }
    return Status::Ok();
  }

  // How many points each piece labels in the end (after the deduplication of halo tiles).
  Status CountFinalPoints(std::vector<std::uint64_t>& final_points) const {
    final_points.assign(pieces_.size(), 0);
    const std::uint32_t tiles = strips_.empty() ? 0 : strips_.front().labels.tile_count();
    TileLabels labels;
    std::vector<std::size_t> sources;
    for (std::uint32_t t = 0; t < tiles; ++t) {
      ASBUILT_RETURN_IF_ERROR(LabelsOf(t, labels));
      Sources(labels, sources);
      for (std::size_t s : sources)
        if (s != kNone) ++final_points[s];
    }
    return Status::Ok();
  }

  // The primitive of a group of pieces (largest first), its points those the pieces label in the
  // end; pieces that label none (duplicates of another strip's) are left out of it.
  DetectedPrimitive Build(std::span<const std::size_t> group,
                          const std::vector<std::uint64_t>& final_points) const;

  const DetectOptions& o_;
  std::uint32_t tile_cols_;
  std::vector<StripResult>& strips_;
  std::vector<RegionPiece> pieces_;
  std::vector<std::size_t> strip_of_;
  std::vector<std::vector<std::size_t>> piece_of_;  // per strip: label → piece, kNone for none
  std::vector<std::size_t> owner_;                  // tile column → the strip that seeds in it
};

DetectedPrimitive Merger::Build(std::span<const std::size_t> group,
                                const std::vector<std::uint64_t>& final_points) const {
  DetectedPrimitive prim;
  const RegionPiece& first = pieces_[group.front()];
  prim.fit = first.fit;
  prim.distance_tolerance = first.tolerance;
  std::vector<Vec3> points, normals;
  prim.box_min = first.info.box_min;
  prim.box_max = first.info.box_max;
  std::size_t used = 0;
  for (std::size_t i : group) {
    const RegionPiece& piece = pieces_[i];
    if (final_points[i] == 0) continue;
    ++used;
    for (std::size_t k = 0; k < piece.points.size(); ++k) {
      points.push_back(ToVec(piece.points[k]));
      normals.push_back(ToVec(piece.normals[k]));
    }
    prim.points += final_points[i];
    prim.pieces.push_back(piece.info);
    prim.pieces.back().points = final_points[i];
    prim.distance_tolerance = std::max(prim.distance_tolerance, piece.tolerance);
    for (int k = 0; k < 3; ++k) {
      prim.box_min[k] = std::min(prim.box_min[k], piece.info.box_min[k]);
      prim.box_max[k] = std::max(prim.box_max[k], piece.info.box_max[k]);
    }
  }
  if (used > 1) {
    // From the largest piece's surface: the pieces describe one surface, and a cold start
    // (a torus's especially) may settle elsewhere.
    FitOptions warm;
    warm.start = first.fit.primitive;
    if (auto joint = FitPrimitive(first.type, points, normals, warm); joint.ok()) prim.fit = *joint;
  }
  if (o_.snap && prim.fit.primitive.type == PrimitiveType::kCylinder) Snap(prim, points, normals);
  const Primitive& s = prim.fit.primitive;
  if (s.type == PrimitiveType::kCylinder || s.type == PrimitiveType::kCone) {
    prim.axial_min = INFINITY;
    prim.axial_max = -INFINITY;
    for (std::size_t i : group)
      for (const Vec3& e : {pieces_[i].axial_lo, pieces_[i].axial_hi}) {
        if (final_points[i] == 0) continue;
        const double h = Dot(
            {e[0] - s.axis_point[0], e[1] - s.axis_point[1], e[2] - s.axis_point[2]}, s.axis_dir);
        prim.axial_min = std::min(prim.axial_min, h);
        prim.axial_max = std::max(prim.axial_max, h);
      }
  }
  return prim;
}

Status Merger::Merge(DetectResult& result) {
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
  ASBUILT_RETURN_IF_ERROR(UniteOverlaps([&](std::size_t a, std::size_t b) {
    const std::size_t ra = root(a), rb = root(b);
    parent[std::max(ra, rb)] = std::min(ra, rb);
  }));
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
  std::vector<std::uint64_t> final_points;
  ASBUILT_RETURN_IF_ERROR(CountFinalPoints(final_points));
  std::vector<DetectedPrimitive> primitives;
  std::vector<const std::vector<std::size_t>*> group_of;  // per primitive
  for (auto& group : groups) {
    if (group.empty()) continue;
    std::stable_sort(group.begin(), group.end(), [&](std::size_t a, std::size_t b) {
      return pieces_[a].info.points > pieces_[b].info.points;
    });
    DetectedPrimitive prim = Build(group, final_points);
    if (prim.points < o_.min_points) continue;  // a remnant of a surface another strip took
    primitives.push_back(std::move(prim));
    group_of.push_back(&group);
  }
  std::vector<std::size_t> order(primitives.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return primitives[a].points > primitives[b].points;
  });
  std::vector<std::uint32_t> id_of_piece(n, 0);  // 0: a piece of no primitive
  for (std::size_t rank = 0; rank < order.size(); ++rank) {
    DetectedPrimitive& prim = primitives[order[rank]];
    prim.id = static_cast<std::uint32_t>(rank + 1);
    for (std::size_t i : *group_of[order[rank]])
      id_of_piece[i] = prim.id;
    result.primitives.push_back(std::move(prim));
  }
  return WriteLabels(id_of_piece, result);
}

}  // namespace

Status MergeStrips(const DetectOptions& options, std::span<const StripRange> ranges,
                   std::uint32_t tile_cols, std::vector<StripResult>& strips,
                   DetectResult& result) {
  Merger merger(options, ranges, tile_cols, strips);
  return merger.Merge(result);
}

}  // namespace asbuilt
