// FeatureEdit: the editing operations of seed 000 §5.3.4 — move, rotate, copy, delete — as pure
// functions over features, and the ModelEdits (storage/model_store.hpp) that apply them to a
// model.
//
// Owns: rigid motions of every feature type (points move, directions turn, sizes and a prism's
// polygon in its own plane stay), copies with new ids (n copies at a step, as the seed models the
// occluded arches of a hall by copying one, Fig 12), and what an edit takes along: a Boolean's
// operands move, copy and go with it (recursively), a deleted feature's partners drop their
// connections to it. Copies keep connections among the copied features (renumbered) and drop
// those to features not copied; they have no sources (no scan point explains a copy) and a name
// "<name> copy k" when the original has a name.
// Thread-safety: pure functions.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "storage/feature.hpp"
#include "storage/model_store.hpp"
#include "storage/rigid_transform.hpp"
#include "storage/status.hpp"

namespace asbuilt {

RigidTransform Translation(const Vec3& by);
// A turn of `radians` about the axis through `about` along `axis` (right-handed); kInvalidArgument
// when the axis is zero or anything is not finite.
Result<RigidTransform> Rotation(const Vec3& axis, const Vec3& about, double radians);

FeatureGeometry Moved(const FeatureGeometry& geometry, const RigidTransform& motion);
// The feature with its geometry moved; id, standard, sources and connections kept.
Feature Moved(const Feature& feature, const RigidTransform& motion);

// `count` copies of `features` (a set closed under Boolean operands), copy k (1..count) moved
// by k·step, ids from `first_id` up in the order of copies then features. kInvalidArgument when
// count < 1 or a Boolean's operand is not in the set.
Result<std::vector<Feature>> CopyFeatures(const std::vector<Feature>& features,
                                          std::uint64_t first_id, int count, const Vec3& step);

// `ids` and, recursively, the operands of the Booleans among them, ascending; kNotFound naming
// an id the model lacks.
Result<std::vector<std::uint64_t>> WithOperands(const FeatureModel& model,
                                                const std::vector<std::uint64_t>& ids);

// The edits (with descriptions like "move pipe 12", "move 3 features") that move, copy or delete
// the features `ids` of `model` (and their operands). Copies take ids from `first_id` (the
// model's next_feature_id). Deleting a Boolean's operand without the Boolean is refused.
Result<ModelEdit> MoveEdit(const FeatureModel& model, const std::vector<std::uint64_t>& ids,
                           const RigidTransform& motion, const std::string& verb = "move");
Result<ModelEdit> CopyEdit(const FeatureModel& model, const std::vector<std::uint64_t>& ids,
                           std::uint64_t first_id, int count, const Vec3& step);
Result<ModelEdit> DeleteEdit(const FeatureModel& model, const std::vector<std::uint64_t>& ids);

// Gives the features that have id 0 the next ids from `next` up that none of `features` holds;
// ids already given are kept (as `model add --json` and the API's edits take them).
void AssignIds(std::vector<Feature>& features, std::uint64_t next);

// "pipe 12" for one feature, "3 features" for several.
std::string DescribeFeatures(const FeatureModel& model, const std::vector<std::uint64_t>& ids);

}  // namespace asbuilt
