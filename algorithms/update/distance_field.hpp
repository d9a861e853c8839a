// The distance field K of seed 001 eq 4.11: for each vertex v of a registered sector mesh, the
// distance from v to the model mesh M^S, d(v) = min over M^S's triangles of |v − closest point|,
// signed + outside and − inside the model when M^S is closed.
//
// Owns: DistanceModel (the model's triangles in a CGAL AABB tree, built once, queried from many
// threads) and the sign, and DistanceAccumulator (the statistics of a field streamed in chunks:
// min, max, mean, RMS, percentiles and a histogram of given bins), and the field of a whole mesh.
// The sign is that of (v − q) · n(q), n the angle-weighted pseudo-normal at the nearest point q
// (Bærentzen & Aanæs 2005): the face normal inside a face, the sum of the two faces' normals on an
// edge, the angle-weighted vertex normal at a corner; which of the three q is on comes from the
// region of the exact point–triangle solution (Ericson, Real-Time Collision Detection §5.1.5), not
// from a tolerance, so points near edges and corners of a closed manifold are signed correctly.
// An open model (UnpairedEdges > 0) gives unsigned distances (is_signed() false). Distances()
// starts each query from the previous point's nearest point and triangle (CGAL's hint: the search
// stays exact, only its first bound changes): a mesh's consecutive vertices are neighbours, and
// this is 4.6× faster than the tree's own kd-tree start on a scan-like sector.
// Memory: the tree (about 150 bytes a model triangle) and its normals; the accumulator holds a
// fixed 56 k-bin log histogram (0.1 % relative, 1 µm absolute resolution of the percentiles)
// and the user's bins, whatever the number of values.
// Thread-safety: a built DistanceModel is immutable; Distances() and Distance() may run on many
// threads at once. An accumulator is used by one thread (Merge joins them).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "algorithms/model/solids/triangle_mesh.hpp"
#include "storage/status.hpp"

namespace asbuilt {

class DistanceModel {
 public:
  // The tree of `model`'s triangles. kInvalidArgument for a mesh without triangles or with an
  // index past its vertices.
  static Result<std::unique_ptr<DistanceModel>> Build(const TriangleMesh& model);
  ~DistanceModel();
  DistanceModel(const DistanceModel&) = delete;
  DistanceModel& operator=(const DistanceModel&) = delete;

  // Whether distances are signed (the model is closed and oriented).
  bool is_signed() const;
  std::size_t triangles() const;
  std::uint64_t unpaired_edges() const;

  // The (signed) distance of `point` to the model, metres.
  double Distance(const std::array<double, 3>& point) const;
  // Distance() of every point, in parallel on the calling TBB arena. REQUIRES: equal sizes.
  void Distances(std::span<const std::array<double, 3>> points, std::span<double> out) const;

  // The nearest point q of the model to `point`, the (signed) distance and the unit
  // angle-weighted pseudo-normal at q (face, edge or corner; zero for an unsigned model): the
  // outward direction of the model where a point meets it (closing's extruded cover).
  struct Nearest {
    double distance = 0;
    std::array<double, 3> point{}, normal{};
  };
  Nearest NearestPoint(const std::array<double, 3>& point) const;
  // Whether the triangle (a, b, c) meets any of the model's triangles (CGAL's AABB do_intersect,
  // floating-point: a check, not an exact predicate).
  bool Intersects(const std::array<double, 3>& a, const std::array<double, 3>& b,
                  const std::array<double, 3>& c) const;

 private:
  struct Impl;
  explicit DistanceModel(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

struct HistogramBins {
  double lo = -0.05, hi = 0.05;  // metres; values outside are counted below / above
  std::uint32_t bins = 50;
};

struct DistanceStats {
  std::uint64_t count = 0;    // values
  std::uint64_t missing = 0;  // NaN given (points without a mesh vertex)
  double min = 0, max = 0, mean = 0, rms = 0, mean_abs = 0;
  std::vector<std::pair<double, double>> percentiles;  // (percent, value)
  HistogramBins bins;
  std::vector<std::uint64_t> histogram;  // bins.bins counts over [lo, hi)
  std::uint64_t below = 0, above = 0;
};

class DistanceAccumulator {
 public:
  // kInvalidArgument (from Check) for hi ≤ lo or no bins.
  explicit DistanceAccumulator(const HistogramBins& bins = {});
  static Status Check(const HistogramBins& bins);

  void Add(double value);  // NaN: counted as missing
  void Add(std::span<const double> values) {
    for (const double v : values)
      Add(v);
  }
  void Merge(const DistanceAccumulator& other);
  // The statistics; percentiles at `percents` (0..100) from the log histogram, clamped to
  // [min, max] (exact at 0 and 100).
  DistanceStats Finish(std::span<const double> percents = kDefaultPercents) const;

  static constexpr std::array<double, 9> kDefaultPercents = {1, 5, 10, 25, 50, 75, 90, 95, 99};

 private:
  HistogramBins bins_;
  std::vector<std::uint64_t> histogram_;
  std::vector<std::uint64_t> log_bins_;  // signed log histogram of the values
  std::uint64_t count_ = 0, missing_ = 0, below_ = 0, above_ = 0;
  double min_ = 0, max_ = 0, sum_ = 0, sum_squares_ = 0, sum_abs_ = 0;
};

struct DistanceFieldOptions {
  std::size_t chunk_vertices = 1 << 20;  // vertices queried per parallel batch
  HistogramBins bins;
};

struct DistanceField {
  std::vector<double> values;  // per vertex of the sector
  DistanceStats stats;
};

// K over `sector`'s vertices (already in the model's frame), chunk by chunk.
// kInvalidArgument for bad bins.
Result<DistanceField> ComputeDistanceField(const DistanceModel& model, const TriangleMesh& sector,
                                           const DistanceFieldOptions& options = {});

}  // namespace asbuilt
