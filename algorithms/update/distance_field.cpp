#include "algorithms/update/distance_field.hpp"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <unordered_map>

namespace asbuilt {
namespace {

using P = std::array<double, 3>;
using Kernel = CGAL::Simple_cartesian<double>;
using Triangle = Kernel::Triangle_3;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, std::vector<Triangle>::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

P Sub(const P& a, const P& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
P Add(const P& a, const P& b) {
  return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}
P Scale(const P& a, double s) {
  return {a[0] * s, a[1] * s, a[2] * s};
}
double Dot(const P& a, const P& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
P Cross(const P& a, const P& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
P Unit(const P& a) {
  const double n = std::sqrt(Dot(a, a));
  return n > 0 ? Scale(a, 1 / n) : P{0, 0, 0};
}

// Where on triangle (a, b, c) the closest point lies: the face, edge k (corners k, k+1), corner k.
enum class Region : std::uint8_t { kFace, kEdge, kCorner };
struct Closest {
  P point;
  Region region = Region::kFace;
  int index = 0;  // edge or corner
};

// Ericson, Real-Time Collision Detection §5.1.5: the closest point of a triangle by the Voronoi
// region of p, which also says whether it is a corner, an edge or the face.
Closest ClosestOnTriangle(const P& p, const P& a, const P& b, const P& c) {
  const P ab = Sub(b, a), ac = Sub(c, a), ap = Sub(p, a);
  const double d1 = Dot(ab, ap), d2 = Dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return {a, Region::kCorner, 0};
  const P bp = Sub(p, b);
  const double d3 = Dot(ab, bp), d4 = Dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return {b, Region::kCorner, 1};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return {Add(a, Scale(ab, d1 / (d1 - d3))), Region::kEdge, 0};
  const P cp = Sub(p, c);
  const double d5 = Dot(ab, cp), d6 = Dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return {c, Region::kCorner, 2};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return {Add(a, Scale(ac, d2 / (d2 - d6))), Region::kEdge, 2};
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return {Add(b, Scale(Sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6)))), Region::kEdge, 1};
  const double denom = 1 / (va + vb + vc);
  return {Add(a, Add(Scale(ab, vb * denom), Scale(ac, vc * denom))), Region::kFace, 0};
}

double Angle(const P& u, const P& v) {
  return std::atan2(std::sqrt(Dot(Cross(u, v), Cross(u, v))), Dot(u, v));
}

}  // namespace

struct DistanceModel::Impl {
  std::vector<P> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<Triangle> cgal_triangles;
  Tree tree;
  std::uint64_t unpaired = 0;
  // Pseudo-normals (signed models only): per face, per face edge k, per vertex.
  std::vector<P> face_normal;
  std::vector<std::array<P, 3>> edge_normal;
  std::vector<P> vertex_normal;

