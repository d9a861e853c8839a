// The stages `asbuilt register`'s chains share (pair_register.cpp for two scans,
// model_register.cpp for a scan and a model): one side's planes and lines (cached per scan), the
// line registration of two sides (a match file's matches or found automatically, the current
// poses as the matching's prior), the ICP refinement's options and how its warnings join the
// earlier stage's, and the words that find a warning.
// Thread-safety: pure functions; a ScanFeatureCache is one caller's.
#pragma once

#include <array>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>

#include "algorithms/registration/fixed_text.hpp"
#include "algorithms/registration/pair_register.hpp"

namespace asbuilt::pair_stages {

// Ingest's pose of a file without one: no pose known.
bool IsIdentity(const std::array<double, 16>& pose);

// The planes and lines of a scan, from the cache where it has them.
Result<const SideLines*> ScanLines(const TileStore& store, const ScanInfo& scan,
                                   const PairRegisterOptions& o, ScanFeatureCache& cache);

// How far the matching's translation may stray from the prior's: o.prior_translation, or a tenth
// of the larger side's extent (its planes' box diagonal), 1 m at least.
double PriorTranslation(const SideLines& a, const SideLines& b, const PairRegisterOptions& o);

// Line registration of two sides: the match file's matches, or found automatically (with
// `prior`, the matching's rotation, translation and tilt bounds about it); the matches, the
// matching's candidates and a stage line go into `out`.
Result<PairRegistration> RegisterSides(const SideLines& source, const SideLines& target,
                                       const std::optional<RigidTransform>& prior,
                                       const PairRegisterOptions& o, PairOutcome& out);

// The ICP refinement of a pose found by lines or targets: the earlier stage's warnings kept
// (an ambiguous match stays ambiguous however well ICP then fits it), its method appended.
PairRegistration Refined(const PairRegistration& coarse, PairRegistration fine);

// ICP's options for a refinement: starting at refine_distance, within the memory budget.
ScanIcpOptions RefineOptions(const PairRegisterOptions& o);

// Whether `warning` contains any of `words`.
bool Mentions(const std::string& warning, std::initializer_list<std::string_view> words);

}  // namespace asbuilt::pair_stages
