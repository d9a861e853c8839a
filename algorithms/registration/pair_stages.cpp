#include "algorithms/registration/pair_stages.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "algorithms/registration/line_registration.hpp"

namespace asbuilt::pair_stages {

// The extent is the diagonal of the planes' boxes, which outliers far out do not stretch as they
// stretch a scan's box.
double PriorTranslation(const SideLines& a, const SideLines& b, const PairRegisterOptions& o) {
  if (o.prior_translation > 0) return o.prior_translation;
  double diagonal = 0;
  for (const SideLines* side : {&a, &b}) {
    std::array<double, 6> box{1e300, 1e300, 1e300, -1e300, -1e300, -1e300};
    for (const SupportedPlane& p : side->planes.planes)
      for (int c = 0; c < 3; ++c) {
        box[c] = std::min(box[c], p.bbox[c]);
        box[c + 3] = std::max(box[c + 3], p.bbox[c + 3]);
      }
    if (box[0] <= box[3])
      diagonal = std::max(diagonal, std::hypot(box[3] - box[0], box[4] - box[1], box[5] - box[2]));
  }
  return std::max(1.0, 0.1 * diagonal);
}

bool IsIdentity(const std::array<double, 16>& pose) {
  return pose == std::array<double, 16>{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
}

// The planes and lines of a scan, from the cache where it has them.
Result<const SideLines*> ScanLines(const TileStore& store, const ScanInfo& scan,
                                   const PairRegisterOptions& o, ScanFeatureCache& cache) {
  if (const auto it = cache.find(scan.id); it != cache.end()) return &it->second;
  SideLines side;
  ProgressReporter progress("planes of scan " + std::to_string(scan.id), 0, "tiles", o.progress,
                            stderr, "points");
  ASBUILT_ASSIGN_OR_RETURN(
      side.planes, FindScanPlanes(store, scan, o.planes, o.memory_bytes, &progress, o.cancel));
  progress.Finish();
  ASBUILT_ASSIGN_OR_RETURN(side.lines,
                           FindPlaneLines(side.planes.planes, side.planes.supports, o.lines));
  return &cache.emplace(scan.id, std::move(side)).first->second;
}

// Line registration of two sides: the match file's matches, or found automatically.
Result<PairRegistration> RegisterSides(const SideLines& source, const SideLines& target,
                                       const std::optional<RigidTransform>& prior,
                                       const PairRegisterOptions& o, PairOutcome& out) {
  out.source_lines = source.lines.lines.size();
  out.target_lines = target.lines.lines.size();
  if (!o.matches_file.empty()) {
    ASBUILT_ASSIGN_OR_RETURN(
        out.matches, ReadLineMatchesFile(o.matches_file, out.source_lines, out.target_lines));
    ASBUILT_ASSIGN_OR_RETURN(PairRegistration r,
                             RegisterLines(source.lines.lines, target.lines.lines, out.matches,
                                           o.matching.registration));
    r.overlap = out.source_lines ? double(out.matches.size()) / double(out.source_lines) : 0;
    out.stages.push_back("lines: " + std::to_string(out.matches.size()) + " matches read from " +
                         o.matches_file);
    return r;
  }
  LineMatchingOptions matching_options = o.matching;
  matching_options.max_tilt_degrees =
      std::min(matching_options.max_tilt_degrees, o.max_tilt_degrees);
  if (prior && !matching_options.prior) {
    matching_options.prior = prior;
    matching_options.prior_translation = PriorTranslation(source, target, o);
  }
  auto found = MatchLines(source.lines.lines, target.lines.lines, source.planes.planes,
                          target.planes.planes, matching_options);
  // All lines parallel (a corridor) is the scans' geometry, not the caller's mistake: bad input.
  if (!found.ok() && found.status().code() == StatusCode::kInvalidArgument)
    return Status::BadInput(found.status().message());
  if (!found.ok()) return found.status();
  const LineMatching& matching = *found;
  out.matches = matching.matches;
  out.line_candidates = matching.candidates;
  LineRegistrationOptions refine = o.matching.registration;
  refine.initial = matching.target_from_source;
  ASBUILT_ASSIGN_OR_RETURN(PairRegistration r, RegisterLines(source.lines.lines, target.lines.lines,
                                                             out.matches, refine));
  // A fit of the matched lines that turns beyond the prior is no refinement of the matching's
  // pose (a wrong match among three perpendicular lines flips the monument's by a half turn).
  // Nor is one that tilts beyond the limit of a levelled scanner.
  if ((prior &&
       RotationErrorDegrees(r.target_from_source, *prior) > matching_options.prior_degrees) ||
      TiltDegrees(r.target_from_source) > matching_options.max_tilt_degrees) {
    r.target_from_source = matching.target_from_source;
    r.warnings.push_back(
        "the line fit of the matches turns beyond the prior or the tilt limit: the matching's "
        "pose kept (a wrong match?)");
  }
  r.overlap = out.source_lines ? double(out.matches.size()) / double(out.source_lines) : 0;
  r.warnings.insert(r.warnings.begin(), matching.warnings.begin(), matching.warnings.end());
  out.stages.push_back(
      "lines: " + std::to_string(out.source_lines) + " source and " +
      std::to_string(out.target_lines) + " target lines, " + std::to_string(out.matches.size()) +
      " matched (" + std::to_string(matching.hypotheses) + " hypotheses, support " +
      std::to_string(matching.support) + ", second " + std::to_string(matching.second_support) +
      ", " + std::to_string(matching.candidates.size()) + " distinct poses" +
      (prior ? ", rotations within " + Fixed(matching_options.prior_degrees, 0) +
                   "° and translations within " + Fixed(matching_options.prior_translation, 1) +
                   " m of the current poses'"
             : std::string(", no prior pose")) +
      (matching_options.max_tilt_degrees < 180
           ? ", tilts within " + Fixed(matching_options.max_tilt_degrees, 0) + "°"
           : std::string()) +
      ")");
  return r;
}

// The ICP refinement of a pose found by lines or targets: the earlier stage's warnings kept
// (an ambiguous match stays ambiguous however well ICP then fits it), its method appended.
PairRegistration Refined(const PairRegistration& coarse, PairRegistration fine) {
  fine.method = coarse.method + "+icp";
  std::vector<std::string> warnings;
  for (const std::string& w : coarse.warnings)
    warnings.push_back(coarse.method + ": " + w);
  for (const std::string& w : fine.warnings)
    warnings.push_back("icp: " + w);
  fine.warnings = std::move(warnings);
  if (fine.residuals.empty()) fine.residuals = coarse.residuals;
  return fine;
}

ScanIcpOptions RefineOptions(const PairRegisterOptions& o) {
  ScanIcpOptions icp = o.icp;
  icp.icp.max_distance_start = std::min(icp.icp.max_distance_start, o.refine_distance);
  icp.memory_bytes = std::min(icp.memory_bytes, o.memory_bytes);
  return icp;
}

bool Mentions(const std::string& warning, std::initializer_list<std::string_view> words) {
  return std::any_of(words.begin(), words.end(),
                     [&](std::string_view w) { return warning.find(w) != std::string::npos; });
}

}  // namespace asbuilt::pair_stages
