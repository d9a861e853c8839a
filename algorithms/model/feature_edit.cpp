#include "algorithms/model/feature_edit.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>

namespace asbuilt {
namespace {

// Moves the points and turns the directions of each geometry type; sizes stay.
struct Mover {
  const RigidTransform& m;
  void P(Vec3& p) const { p = Apply(m, p); }
  void D(Vec3& d) const { d = Rotate(m, d); }
  void operator()(PipeFeature& g) const {
    P(g.start);
    P(g.end);
  }
  void operator()(ElbowFeature& g) const {
    P(g.centre);
    D(g.normal);
    D(g.start_dir);
  }
  void operator()(TeeFeature& g) const {
    P(g.run_start);
    P(g.run_end);
    P(g.branch_origin);
    P(g.branch_end);
  }
  void operator()(ReducerFeature& g) const {
    P(g.start);
    P(g.end);
    D(g.offset_dir);
  }
  void operator()(CapFeature& g) const {
    P(g.base);
    D(g.direction);
  }
  void operator()(FlangeFeature& g) const {
    P(g.face);
    D(g.direction);
  }
  void operator()(SteelFeature& g) const {
    P(g.start);
    P(g.end);
    D(g.up);
  }
  void operator()(BallFeature& g) const { P(g.centre); }
  void operator()(PrismFeature& g) const {
    P(g.origin);
    D(g.normal);
    D(g.u_axis);
  }
  void operator()(BoxFeature& g) const {
    P(g.centre);
    D(g.x_axis);
    D(g.y_axis);
  }
  void operator()(BooleanFeature&) const {}  // its operands carry the geometry
};

bool Finite(const Vec3& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

Status Unknown(std::uint64_t id) {
  return Status::NotFound("feature " + std::to_string(id) + " is not in the model");
}

}  // namespace

RigidTransform Translation(const Vec3& by) {
  RigidTransform m;
  m.translation = by;
  return m;
}

Result<RigidTransform> Rotation(const Vec3& axis, const Vec3& about, double radians) {
  if (!Finite(axis) || !Finite(about) || !std::isfinite(radians))
    return Status::InvalidArgument("rotation: axis, point and angle must be finite");
  // About `about`: p ↦ R(p − a) + a, so the translation is a − R a.
  ASBUILT_ASSIGN_OR_RETURN(RigidTransform m,
                           FromAxisAngle(axis, radians * 180 / std::numbers::pi, {0, 0, 0}));
  const Vec3 turned = Rotate(m, about);
  m.translation = {about[0] - turned[0], about[1] - turned[1], about[2] - turned[2]};
  return m;
}

FeatureGeometry Moved(const FeatureGeometry& geometry, const RigidTransform& motion) {
  FeatureGeometry moved = geometry;
  std::visit(Mover{motion}, moved);
  return moved;
}

Feature Moved(const Feature& feature, const RigidTransform& motion) {
  Feature moved = feature;
  moved.geometry = Moved(feature.geometry, motion);
  return moved;
}

Result<std::vector<Feature>> CopyFeatures(const std::vector<Feature>& features,
                                          std::uint64_t first_id, int count, const Vec3& step) {
  if (count < 1)
    return Status::InvalidArgument("copy: count must be at least 1, is " + std::to_string(count));
  if (!Finite(step)) return Status::InvalidArgument("copy: the step must be finite");
  std::set<std::uint64_t> selected;
  for (const Feature& f : features)
    selected.insert(f.id);
  for (const Feature& f : features)
    if (const auto* boolean = std::get_if<BooleanFeature>(&f.geometry))
      for (const std::uint64_t operand : boolean->operands)
        if (!selected.contains(operand))
          return Status::InvalidArgument("copy: operand " + std::to_string(operand) +
                                         " of boolean " + std::to_string(f.id) +
                                         " is not among the features copied");
  std::vector<Feature> copies;
  std::uint64_t next = first_id;
  for (int k = 1; k <= count; ++k) {
    std::map<std::uint64_t, std::uint64_t> renumber;
    for (const Feature& f : features)
      renumber[f.id] = next++;
    const RigidTransform motion = Translation({k * step[0], k * step[1], k * step[2]});
    for (const Feature& f : features) {
      Feature copy = Moved(f, motion);
      copy.id = renumber.at(f.id);
      if (!f.name.empty()) copy.name = f.name + " copy " + std::to_string(k);
      copy.sources.clear();
      copy.connections.clear();
      for (Connection c : f.connections)
        if (renumber.contains(c.other)) {
          c.other = renumber.at(c.other);
          copy.connections.push_back(c);
        }
      copy.consumed_by = renumber.contains(f.consumed_by) ? renumber.at(f.consumed_by) : 0;
      if (auto* boolean = std::get_if<BooleanFeature>(&copy.geometry))
        for (std::uint64_t& operand : boolean->operands)
          operand = renumber.at(operand);
      copies.push_back(std::move(copy));
    }
  }
  return copies;
}

Result<std::vector<std::uint64_t>> WithOperands(const FeatureModel& model,
                                                const std::vector<std::uint64_t>& ids) {
  std::set<std::uint64_t> all;
  std::vector<std::uint64_t> pending = ids;
  while (!pending.empty()) {
    const std::uint64_t id = pending.back();
    pending.pop_back();
    const Feature* f = model.Find(id);
    if (!f) return Unknown(id);
    if (!all.insert(id).second) continue;
    if (const auto* boolean = std::get_if<BooleanFeature>(&f->geometry))
      pending.insert(pending.end(), boolean->operands.begin(), boolean->operands.end());
  }
  return std::vector<std::uint64_t>(all.begin(), all.end());
}

std::string DescribeFeatures(const FeatureModel& model, const std::vector<std::uint64_t>& ids) {
  if (ids.size() == 1) {
    const Feature* f = model.Find(ids.front());
    return std::string(f ? FeatureTypeName(f->geometry) : "feature") + " " +
           std::to_string(ids.front());
  }
  return std::to_string(ids.size()) + " features";
}

Result<ModelEdit> MoveEdit(const FeatureModel& model, const std::vector<std::uint64_t>& ids,
                           const RigidTransform& motion, const std::string& verb) {
  if (ids.empty()) return Status::InvalidArgument(verb + ": no feature named");
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<std::uint64_t> all, WithOperands(model, ids));
  ModelEdit edit;
  edit.description = verb + " " + DescribeFeatures(model, ids);
  for (const std::uint64_t id : all)
    edit.replaced.push_back(Moved(*model.Find(id), motion));
  return edit;
}

Result<ModelEdit> CopyEdit(const FeatureModel& model, const std::vector<std::uint64_t>& ids,
                           std::uint64_t first_id, int count, const Vec3& step) {
  if (ids.empty()) return Status::InvalidArgument("copy: no feature named");
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<std::uint64_t> all, WithOperands(model, ids));
  std::vector<Feature> originals;
  for (const std::uint64_t id : all)
    originals.push_back(*model.Find(id));
  ModelEdit edit;
  edit.description = "copy " + DescribeFeatures(model, ids) +
                     (count > 1 ? " " + std::to_string(count) + " times" : std::string());
  ASBUILT_ASSIGN_OR_RETURN(edit.added, CopyFeatures(originals, first_id, count, step));
  return edit;
}

