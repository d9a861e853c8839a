// ModelValidation: whether a feature's parameters make sense and whether a set of features is a
// consistent model — the checks storage/model_store.hpp runs on the model every edit would make.
//
// Owns the rules: every number finite; sizes positive where a solid needs them (diameters,
// radii, lengths, thicknesses; a pipe's wall under its radius; an elbow's angle in (0, π]);
// directions unit (within 1e-6) and perpendicular where the type says so; texts and lists within
// storage/feature_codec.hpp's limits; ids non-zero, at most kMaxFeatureId and unique; connections
// name another existing feature and are recorded both ways; a Boolean has at least two distinct
// operands, each present and consumed by that Boolean (consumed_by), and every consumed feature is
// an operand of the Boolean it names (so no operand is consumed twice and there is no cycle).
// Errors: kInvalidArgument naming the feature and what is wrong ("feature 3 (pipe): connection
// to feature 9, which does not exist").
// Thread-safety: pure functions.
#pragma once

#include <cstdint>
#include <vector>

#include "storage/feature.hpp"
#include "storage/status.hpp"

namespace asbuilt {

// The largest feature id: 2^53 − 1, so that every id is a JSON number a browser reads exactly
// (and the next id never overflows).
inline constexpr std::uint64_t kMaxFeatureId = (1ull << 53) - 1;

// The feature's own parameters, texts and list lengths (no references to other features).
Status ValidateFeature(const Feature& feature);

// `features` ascending by id: each valid, and the references between them consistent.
Status ValidateModel(const std::vector<Feature>& features);

// A feature's source naming a scan that is not in `scan_ids`.
struct MissingScanSource {
  std::uint64_t feature_id = 0;
  std::uint32_t scan_id = 0;
  friend bool operator==(const MissingScanSource&, const MissingScanSource&) = default;
};
std::vector<MissingScanSource> ScansMissingFrom(const std::vector<Feature>& features,
                                                const std::vector<std::uint32_t>& scan_ids);

}  // namespace asbuilt
