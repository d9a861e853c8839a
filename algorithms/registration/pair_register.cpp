#include "algorithms/registration/pair_register.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <limits>

#include "algorithms/registration/line_registration.hpp"
#include "algorithms/registration/model_sampling.hpp"

namespace asbuilt {
namespace {

using Clock = std::chrono::steady_clock;

std::string Fixed(double v, int digits) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", digits, v);
  return text;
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

// The translation bound of the line matching's prior: the option, else a tenth of the larger
// side's extent — the diagonal of its planes' boxes, which outliers far out do not stretch as
// they stretch a scan's box — at least 1 m.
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
  if (prior &&
      RotationErrorDegrees(r.target_from_source, *prior) > matching_options.prior_degrees) {
    r.target_from_source = matching.target_from_source;
    r.warnings.push_back(
        "the line fit of the matches turns beyond the prior: the matching's pose "
        "kept (a wrong match?)");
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

// The candidate check's doubt of a pose: more of the samples than check.max_conflicts lie in
// front of what the other scanner saw.
std::string ConflictWarning(double share, const PairRegisterOptions& o) {
  return "conflicts: under the pose " + Fixed(100 * share, 1) +
         "% of the tested samples lie in front of what the other scanner saw (more than " +
         Fixed(100 * o.check.max_conflicts, 1) + "%): a wrong pose?";
}

// ICP from the archive's poses (method icp), then the visibility test of the candidate check on
// its result: ICP alone cannot see a local minimum that fits as tightly as the truth (two hall
// stations started 0.3 m apart along the hall converge 0.34 m off at overlap 0.45: the floor,
// walls and ceiling fit, the columns do not correspond), but the samples of one scan then lie in
// front of what the other saw through the gaps between the columns.
Result<PairRegistration> ByIcp(const TileStore& store, const ScanInfo& source,
                               const ScanInfo& target, const RigidTransform& initial,
                               const PairRegisterOptions& o, PairOutcome& out) {
  ScanIcpOptions icp = o.icp;
  icp.memory_bytes = std::min(icp.memory_bytes, o.memory_bytes);
  ASBUILT_ASSIGN_OR_RETURN(const IcpSamples samples, SampleScansForIcp(store, source, target, icp));
  PairRegistration r = RegisterPointToPlane(samples.source, samples.target, initial, icp.icp);
  const Visibility seen =
      CheckVisibility(samples.source, samples.target, r.target_from_source, o.check);
  out.stages.push_back("icp from the archive's poses: " + std::to_string(r.iterations) +
                       " iterations, overlap " + Fixed(r.overlap, 2) + ", conflicts " +
                       Fixed(100 * seen.ConflictShare(), 1) + "%");
  if (seen.ConflictShare() > o.check.max_conflicts)
    r.warnings.push_back(ConflictWarning(seen.ConflictShare(), o));
  return r;
}

// The ICP refinement from each of the line matching's distinct poses, the points choosing
// (candidate_check.hpp). The matching's doubt whether another pose fits as well is answered by
// the points now: its "ambiguous line matches" goes, and a rival as good after ICP makes the
// result ambiguous. Where another candidate than the lines' best wins, the best's line fit (its
// matches, residuals and their warnings) is not this pose's: the winner's agreeing lines replace
// them.
Result<PairRegistration> RefineCandidates(const TileStore& store, const ScanInfo& source,
                                          const ScanInfo& target, const PairRegistration& coarse,
                                          const PairRegisterOptions& o, PairOutcome& out) {
  const ScanIcpOptions icp = RefineOptions(o);
  ASBUILT_ASSIGN_OR_RETURN(const IcpSamples samples, SampleScansForIcp(store, source, target, icp));
  std::vector<RigidTransform> starts{coarse.target_from_source};
  for (std::size_t k = 1; k < out.line_candidates.size(); ++k)
    starts.push_back(out.line_candidates[k].target_from_source);
  CandidateCheckOptions options = o.check;
  options.icp = icp.icp;
  const CandidateCheck check = CheckCandidates(samples.source, samples.target, starts, options);
  out.stages.push_back("candidates: " + check.summary);
  PairRegistration lines = coarse;
  std::erase_if(lines.warnings,
                [](const std::string& w) { return Mentions(w, {"ambiguous line matches"}); });
  if (check.chosen != 0) {
    const LineCandidate& won = out.line_candidates[check.chosen];
    out.stages.push_back("the points chose candidate " + std::to_string(check.chosen) +
                         " (support " + std::to_string(won.support) + ") over the lines' best (" +
                         std::to_string(out.line_candidates[0].support) + ")");
    out.matches = won.matches;
    lines.target_from_source = won.target_from_source;
    lines.residuals.clear();
    std::erase_if(lines.warnings, [](const std::string& w) {
      return Mentions(w, {"wrong match", "not determined"});
    });
  }
  const PairRegistration& fine = check.results[check.chosen];
  const double conflicts = check.visibility[check.chosen].ConflictShare();
  if (conflicts > o.check.max_conflicts)
    lines.warnings.push_back(ConflictWarning(conflicts, o) + " ambiguous (is the prior too wide?)");
  // The lines' doubts about what lines cannot see — a slide along parallel lines (whose virtual
  // segments then slide without converging), few lines in common — are answered where the points
  // fix the pose: ICP without doubts of its own, and few conflicts.
  if (FlagsOf(fine).empty() && conflicts <= o.check.max_conflicts) {
    const auto before = lines.warnings.size();
    std::erase_if(lines.warnings, [](const std::string& w) {
      return Mentions(w, {"not determined", "do the scans overlap", "did not converge in"});
    });
    if (lines.warnings.size() < before)
      out.stages.push_back(
          "the lines' doubts (parallel lines, few in common, not converged) answered by ICP");
  }
  if (check.rival) {
    const PairRegistration& rival = check.results[*check.rival];
    lines.warnings.push_back(
        "ambiguous: ICP from another candidate pose reaches overlap " + Fixed(rival.overlap, 3) +
        " against the chosen one's " + Fixed(fine.overlap, 3) + ", " +
        Fixed(RotationErrorDegrees(rival.target_from_source, fine.target_from_source), 1) +
        "° and " + Fixed(TranslationError(rival.target_from_source, fine.target_from_source), 2) +
        " m from it (a periodic scene?)");
  }
  out.stages.push_back("icp refinement: " + std::to_string(fine.iterations) + " iterations, " +
                       Fixed(1e3 * fine.residual_rms, 2) + " mm RMS, overlap " +
                       Fixed(fine.overlap, 2));
  return Refined(lines, fine);
}

Result<PairRegistration> RefineByIcp(const TileStore& store, const ScanInfo& source,
                                     const ScanInfo& target, const PairRegistration& coarse,
                                     const PairRegisterOptions& o, PairOutcome& out) {
  if (!o.refine) return coarse;
  if (!out.line_candidates.empty())  // the matching's poses (one or more): visibility checks them
    return RefineCandidates(store, source, target, coarse, o, out);
  ASBUILT_ASSIGN_OR_RETURN(
      PairRegistration fine,
      RegisterScansIcp(store, source, target, coarse.target_from_source, RefineOptions(o)));
  out.stages.push_back("icp refinement: " + std::to_string(fine.iterations) + " iterations, " +
                       Fixed(1e3 * fine.residual_rms, 2) + " mm RMS, overlap " +
                       Fixed(fine.overlap, 2));
  return Refined(coarse, std::move(fine));
}

// The spheres detection finds in `scan` whose radius lies within the window.
Result<std::vector<SphereTarget>> SpheresOf(const TileStore& store, const ScanInfo& scan,
                                            const PairRegisterOptions& o) {
  ProgressReporter progress("spheres of scan " + std::to_string(scan.id), 0, "strips", o.progress,
                            stderr);
  DetectMemory memory;
  memory.maps_bytes = std::min<std::uint64_t>(memory.maps_bytes, o.memory_bytes / 2);
  memory.cache_bytes = std::min<std::uint64_t>(memory.cache_bytes, o.memory_bytes / 2);
  ASBUILT_ASSIGN_OR_RETURN(const DetectResult detected,
                           DetectPrimitives(store, scan, o.detect, memory, 1, &progress, o.cancel));
  progress.Finish();
  std::vector<SphereTarget> spheres;
  for (const DetectedPrimitive& p : detected.primitives)
    if (p.fit.primitive.type == PrimitiveType::kSphere &&
        p.fit.primitive.radius >= o.min_sphere_radius &&
        p.fit.primitive.radius <= o.max_sphere_radius)
      spheres.push_back({p.fit.primitive.center, p.fit.primitive.radius});
  return spheres;
}

Result<PairRegistration> ByTargets(const TileStore& store, const ScanInfo& source,
                                   const ScanInfo& target, const RigidTransform& initial,
                                   const PairRegisterOptions& o, PairOutcome& out) {
  ASBUILT_ASSIGN_OR_RETURN(const auto source_spheres, SpheresOf(store, source, o));
  ASBUILT_ASSIGN_OR_RETURN(const auto target_spheres, SpheresOf(store, target, o));
  out.source_spheres = source_spheres.size();
  out.target_spheres = target_spheres.size();
  TargetRegistrationOptions targets = o.targets;
  if (!targets.prior) targets.prior = initial;
  auto got = RegisterTargets(source_spheres, target_spheres, targets);
  if (!got.ok())
    return Status(got.status().code(),
                  "targets: " + std::to_string(out.source_spheres) + " spheres in scan " +
                      std::to_string(source.id) + ", " + std::to_string(out.target_spheres) +
                      " in scan " + std::to_string(target.id) + ": " + got.status().message());
  out.target_matches = got->matches;
  out.stages.push_back("targets: " + std::to_string(out.source_spheres) + " and " +
                       std::to_string(out.target_spheres) + " spheres, " +
                       std::to_string(got->matches.size()) + " matched");
  return RefineByIcp(store, source, target, got->pair, o, out);
}

// auto: lines where both sides have enough and the matching finds a pose, else global alignment.
Result<PairRegistration> ByAuto(const TileStore& store, const ScanInfo& source,
                                const ScanInfo& target, const std::optional<RigidTransform>& prior,
                                const PairRegisterOptions& o, ScanFeatureCache& cache,
                                PairOutcome& out) {
  ASBUILT_ASSIGN_OR_RETURN(const SideLines* s, ScanLines(store, source, o, cache));
  ASBUILT_ASSIGN_OR_RETURN(const SideLines* t, ScanLines(store, target, o, cache));
  out.source_lines = s->lines.lines.size();
  out.target_lines = t->lines.lines.size();
  std::string why;
  if (!o.matches_file.empty()) {  // the user's matches: lines, whatever comes of them
    ASBUILT_ASSIGN_OR_RETURN(const PairRegistration lines, RegisterSides(*s, *t, prior, o, out));
    return RefineByIcp(store, source, target, lines, o, out);
  }
  if (out.source_lines >= o.min_lines && out.target_lines >= o.min_lines) {
    auto lines = RegisterSides(*s, *t, prior, o, out);
    if (lines.ok()) return RefineByIcp(store, source, target, *lines, o, out);
    if (lines.status().code() != StatusCode::kNotFound &&
        lines.status().code() != StatusCode::kBadInput)
      return lines.status();
    why = lines.status().message();
  } else {
    why = std::to_string(out.source_lines) + " source and " + std::to_string(out.target_lines) +
          " target lines (fewer than " + std::to_string(o.min_lines) + ")";
  }
  out.stages.push_back("lines not used: " + why + "; global alignment without pose");
  ProgressReporter progress("global alignment", 0, "stages", o.progress, stderr);
  ScanIcpOptions icp = o.icp;
  icp.memory_bytes = std::min(icp.memory_bytes, o.memory_bytes);
  auto global = RegisterScansWithoutPose(store, source, target, o.global, icp);
  progress.Finish();
  if (global.ok()) {
    out.stages.push_back("global alignment: " + std::to_string(global->iterations) +
                         " ICP iterations, overlap " + Fixed(global->overlap, 2));
    global->warnings.insert(global->warnings.begin(), "lines not used: " + why);
    // The global alignment searches every rotation; a symmetric scene (a hall under a half turn)
    // fits a wrong one as well as the truth. Far from the current poses, it is a doubt, not a pose.
    if (prior) {
      const double off = RotationErrorDegrees(global->target_from_source, *prior);
      if (off > o.matching.prior_degrees)
        global->warnings.push_back("ambiguous: the global alignment turns the scan " +
                                   Fixed(off, 1) + " deg from its current pose (more than " +
                                   Fixed(o.matching.prior_degrees, 0) + "): a symmetric scene?");
    }
  }
  return global;
}

// The triangles' total area, square metres.
double Area(std::span<const Vec3> v, std::span<const std::array<std::uint32_t, 3>> triangles) {
  double area = 0;
  for (const auto& t : triangles) {
    const Vec3 &a = v[t[0]], &b = v[t[1]], &c = v[t[2]];
    const Vec3 u{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    area += 0.5 * std::hypot(u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                             u[0] * w[1] - u[1] * w[0]);
  }
  return area;
}

// ICP's overlap (the share of the scan's samples with a correspondence) says how much of the scan
// is model — a monument station is mostly ground — not how well the model is fitted: its low
// overlap is replaced by the share of the samples where the model lies that lie on it, and the
// samples behind the model (the scanner saw through it) are conflicts (model_view.hpp).
void JudgeAgainstModel(const ScanCloud& model, const ScanCloud& scan, const PairRegisterOptions& o,
                       PairRegistration& fine) {
  const ModelAgreement seen = AgreementOf(model, scan, fine.target_from_source, o.model_view);
  std::erase_if(fine.warnings, [](const std::string& w) { return Mentions(w, {"low overlap"}); });
  fine.overlap = seen.AgreeShare();
  if (seen.in_view < o.icp.icp.min_correspondences)
    fine.warnings.push_back("no overlap: " + std::to_string(seen.in_view) +
                            " of the scan's samples lie where the model is seen from the pose");
  else if (fine.overlap < o.model_low_overlap)
    fine.warnings.push_back("low overlap: " + Fixed(100 * fine.overlap, 1) + "% of the " +
                            std::to_string(seen.in_view) +
                            " scan samples where the model lies are on it (below " +
                            Fixed(100 * o.model_low_overlap, 0) + "%)");
  if (seen.in_view >= o.icp.icp.min_correspondences && seen.BehindShare() > o.check.max_conflicts)
    fine.warnings.push_back(
        "conflicts: " + Fixed(100 * seen.BehindShare(), 1) + "% of the scan samples where the " +
        "model lies are behind it (the scanner saw through the model; more than " +
        Fixed(100 * o.check.max_conflicts, 1) +
        "%): a wrong pose, or parts of the model not built?");
}

// The model's normals (their windings') turned to face a scanner at `eye`: a scan's normals face
// its scanner, and ICP compares them signed.
void TurnTo(const std::vector<Vec3f>& normals, const Vec3& eye, ScanCloud& model) {
  for (std::size_t k = 0; k < model.points.size(); ++k) {
    const auto& p = model.points[k];
    const auto& n = normals[k];
    const bool away = n[0] * (eye[0] - p[0]) + n[1] * (eye[1] - p[1]) + n[2] * (eye[2] - p[2]) < 0;
    model.normals[k] = away ? Vec3f{-n[0], -n[1], -n[2]} : n;
  }
}

// Which ICP result against the model to keep: the fewest scan samples behind the model (the
// scanner saw through it), within check.tie_conflicts the most on it; a distinct pose as free of
// conflicts with `ambiguity_ratio` of the agreement is a rival (a symmetric model: the
// monument's four sides fit a quarter turn as well).
std::pair<std::size_t, std::optional<std::size_t>> ChooseModelFit(
    const std::vector<PairRegistration>& fits, const std::vector<ModelAgreement>& seen,
    const CandidateCheckOptions& c, double low_overlap, double ambiguity_ratio) {
  // A fit with little of the scan on the model has few conflicts for want of samples: fits with
  // `low_overlap` of their samples on the model go first.
  std::size_t best = 0;
  for (std::size_t k = 1; k < fits.size(); ++k) {
    const bool full = seen[k].AgreeShare() >= low_overlap;
    if (full != (seen[best].AgreeShare() >= low_overlap)) {
      if (full) best = k;
      continue;
    }
    const double d = seen[k].BehindShare() - seen[best].BehindShare();
    if (d < -c.tie_conflicts ||
        (std::abs(d) <= c.tie_conflicts && seen[k].AgreeShare() > seen[best].AgreeShare()))
      best = k;
  }
  std::optional<std::size_t> rival;
  for (std::size_t k = 0; k < fits.size(); ++k) {
    if (k == best) continue;
    const bool distinct =
        RotationErrorDegrees(fits[k].target_from_source, fits[best].target_from_source) >
            c.distinct_degrees ||
        TranslationError(fits[k].target_from_source, fits[best].target_from_source) >
            c.distinct_metres;
    if (distinct && seen[k].BehindShare() <= seen[best].BehindShare() + c.tie_conflicts &&
        seen[k].AgreeShare() >= ambiguity_ratio * seen[best].AgreeShare() &&
        (!rival || seen[k].AgreeShare() > seen[*rival].AgreeShare()))
      rival = k;
  }
  return {best, rival};
}

// Points on the model's triangles at the scan's voxel, coarsened until they fit the target bound.
ScanCloud ModelCloud(const ModelTarget& model, const PairRegisterOptions& o) {
  const double area = Area(model.vertices, model.triangles);
  double spacing = std::max(o.icp.voxel, 1e-3);
  while (area / (spacing * spacing) > double(o.icp.target_points))
    spacing *= 2;
  return SampleTriangles(model.vertices, model.triangles, spacing, o.icp.target_points);
}

// The lines' warnings once the rays have chosen among ICP's fits from their candidates (starts:
// the lines' fit, then the matching's candidates, its best first), as RefineCandidates treats
// them for two scans.
PairRegistration AnswerLineDoubts(const PairRegistration& coarse, std::size_t chosen,
                                  std::optional<std::size_t> rival,
                                  const std::vector<PairRegistration>& fits,
                                  const std::vector<ModelAgreement>& seen,
                                  const PairRegistration& fine, PairOutcome& out) {
  PairRegistration lines = coarse;
  std::erase_if(lines.warnings,
                [](const std::string& w) { return Mentions(w, {"ambiguous line matches"}); });
  if (chosen > 1) {
    const LineCandidate& won = out.line_candidates[chosen - 1];
    out.stages.push_back("the rays chose candidate " + std::to_string(chosen - 1) +
                         " over the lines' best");
    out.matches = won.matches;
    lines.target_from_source = won.target_from_source;
    lines.residuals.clear();
    std::erase_if(lines.warnings, [](const std::string& w) {
      return Mentions(w, {"wrong match", "not determined"});
    });
  }
  if (FlagsOf(fine).empty())
    std::erase_if(lines.warnings, [](const std::string& w) {
      return Mentions(w, {"not determined", "do the scans overlap", "did not converge in"});
    });
  if (rival)
    lines.warnings.push_back(
        "ambiguous: ICP from another candidate pose fits the model as well (" +
        Fixed(100 * seen[*rival].AgreeShare(), 1) + "% on it against " +
        Fixed(100 * seen[chosen].AgreeShare(), 1) + "%), " +
        Fixed(RotationErrorDegrees(fits[*rival].target_from_source, fine.target_from_source), 1) +
        "° and " +
        Fixed(TranslationError(fits[*rival].target_from_source, fine.target_from_source), 2) +
        " m from it (a symmetric model?)");
  return lines;
}

// ICP of the scan's sample against points sampled on the model's triangles, from `coarse` and,
// after lines, from each of the line matching's distinct poses, the rays choosing (as
// RefineCandidates does for two scans): the lines' "ambiguous line matches" is answered by the
// points, and where ICP fixes the pose without doubts, so are their "not determined" and "did not
// converge".
Result<PairRegistration> RefineToModel(const TileStore& store, const ScanInfo& source,
                                       const ModelTarget& model, const PairRegistration& coarse,
                                       bool after_lines, const PairRegisterOptions& o,
                                       PairOutcome& out) {
  if (model.triangles.empty()) {
    out.stages.push_back("no ICP refinement: the model has no triangles");
    return coarse;
  }
  CloudSampling sampling;
  sampling.voxel = o.icp.voxel;
  sampling.max_points = o.icp.source_samples;
  ASBUILT_ASSIGN_OR_RETURN(const ScanCloud scan_cloud, SampleScan(store, source, sampling));
  ScanCloud model_cloud = ModelCloud(model, o);
  const std::vector<Vec3f> normals = model_cloud.normals;
  IcpOptions icp = o.icp.icp;
  if (after_lines) icp.max_distance_start = std::min(icp.max_distance_start, o.refine_distance);
  icp.max_point_gap = std::max(icp.max_point_gap, 2 * model_cloud.voxel);
  std::vector<RigidTransform> starts{coarse.target_from_source};
  if (after_lines)
    for (const LineCandidate& c : out.line_candidates)
      starts.push_back(c.target_from_source);
  std::vector<PairRegistration> fits;
  std::vector<ModelAgreement> seen;
  std::string summary;
  for (const RigidTransform& start : starts) {
    TurnTo(normals, start.translation, model_cloud);
    fits.push_back(RegisterPointToPlane(scan_cloud, model_cloud, start, icp));
    seen.push_back(
        AgreementOf(model_cloud, scan_cloud, fits.back().target_from_source, o.model_view));
    summary += (summary.empty() ? "" : ", ") + Fixed(100 * seen.back().AgreeShare(), 1) +
               "% on / " + Fixed(100 * seen.back().BehindShare(), 1) + "% behind";
  }
  const auto [chosen, rival] =
      ChooseModelFit(fits, seen, o.check, o.model_low_overlap, o.model_ambiguity_ratio);
  PairRegistration fine = fits[chosen];
  JudgeAgainstModel(model_cloud, scan_cloud, o, fine);
  out.stages.push_back("icp against " + std::to_string(model_cloud.points.size()) +
                       " points on the model (" + Fixed(1e3 * model_cloud.voxel, 0) +
                       " mm apart) from " + std::to_string(starts.size()) + " start(s) (" +
                       summary + "), the best: " + std::to_string(fine.iterations) +
                       " iterations, " + Fixed(100 * fine.overlap, 1) +
                       "% of the scan's samples where the model lies on it");
  if (!after_lines) return fine;
  const PairRegistration lines = AnswerLineDoubts(coarse, chosen, rival, fits, seen, fine, out);
  return Refined(lines, std::move(fine));
}

}  // namespace

Result<PairMethod> ParsePairMethod(std::string_view name) {
  for (const PairMethod m :
       {PairMethod::kLines, PairMethod::kIcp, PairMethod::kTargets, PairMethod::kAuto})
    if (name == PairMethodName(m)) return m;
  return Status::InvalidArgument("--method '" + std::string(name) +
                                 "': expected lines, icp, targets or auto");
}

const char* PairMethodName(PairMethod method) {
  switch (method) {
    case PairMethod::kLines:
      return "lines";
    case PairMethod::kIcp:
      return "icp";
    case PairMethod::kTargets:
      return "targets";
    case PairMethod::kAuto:
      return "auto";
  }
  return "?";
}

std::vector<std::string> FlagsOf(const PairRegistration& r) {
  // The words the stages' doubtful warnings carry (icp.hpp, line_matching.hpp,
  // line_registration.hpp, target_registration.hpp, global_alignment.hpp); a note such as "the
  // matching stopped at its cap" is not a doubt about the pose.
  static constexpr std::string_view kDoubts[] = {"low overlap",
                                                 "no overlap",
                                                 "degenerate",
                                                 "ambiguous",
                                                 "wrong match",
                                                 "not determined",
                                                 "do the scans overlap",
                                                 "did not converge",
                                                 "not converged",
                                                 "found no pose",
                                                 "conflicts:"};
  std::vector<std::string> flags;
  if (!r.converged) flags.push_back("not converged");
  for (const std::string& w : r.warnings)
    for (const std::string_view d : kDoubts)
      if (w.find(d) != std::string::npos) {
        flags.push_back(w);
        break;
      }
  return flags;
}

Result<PairOutcome> RegisterScanPair(const TileStore& store, const ScanInfo& source,
                                     const ScanInfo& target,
                                     const std::optional<RigidTransform>& initial,
                                     const PairRegisterOptions& options, ScanFeatureCache* cache) {
  const auto start = Clock::now();
  if (source.id == target.id)
    return Status::InvalidArgument("scan " + std::to_string(source.id) +
                                   " cannot be registered to itself");
  ScanFeatureCache local;
  ScanFeatureCache& features = cache ? *cache : local;
  PairOutcome out;
  out.method = options.method;
  RigidTransform guess;
  if (initial) {
    guess = *initial;
  } else {
    ASBUILT_ASSIGN_OR_RETURN(guess, PoseInitialGuess(source, target));
  }
  // The current poses as the prior that tells a symmetric scene's poses apart, unless both
  // scans stand at the identity (ingest's pose of a file without one: no pose known).
  const bool unposed = IsIdentity(source.pose) && IsIdentity(target.pose);
  const std::optional<RigidTransform> prior =
      options.use_prior && !unposed ? std::optional<RigidTransform>(guess) : std::nullopt;
  Result<PairRegistration> r = Status::Internal("no method ran");
  switch (options.method) {
    case PairMethod::kIcp:
      r = ByIcp(store, source, target, guess, options, out);
      break;
    case PairMethod::kLines: {
      ASBUILT_ASSIGN_OR_RETURN(const SideLines* s, ScanLines(store, source, options, features));
      ASBUILT_ASSIGN_OR_RETURN(const SideLines* t, ScanLines(store, target, options, features));
      ASBUILT_ASSIGN_OR_RETURN(const PairRegistration lines,
                               RegisterSides(*s, *t, prior, options, out));
      r = RefineByIcp(store, source, target, lines, options, out);
      break;
    }
    case PairMethod::kTargets:
      r = ByTargets(store, source, target, guess, options, out);
      break;
    case PairMethod::kAuto:
      r = ByAuto(store, source, target, prior, options, features, out);
      break;
  }
  if (!r.ok()) return r.status();
  out.registration = std::move(*r);
  out.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return out;
}

Result<ModelTarget> ModelTargetOf(std::string name, GaussMapPlanes planes,
                                  std::vector<Vec3> vertices,
                                  std::vector<std::array<std::uint32_t, 3>> triangles,
                                  const PlaneLineOptions& lines) {
  for (std::size_t k = 0; k < triangles.size(); ++k)
    for (const std::uint32_t i : triangles[k])
      if (i >= vertices.size())
        return Status::InvalidArgument(name + ": triangle " + std::to_string(k) + " names vertex " +
                                       std::to_string(i) + " of " +
                                       std::to_string(vertices.size()));
  ModelTarget model;
  model.name = std::move(name);
  ASBUILT_ASSIGN_OR_RETURN(model.lines.lines,
                           FindPlaneLines(planes.planes, planes.supports, lines));
  model.lines.planes = std::move(planes);
  model.vertices = std::move(vertices);
  model.triangles = std::move(triangles);
  return model;
}

Result<PairOutcome> RegisterScanToModel(const TileStore& store, const ScanInfo& source,
                                        const ModelTarget& model,
                                        const PairRegisterOptions& options) {
  const auto start = Clock::now();
  PairOutcome out;
  out.method = options.method;
  Result<PairRegistration> r = Status::Internal("no method ran");
  if (options.method == PairMethod::kTargets) {
    return Status::InvalidArgument(
        "--method targets needs two scans (a model has no spheres "
        "detected); use lines, icp or auto with --to-model");
  } else if (options.method == PairMethod::kIcp) {
    ASBUILT_ASSIGN_OR_RETURN(const RigidTransform pose, FromPose(source.pose));
    PairRegistration from_pose;
    from_pose.target_from_source = pose;
    from_pose.method = "pose";
    r = RefineToModel(store, source, model, from_pose, false, options, out);
  } else {
    ScanFeatureCache cache;
    ASBUILT_ASSIGN_OR_RETURN(const SideLines* s, ScanLines(store, source, options, cache));
    const std::optional<RigidTransform> prior =
        options.use_prior && !IsIdentity(source.pose)
            ? std::optional<RigidTransform>(FromPose(source.pose).value())
            : std::nullopt;
    ASBUILT_ASSIGN_OR_RETURN(const PairRegistration lines,
                             RegisterSides(*s, model.lines, prior, options, out));
    r = options.refine ? RefineToModel(store, source, model, lines, true, options, out)
                       : Result<PairRegistration>(lines);
  }
  if (!r.ok()) return r.status();
  out.registration = std::move(*r);
  out.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return out;
}

}  // namespace asbuilt
