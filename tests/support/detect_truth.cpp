#include "tests/support/detect_truth.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <fstream>
#include <numbers>

#include "algorithms/labels_layer.hpp"
#include "engine/tiles/scan_reader.hpp"
#include "engine/tiles/tile_decode.hpp"
#include "index/tile_grid.hpp"
#include "storage/archive_meta.hpp"
#include "storage/layer_tile.hpp"
#include "storage/point_tile.hpp"
#include "tools/simulator/labels_file.hpp"

namespace asbuilt::testing {
namespace {

Eigen::Vector3d V(const nlohmann::json& j) {
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

// The truth primitive of an object that world point p lies on: its face, surface type and, for
// planes and cylinders, the surface (world frame). nullopt for shapes that are no primitive
// (height fields).
struct Face {
  int face = 0;
  PrimitiveType type = PrimitiveType::kPlane;
  std::optional<Primitive> surface;
};

Primitive Plane(const Eigen::Vector3d& normal, const Eigen::Vector3d& point) {
  Primitive p;
  p.type = PrimitiveType::kPlane;
  const Eigen::Vector3d n = normal.normalized();
  p.normal = {n[0], n[1], n[2]};
  p.offset = -n.dot(point);
  return p;
}

std::optional<Face> FaceOf(const nlohmann::json& o, const Eigen::Vector3d& p) {
  const std::string type = o["type"];
  if (type == "rectangle")
    return Face{0, PrimitiveType::kPlane, Plane(V(o["u"]).cross(V(o["v"])), V(o["corner"]))};
  if (type == "plane") return Face{0, PrimitiveType::kPlane, Plane(V(o["normal"]), V(o["point"]))};
  if (type == "sphere") return Face{0, PrimitiveType::kSphere, std::nullopt};
  if (type == "torus") return Face{0, PrimitiveType::kTorus, std::nullopt};
  if (type == "cone") return Face{0, PrimitiveType::kCone, std::nullopt};
  if (type == "box") {
    Eigen::Matrix3d r;
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k)
        r(i, k) = o["rotation"]["matrix"][i][k];
    const Eigen::Vector3d centre = V(o["center"]);
    const Eigen::Vector3d local = r.transpose() * (p - centre);
    const Eigen::Vector3d half = 0.5 * V(o["size"]);
    int best = 0;
    double best_d = INFINITY;
    for (int k = 0; k < 3; ++k) {
      const double d = std::abs(std::abs(local[k]) - half[k]);
      if (d < best_d) {
        best_d = d;
        best = 2 * k + (local[k] > 0);
      }
    }
    const int axis = best / 2;
    const double sign = best % 2 ? 1.0 : -1.0;
    const Eigen::Vector3d n = sign * r.col(axis);
    return Face{best, PrimitiveType::kPlane, Plane(n, centre + half[axis] * n)};
  }
  if (type == "cylinder") {
    const Eigen::Vector3d s = V(o["start"]), e = V(o["end"]);
    const double length = (e - s).norm();
    const Eigen::Vector3d axis = (e - s) / length;
    const double h = (p - s).dot(axis);
    const double radial = (p - s - h * axis).norm();
    const double lateral = std::abs(radial - o["radius"].get<double>());
    if (o.value("caps", false)) {
      if (std::abs(h) < lateral) return Face{1, PrimitiveType::kPlane, Plane(axis, s)};
      if (std::abs(h - length) < lateral) return Face{2, PrimitiveType::kPlane, Plane(axis, e)};
    }
    Primitive c;
    c.type = PrimitiveType::kCylinder;
    c.axis_point = {s[0], s[1], s[2]};
    c.axis_dir = {axis[0], axis[1], axis[2]};
    c.radius = o["radius"];
    return Face{0, PrimitiveType::kCylinder, c};
  }
  return std::nullopt;
}

// One geometric surface (to 1 mm and 0.1°): coplanar planes, or coaxial cylinders of one radius.
bool SameSurface(const Primitive& a, const Primitive& b) {
  if (a.type != b.type) return false;
  const double cos_limit = std::cos(0.1 * std::numbers::pi / 180);
  if (a.type == PrimitiveType::kPlane) {
    const double dot =
        a.normal[0] * b.normal[0] + a.normal[1] * b.normal[1] + a.normal[2] * b.normal[2];
    return std::abs(dot) > cos_limit &&
           std::abs(a.offset - (dot > 0 ? b.offset : -b.offset)) < 0.001;
  }
  const Eigen::Vector3d da(a.axis_dir[0], a.axis_dir[1], a.axis_dir[2]),
      db(b.axis_dir[0], b.axis_dir[1], b.axis_dir[2]);
  const Eigen::Vector3d w = Eigen::Vector3d(b.axis_point[0], b.axis_point[1], b.axis_point[2]) -
                            Eigen::Vector3d(a.axis_point[0], a.axis_point[1], a.axis_point[2]);
  return std::abs(da.dot(db)) > cos_limit && std::abs(a.radius - b.radius) < 0.001 &&
         (w - w.dot(da) * da).norm() < 0.001;
}

}  // namespace

namespace {

// Scan 0 of an archive and its grid, with a snapshot; `layer` receives the labels layer id (0
// when absent).
// Every point of scan 0, with its id in the labels layer when `with_labels`.
Result<std::vector<LabelledPoint>> ReadPoints(const std::string& archive, bool with_labels,
                                              std::array<double, 16>* pose) {
  ASBUILT_ASSIGN_OR_RETURN(const auto store, OpenArchive(archive, {.read_only = true}));
  ASBUILT_ASSIGN_OR_RETURN(const auto scans, ReadScans(*store));
  if (scans.empty()) return Status::NotFound(archive + ": no scan");
  const ScanInfo& scan = scans[0];
  if (pose) *pose = scan.pose;
  ASBUILT_ASSIGN_OR_RETURN(const auto reader, ScanReader::Open(*store, scan, {.recent = 0}));
  const TileGrid& grid = reader->grid();
  std::optional<LayerInfo> labels_layer;
  if (with_labels) {
    ASBUILT_ASSIGN_OR_RETURN(labels_layer, reader->RequireLayer(kLabelsLayer, LayerKind::kValues));
  }
  std::vector<LabelledPoint> out;
  for (std::uint32_t t = 0; t < grid.tile_count(); ++t) {
    const TileCoord coord{static_cast<std::uint16_t>(t / grid.tile_cols()),
                          static_cast<std::uint16_t>(t % grid.tile_cols())};
    ASBUILT_ASSIGN_OR_RETURN(const std::optional<PointTile> points, reader->ReadPoints(coord));
    if (!points) continue;
    const std::vector<std::uint32_t>* ids = nullptr;
    LayerTile labels;
    if (labels_layer) {
      ASBUILT_ASSIGN_OR_RETURN(
          labels,
          reader->ReadValues(*labels_layer, coord, static_cast<std::uint32_t>(points->size())));
      ASBUILT_ASSIGN_OR_RETURN(ids, Uint32Channel(labels, kLabelsChannel, 1));
    }
    for (std::size_t i = 0; i < points->size(); ++i) {
      const CellCoord cell = grid.CellAt(coord, points->cells[i]);
      out.push_back({cell.column, cell.row, points->Position(i), ids ? (*ids)[i] : 0});
    }
  }
  return out;
}

}  // namespace

Result<std::vector<LabelledPoint>> ReadScanPoints(const std::string& archive) {
  return ReadPoints(archive, false, nullptr);
}

Result<DetectionScore> ScoreDetection(const std::string& archive, const std::string& truth_json,
                                      const std::string& labels_file) {
  std::array<double, 16> pose{};
  ASBUILT_ASSIGN_OR_RETURN(const auto points, ReadPoints(archive, true, &pose));
  return ScorePoints(points, pose, truth_json, labels_file);
}

Result<DetectionScore> ScorePoints(std::span<const LabelledPoint> points,
                                   const std::array<double, 16>& pose,
                                   const std::string& truth_json, const std::string& labels_file) {
  std::ifstream in(truth_json);
  const auto truth = nlohmann::json::parse(in, nullptr, false);
  if (truth.is_discarded()) return Status::BadInput(truth_json + ": not JSON");
  const auto& objects = truth["scene"]["objects"];
  ASBUILT_ASSIGN_OR_RETURN(const auto label_scans, sim::ReadLabelsFile(labels_file));
  const sim::LabelsScan& cells = label_scans.at(0);
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k)
      rotation(i, k) = pose[4 * i + k];
    translation[i] = pose[4 * i + 3];
  }
  DetectionScore score;
  std::map<std::pair<int, int>, std::size_t> index;
  for (const LabelledPoint& point : points) {
    if (point.column >= cells.columns || point.row >= cells.rows)
      return Status::BadInput(labels_file + ": smaller than the scan's grid");
    const std::int32_t label = cells.labels[std::size_t{point.column} * cells.rows + point.row];
    if (label < 0 || (label & (3 << 29))) continue;
    const Eigen::Vector3d world =
        rotation * Eigen::Vector3d(point.position[0], point.position[1], point.position[2]) +
        translation;
    const auto face = FaceOf(objects.at(label), world);
    if (!face) continue;
    auto [it, inserted] = index.try_emplace({label, face->face}, score.truth.size());
    if (inserted) {
      const auto& o = objects.at(label);
      TruthPrimitive t{
          label, face->face,    face->type,        o.value("name", ""), o.value("role", ""),
          0,     face->surface, score.truth.size()};
      for (std::size_t k = 0; k < score.truth.size() && t.surface; ++k)
        if (score.truth[k].surface && SameSurface(*score.truth[k].surface, *t.surface)) {
          t.same_surface = score.truth[k].same_surface;
          break;
        }
      score.truth.push_back(std::move(t));
    }
    ++score.truth[it->second].points;
    if (point.id != 0) {
      ++score.overlap[point.id][it->second];
      ++score.labelled[point.id];
    }
  }
  return score;
}