  void BuildNormals();
  double SignedFromHit(const P& p, std::size_t t, bool is_signed) const;
  DistanceModel::Nearest NearestFromHit(const P& p, std::size_t t, bool is_signed) const;
};

void DistanceModel::Impl::BuildNormals() {
  face_normal.resize(triangles.size());
  edge_normal.assign(triangles.size(), {});
  vertex_normal.assign(vertices.size(), P{0, 0, 0});
  std::unordered_map<std::uint64_t, P> edge_sum;
  edge_sum.reserve(triangles.size() * 2);
  const auto key = [](std::uint32_t a, std::uint32_t b) {
    return (std::uint64_t{std::min(a, b)} << 32) | std::max(a, b);
  };
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const auto& tri = triangles[t];
    const P n = Unit(
        Cross(Sub(vertices[tri[1]], vertices[tri[0]]), Sub(vertices[tri[2]], vertices[tri[0]])));
    face_normal[t] = n;
    for (int k = 0; k < 3; ++k) {
      const P& v = vertices[tri[k]];
      const double angle =
          Angle(Sub(vertices[tri[(k + 1) % 3]], v), Sub(vertices[tri[(k + 2) % 3]], v));
      vertex_normal[tri[k]] = Add(vertex_normal[tri[k]], Scale(n, angle));
      P& sum = edge_sum[key(tri[k], tri[(k + 1) % 3])];
      sum = Add(sum, n);
    }
  }
  for (std::size_t t = 0; t < triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      edge_normal[t][k] = edge_sum[key(triangles[t][k], triangles[t][(k + 1) % 3])];
}

DistanceModel::DistanceModel(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
DistanceModel::~DistanceModel() = default;

Result<std::unique_ptr<DistanceModel>> DistanceModel::Build(const TriangleMesh& model) {
  if (model.triangles.empty()) return Status::InvalidArgument("the model mesh has no triangles");
  auto impl = std::make_unique<Impl>();
  impl->vertices = model.vertices;
  impl->triangles = model.triangles;
  impl->cgal_triangles.reserve(model.triangles.size());
  for (std::size_t t = 0; t < model.triangles.size(); ++t) {
    const auto& tri = model.triangles[t];
    for (const std::uint32_t v : tri)
      if (v >= model.vertices.size())
        return Status::InvalidArgument("model triangle " + std::to_string(t) +
                                       " refers to vertex " + std::to_string(v) + " of " +
                                       std::to_string(model.vertices.size()));
    const auto point = [&](std::uint32_t v) {
      const P& p = model.vertices[v];
      return Kernel::Point_3(p[0], p[1], p[2]);
    };
    impl->cgal_triangles.emplace_back(point(tri[0]), point(tri[1]), point(tri[2]));
  }
  impl->tree.insert(impl->cgal_triangles.cbegin(), impl->cgal_triangles.cend());
  impl->tree.build();
  // The distance search's kd-tree is built lazily on the first query: build it here, on one
  // thread, so that concurrent queries only read.
  impl->tree.accelerate_distance_queries();
  (void)impl->tree.closest_point(Kernel::Point_3(0, 0, 0));
  impl->unpaired = CountUnpairedEdges(model);
  if (impl->unpaired == 0) impl->BuildNormals();
  return std::unique_ptr<DistanceModel>(new DistanceModel(std::move(impl)));
}

bool DistanceModel::is_signed() const {
  return impl_->unpaired == 0;
}
std::size_t DistanceModel::triangles() const {
  return impl_->triangles.size();
}
std::uint64_t DistanceModel::unpaired_edges() const {
  return impl_->unpaired;
}

// The signed distance of `p` given its nearest triangle.
double DistanceModel::Impl::SignedFromHit(const P& p, std::size_t t, bool is_signed) const {
  const Impl& m = *this;
  const auto& tri = m.triangles[t];
  const Closest q =
      ClosestOnTriangle(p, m.vertices[tri[0]], m.vertices[tri[1]], m.vertices[tri[2]]);
  const P offset = Sub(p, q.point);
  const double distance = std::sqrt(Dot(offset, offset));
  if (!is_signed || distance == 0) return distance;
  const P& normal = q.region == Region::kFace   ? m.face_normal[t]
                    : q.region == Region::kEdge ? m.edge_normal[t][q.index]
                                                : m.vertex_normal[tri[q.index]];
  return Dot(offset, normal) < 0 ? -distance : distance;
}

DistanceModel::Nearest DistanceModel::Impl::NearestFromHit(const P& p, std::size_t t,
                                                           bool is_signed) const {
  const auto& tri = triangles[t];
  const Closest q = ClosestOnTriangle(p, vertices[tri[0]], vertices[tri[1]], vertices[tri[2]]);
  DistanceModel::Nearest out;
  out.point = q.point;
  const P offset = Sub(p, q.point);
  out.distance = std::sqrt(Dot(offset, offset));
  if (!is_signed) return out;
  out.normal = Unit(q.region == Region::kFace   ? face_normal[t]
                    : q.region == Region::kEdge ? edge_normal[t][q.index]
                                                : vertex_normal[tri[q.index]]);
  if (Dot(offset, out.normal) < 0) out.distance = -out.distance;
  return out;
}

DistanceModel::Nearest DistanceModel::NearestPoint(const P& p) const {
  const auto hit = impl_->tree.closest_point_and_primitive(Kernel::Point_3(p[0], p[1], p[2]));
  return impl_->NearestFromHit(
      p, static_cast<std::size_t>(hit.second - impl_->cgal_triangles.cbegin()), is_signed());
}

bool DistanceModel::Intersects(const P& a, const P& b, const P& c) const {
  const Triangle t(Kernel::Point_3(a[0], a[1], a[2]), Kernel::Point_3(b[0], b[1], b[2]),
                   Kernel::Point_3(c[0], c[1], c[2]));
  if (t.is_degenerate()) return false;
  return impl_->tree.do_intersect(t);
}

double DistanceModel::Distance(const P& p) const {
  const auto hit = impl_->tree.closest_point_and_primitive(Kernel::Point_3(p[0], p[1], p[2]));
  return impl_->SignedFromHit(
      p, static_cast<std::size_t>(hit.second - impl_->cgal_triangles.cbegin()), is_signed());
}

void DistanceModel::Distances(std::span<const P> points, std::span<double> out) const {
  const Impl& m = *impl_;
  const bool is_signed = this->is_signed();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 512),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      // Consecutive vertices of a mesh lie close together: the previous answer is a
                      // hint that bounds the search from the start (an exact search still; only its
                      // start changes), in place of the tree's kd-tree look-up of a first
                      // candidate.
                      std::optional<Tree::Point_and_primitive_id> hint;
                      for (std::size_t i = range.begin(); i != range.end(); ++i) {
                        const P& p = points[i];
                        const Kernel::Point_3 query(p[0], p[1], p[2]);
                        hint = hint ? m.tree.closest_point_and_primitive(query, *hint)
                                    : m.tree.closest_point_and_primitive(query);
                        out[i] = m.SignedFromHit(
                            p, static_cast<std::size_t>(hint->second - m.cgal_triangles.cbegin()),
                            is_signed);
                      }
                    });
}

// ---- statistics