Result<ModelEdit> DeleteEdit(const FeatureModel& model, const std::vector<std::uint64_t>& ids) {
  if (ids.empty()) return Status::InvalidArgument("delete: no feature named");
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<std::uint64_t> all, WithOperands(model, ids));
  const std::set<std::uint64_t> gone(all.begin(), all.end());
  for (const std::uint64_t id : all) {
    const Feature& f = *model.Find(id);
    if (f.consumed_by != 0 && !gone.contains(f.consumed_by))
      return Status::InvalidArgument("delete: feature " + std::to_string(id) +
                                     " is an operand of boolean " + std::to_string(f.consumed_by) +
                                     "; delete that instead");
  }
  ModelEdit edit;
  edit.description = "delete " + DescribeFeatures(model, ids);
  edit.removed = all;
  for (const Feature& f : model.features) {
    if (gone.contains(f.id)) continue;
    Feature kept = f;
    std::erase_if(kept.connections, [&](const Connection& c) { return gone.contains(c.other); });
    if (kept.connections.size() != f.connections.size()) edit.replaced.push_back(std::move(kept));
  }
  return edit;
}

void AssignIds(std::vector<Feature>& features, std::uint64_t next) {
  std::set<std::uint64_t> given;
  for (const Feature& f : features)
    if (f.id != 0) given.insert(f.id);
  for (Feature& f : features) {
    if (f.id != 0) continue;
    while (given.contains(next))
      ++next;
    f.id = next++;
  }
}

}  // namespace asbuilt