DetectionCounts CountDetection(const DetectionScore& score,
                               const std::map<std::uint32_t, PrimitiveType>& types,
                               std::uint64_t min_points,
                               const std::vector<std::string>& skip_roles) {
  DetectionCounts counts;
  // The truth primitive holding most of each detected primitive's points, if of its type and
  // more than half of them.
  std::map<std::uint32_t, std::size_t> match;  // detected id → its truth surface (class)
  for (const auto& [id, type] : types) {
    ++counts.detected;
    const auto overlap = score.overlap.find(id);
    std::map<std::size_t, std::uint64_t> by_surface;
    if (overlap != score.overlap.end())
      for (const auto& [t, points] : overlap->second)
        by_surface[score.truth[t].same_surface] += points;
    std::optional<std::size_t> best;
    std::uint64_t best_points = 0;
    for (const auto& [surface, points] : by_surface)
      if (points > best_points) {
        best = surface;
        best_points = points;
      }
    const std::uint64_t labelled = score.labelled.count(id) ? score.labelled.at(id) : 0;
    if (best && score.truth[*best].type == type && 2 * best_points > labelled) {
      match[id] = *best;
    } else {
      ++counts.false_;
      counts.falses.push_back("#" + std::to_string(id) + " " +
                              std::string(PrimitiveTypeName(type)) +
                              (best ? " mostly on " + score.truth[*best].name + " face " +
                                          std::to_string(score.truth[*best].face)
                                    : std::string(" on no truth")));
    }
  }
  std::vector<std::uint64_t> covered(score.truth.size(), 0);
  for (const auto& [id, surface] : match)
    for (const auto& [t, points] : score.overlap.at(id))
      if (score.truth[t].same_surface == surface) covered[t] += points;
  for (std::size_t t = 0; t < score.truth.size(); ++t) {
    const TruthPrimitive& truth = score.truth[t];
    if (truth.points < min_points ||
        std::find(skip_roles.begin(), skip_roles.end(), truth.role) != skip_roles.end())
      continue;
    ++counts.truth;
    if (2 * covered[t] >= truth.points) {
      ++counts.found;
    } else {
      counts.missed.push_back(truth.name + " face " + std::to_string(truth.face) + " (" +
                              std::string(PrimitiveTypeName(truth.type)) + ", " +
                              std::to_string(truth.points) + " points, " +
                              std::to_string(covered[t]) + " covered)");
    }
  }
  return counts;
}

}  // namespace asbuilt::testing