namespace {

// The log histogram: bin 0 holds |d| < kFloor; bins ±k (k ≥ 1) hold kFloor·kRatio^(k−1) ≤ |d| <
// kFloor·kRatio^k, up to kSteps (beyond it the last bin).
constexpr double kFloor = 1e-6;
constexpr double kRatio = 1.001;
constexpr int kSteps = 27650;  // kFloor · kRatio^kSteps ≈ 1e6 m

std::size_t LogBin(double value) {
  const double a = std::abs(value);
  int k = 0;
  if (a >= kFloor)
    k = std::min(kSteps, 1 + static_cast<int>(std::log(a / kFloor) / std::log(kRatio)));
  return static_cast<std::size_t>(value < 0 ? kSteps - k : kSteps + k);
}

double LogBinValue(std::size_t bin) {
  const int k = static_cast<int>(bin) - kSteps;
  if (k == 0) return 0;
  const double a = kFloor * std::pow(kRatio, std::abs(k) - 0.5);
  return k < 0 ? -a : a;
}

}  // namespace

Status DistanceAccumulator::Check(const HistogramBins& bins) {
  if (!(bins.hi > bins.lo) || bins.bins == 0)
    return Status::InvalidArgument("histogram bins need lo < hi and at least one bin (got " +
                                   std::to_string(bins.lo) + ".." + std::to_string(bins.hi) + ", " +
                                   std::to_string(bins.bins) + " bins)");
  return Status::Ok();
}

DistanceAccumulator::DistanceAccumulator(const HistogramBins& bins)
    : bins_(bins), histogram_(bins.bins), log_bins_(2 * kSteps + 1) {}

void DistanceAccumulator::Add(double value) {
  if (std::isnan(value)) {
    ++missing_;
    return;
  }
  if (count_ == 0) min_ = max_ = value;
  min_ = std::min(min_, value);
  max_ = std::max(max_, value);
  ++count_;
  sum_ += value;
  sum_squares_ += value * value;
  sum_abs_ += std::abs(value);
  ++log_bins_[LogBin(value)];
  if (value < bins_.lo) {
    ++below_;
  } else if (value >= bins_.hi) {
    ++above_;
  } else {
    const auto bin =
        static_cast<std::size_t>((value - bins_.lo) / (bins_.hi - bins_.lo) * bins_.bins);
    ++histogram_[std::min<std::size_t>(bin, bins_.bins - 1)];
  }
}

void DistanceAccumulator::Merge(const DistanceAccumulator& other) {
  if (other.count_ > 0) {
    min_ = count_ == 0 ? other.min_ : std::min(min_, other.min_);
    max_ = count_ == 0 ? other.max_ : std::max(max_, other.max_);
  }
  count_ += other.count_;
  missing_ += other.missing_;
  below_ += other.below_;
  above_ += other.above_;
  sum_ += other.sum_;
  sum_squares_ += other.sum_squares_;
  sum_abs_ += other.sum_abs_;
  for (std::size_t i = 0; i < histogram_.size() && i < other.histogram_.size(); ++i)
    histogram_[i] += other.histogram_[i];
  for (std::size_t i = 0; i < log_bins_.size(); ++i)
    log_bins_[i] += other.log_bins_[i];
}

DistanceStats DistanceAccumulator::Finish(std::span<const double> percents) const {
  DistanceStats s;
  s.count = count_;
  s.missing = missing_;
  s.bins = bins_;
  s.histogram = histogram_;
  s.below = below_;
  s.above = above_;
  if (count_ == 0) return s;
  const double n = static_cast<double>(count_);
  s.min = min_;
  s.max = max_;
  s.mean = sum_ / n;
  s.rms = std::sqrt(sum_squares_ / n);
  s.mean_abs = sum_abs_ / n;
  for (const double percent : percents) {
    double value = 0;
    if (percent <= 0) {
      value = min_;
    } else if (percent >= 100) {
      value = max_;
    } else {
      // The bin holding the value of rank ⌊p/100 · (n − 1)⌋ (0-based).
      const auto rank = static_cast<std::uint64_t>(percent / 100 * (n - 1));
      std::uint64_t seen = 0;
      std::size_t bin = 0;
      for (; bin < log_bins_.size(); ++bin) {
        seen += log_bins_[bin];
        if (seen > rank) break;
      }
      value = std::clamp(LogBinValue(bin), min_, max_);
    }
    s.percentiles.emplace_back(percent, value);
  }
  return s;
}

Result<DistanceField> ComputeDistanceField(const DistanceModel& model, const TriangleMesh& sector,
                                           const DistanceFieldOptions& options) {
  ASBUILT_RETURN_IF_ERROR(DistanceAccumulator::Check(options.bins));
  DistanceAccumulator accumulator(options.bins);
  DistanceField field;
  field.values.resize(sector.vertices.size());
  const std::size_t chunk = std::max<std::size_t>(1, options.chunk_vertices);
  for (std::size_t begin = 0; begin < sector.vertices.size(); begin += chunk) {
    const std::size_t end = std::min(sector.vertices.size(), begin + chunk);
    const std::span<const P> points(sector.vertices.data() + begin, end - begin);
    const std::span<double> out(field.values.data() + begin, end - begin);
    model.Distances(points, out);
    accumulator.Add(out);
  }
  field.stats = accumulator.Finish();
  return field;
}

}  // namespace asbuilt
