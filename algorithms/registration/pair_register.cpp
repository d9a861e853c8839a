#include "algorithms/registration/pair_register.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "algorithms/registration/pair_stages.hpp"

namespace asbuilt {
namespace {

using namespace pair_stages;
using Clock = std::chrono::steady_clock;

// What ICP's samples left out of each scan for its `mixed` layer.
void NoteMixedLeftOut(const IcpSamples& samples, PairOutcome& out) {
  out.source_mixed_left_out = samples.source.mixed_skipped;
  out.target_mixed_left_out = samples.target.mixed_skipped;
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
  NoteMixedLeftOut(samples, out);
  PairRegistration r = RegisterPointToPlane(samples.source, samples.target, initial, icp.icp);
  const Visibility seen =
      CheckVisibility(samples.source, samples.target, r.target_from_source, o.check);
  out.stages.push_back("icp from the archive's poses: " + std::to_string(r.iterations) +
                       " iterations, overlap " + Fixed(r.overlap, 2) + ", conflicts " +
                       Fixed(100 * seen.ConflictShare(), 1) + "%");
  if (seen.ConflictShare() > o.check.max_conflicts)
    r.warnings.push_back(ConflictWarning(seen.ConflictShare(), o.check));
  return r;
}

// Without a pose the line matching offers a periodic scene's images by the dozen, the truth
// among them but not first: in the simulated hall's pair 1 ← 0 it ranks 13th by line support,
// in 6 ← 7 57th, behind shifts by bays and half turns, since each scan has lines only on the
// columns near it. Each candidate's visibility at its line pose (good to centimetres) costs a pass
// over the samples where ICP costs dozens; the `icp_candidates` with the most evidence (agreeing
// samples less check.conflict_weight per conflict) go on to ICP, in their order. Measured on
// the hall's pairs 1 ← 0, 2 ← 1, 3 ← 2, 6 ← 7: the truth 166 000–200 000, the next 117 000 (a
// pose 0.2 m off), the bay shifts and half turns negative (10–35 % conflicts) or under 77 000
// (a pose 12 m off overlaps little).
void ScreenCandidates(const IcpSamples& samples, const PairRegisterOptions& o,
                      std::vector<RigidTransform>& starts, std::vector<std::size_t>& index,
                      PairOutcome& out) {
  const std::vector<Visibility> seen =
      CheckVisibilities(samples.source, samples.target, starts, o.check);
  std::vector<std::size_t> order(starts.size());
  for (std::size_t k = 0; k < order.size(); ++k)
    order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return seen[a].Evidence(o.check.conflict_weight) > seen[b].Evidence(o.check.conflict_weight);
  });
  order.resize(o.icp_candidates);
  std::sort(order.begin(), order.end());
  std::vector<RigidTransform> kept;
  std::string which;
  for (const std::size_t k : order) {
    kept.push_back(starts[k]);
    which += (which.empty() ? "" : ", ") + std::to_string(k);
  }
  out.stages.push_back("screened " + std::to_string(starts.size()) +
                       " line candidates by visibility before ICP: kept " + which);
  starts = std::move(kept);
  index = std::move(order);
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
  NoteMixedLeftOut(samples, out);
  std::vector<RigidTransform> starts{coarse.target_from_source};
  for (std::size_t k = 1; k < out.line_candidates.size(); ++k)
    starts.push_back(out.line_candidates[k].target_from_source);
  CandidateCheckOptions options = o.check;
  options.icp = icp.icp;
  // Which line candidate each start is; more than icp_candidates (no pose known) are screened.
  std::vector<std::size_t> index(starts.size());
  for (std::size_t k = 0; k < index.size(); ++k)
    index[k] = k;
  if (starts.size() > o.icp_candidates) {
    ScreenCandidates(samples, o, starts, index, out);
    options.by_evidence = true;
  }
  const CandidateCheck check = CheckCandidates(samples.source, samples.target, starts, options);
  out.stages.push_back("candidates: " + check.summary);
  PairRegistration lines = coarse;
  std::erase_if(lines.warnings,
                [](const std::string& w) { return Mentions(w, {"ambiguous line matches"}); });
  if (const std::size_t chosen = index[check.chosen]; chosen != 0) {
    const LineCandidate& won = out.line_candidates[chosen];
    out.stages.push_back("the points chose candidate " + std::to_string(chosen) + " (support " +
                         std::to_string(won.support) + ") over the lines' best (" +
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
    lines.warnings.push_back(ConflictWarning(conflicts, o.check) +
                             " ambiguous (is the prior too wide?)");
  else if (const std::uint32_t regions = check.visibility[check.chosen].conflict_regions;
           options.by_evidence && regions >= o.check.max_conflict_regions)
    lines.warnings.push_back(
        "conflicts: under the pose " + std::to_string(regions) + " cells of " +
        Fixed(o.check.region_cell, 1) + " m hold more samples in front of what the other " +
        "scanner saw than agreeing (at least " + std::to_string(o.check.region_conflicts) +
        " each, " + std::to_string(check.visibility[check.chosen].region_conflicts) +
        " in all): a surface out of place — an image of a symmetric scene? (no pose known)");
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

double Distance(const Vec3& a, const Vec3& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

// The targets FindSphereTargets finds at `radius`, as SphereTargets.
Status FindAt(const TileStore& store, const ScanInfo& scan, const PairRegisterOptions& o,
              double radius, std::vector<SphereTarget>& out) {
  SphereTargetOptions find = o.sphere_targets;
  find.radius = radius;
  find.cache_bytes = std::min<std::uint64_t>(find.cache_bytes, o.memory_bytes / 2);
  ASBUILT_ASSIGN_OR_RETURN(const SphereTargetSearch found,
                           FindSphereTargets(store, scan, find, o.cancel));
  for (const SphereTargetFit& f : found.targets)
    if (std::none_of(out.begin(), out.end(), [&](const SphereTarget& t) {
          return Distance(t.centre, f.centre) < std::min(t.radius, f.radius);
        }))
      out.push_back({f.centre, f.radius, f.covariance});
  return Status::Ok();
}

// The scan's targets with their centres' covariances: with a catalogue radius those
// FindSphereTargets finds (sphere_targets.hpp). Without, the radii of the spheres detection finds
// (within the window) say the catalogue's: each group of radii within the targets' radius
// tolerance is searched for at its median (detection misses small spheres a known radius finds:
// 40 of the monument survey's 48 seen at 720 × 360 against 48), and a detected sphere the search
// did not find is refitted at its own radius.
Result<std::vector<SphereTarget>> SpheresOf(const TileStore& store, const ScanInfo& scan,
                                            const PairRegisterOptions& o) {
  std::vector<SphereTarget> spheres;
  if (o.sphere_targets.radius > 0) {
    ASBUILT_RETURN_IF_ERROR(FindAt(store, scan, o, o.sphere_targets.radius, spheres));
    return spheres;
  }
  ProgressReporter progress("spheres of scan " + std::to_string(scan.id), 0, "strips", o.progress,
                            stderr);
  DetectMemory memory;
  memory.maps_bytes = std::min<std::uint64_t>(memory.maps_bytes, o.memory_bytes / 2);
  memory.cache_bytes = std::min<std::uint64_t>(memory.cache_bytes, o.memory_bytes / 2);
  ASBUILT_ASSIGN_OR_RETURN(const DetectResult detected,
                           DetectPrimitives(store, scan, o.detect, memory, 1, &progress, o.cancel));
  progress.Finish();
  std::vector<SphereTarget> detected_spheres;
  for (const DetectedPrimitive& p : detected.primitives)
    if (p.fit.primitive.type == PrimitiveType::kSphere &&
        p.fit.primitive.radius >= o.min_sphere_radius &&
        p.fit.primitive.radius <= o.max_sphere_radius)
      detected_spheres.push_back({p.fit.primitive.center, p.fit.primitive.radius});
  if (detected_spheres.empty()) return spheres;
  std::vector<double> radii;
  for (const SphereTarget& s : detected_spheres)
    radii.push_back(s.radius);
  std::sort(radii.begin(), radii.end());
  for (std::size_t k = 0; k < radii.size();) {
    std::size_t end = k + 1;
    while (end < radii.size() && radii[end] - radii[end - 1] <= o.targets.radius_tolerance)
      ++end;
    ASBUILT_RETURN_IF_ERROR(FindAt(store, scan, o, radii[(k + end) / 2], spheres));
    k = end;
  }
  std::vector<Vec3> centres;
  for (const SphereTarget& s : detected_spheres)
    centres.push_back(s.centre);
  ASBUILT_ASSIGN_OR_RETURN(
      const auto around,
      PointsAround(store, scan, centres, o.max_sphere_radius + o.sphere_targets.margin,
                   memory.cache_bytes));
  for (std::size_t k = 0; k < detected_spheres.size(); ++k) {
    SphereTarget s = detected_spheres[k];
    if (std::any_of(spheres.begin(), spheres.end(), [&](const SphereTarget& t) {
          return Distance(t.centre, s.centre) < std::min(t.radius, s.radius);
        }))
      continue;
    SphereTargetOptions refit = o.sphere_targets;
    refit.radius = s.radius;
    refit.min_points = std::min<std::uint64_t>(refit.min_points, o.detect.min_points);
    if (auto f = FitSphereTarget(around[k], s.centre, refit); f.ok())
      s = {f->centre, f->radius, f->covariance};
    spheres.push_back(s);
  }
  return spheres;
}

// `prior`: the current poses, unless both scans stand at the identity (no pose known).
Result<PairRegistration> ByTargets(const TileStore& store, const ScanInfo& source,
                                   const ScanInfo& target,
                                   const std::optional<RigidTransform>& prior,
                                   const PairRegisterOptions& o, PairOutcome& out) {
  ASBUILT_ASSIGN_OR_RETURN(const auto source_spheres, SpheresOf(store, source, o));
  ASBUILT_ASSIGN_OR_RETURN(const auto target_spheres, SpheresOf(store, target, o));
  out.source_spheres = source_spheres.size();
  out.target_spheres = target_spheres.size();
  TargetRegistrationOptions targets = o.targets;
  targets.max_tilt_degrees = std::min(targets.max_tilt_degrees, o.max_tilt_degrees);
  if (!targets.prior) targets.prior = prior;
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
  ASBUILT_ASSIGN_OR_RETURN(PairRegistration fine,
                           RefineByIcp(store, source, target, got->pair, o, out));
  if (o.refine) FuseTargets(source_spheres, target_spheres, *got, targets, fine);
  return fine;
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
  auto global = RegisterScansWithoutPose(store, source, target, o.global, icp, o.check);
  progress.Finish();
  if (global.ok()) {
    out.stages.push_back("global alignment: " + std::to_string(global->iterations) +
                         " ICP iterations, overlap " + Fixed(global->overlap, 2));
    global->warnings.insert(global->warnings.begin(), "lines not used: " + why);
    // The global alignment searches every rotation; a symmetric scene (a hall under a half turn)
    // fits a wrong one as well as the truth. Far from the current poses, it is a doubt, not a pose.
    // It searches every tilt too: a levelled scanner's scan turned over is no pose.
    const double tilt = TiltDegrees(global->target_from_source);
    if (tilt > o.max_tilt_degrees)
      global->warnings.push_back("ambiguous: the global alignment tilts the scan " +
                                 Fixed(tilt, 1) + " deg from the other's vertical (more than " +
                                 Fixed(o.max_tilt_degrees, 0) +
                                 "): upside down? (--max-tilt off where the scanner is not "
                                 "levelled)");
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
  // Without a prior the line matching's candidates range over every image of a symmetric or
  // periodic scene: more of them, screened by visibility before ICP (ScreenCandidates).
  PairRegisterOptions widened;
  if (!prior && options.refine) {
    widened = options;
    widened.matching.max_candidates =
        std::max(widened.matching.max_candidates, options.unposed_candidates);
  }
  const PairRegisterOptions& o = !prior && options.refine ? widened : options;
  Result<PairRegistration> r = Status::Internal("no method ran");
  switch (options.method) {
    case PairMethod::kIcp:
      r = ByIcp(store, source, target, guess, options, out);
      break;
    case PairMethod::kLines: {
      ASBUILT_ASSIGN_OR_RETURN(const SideLines* s, ScanLines(store, source, o, features));
      ASBUILT_ASSIGN_OR_RETURN(const SideLines* t, ScanLines(store, target, o, features));
      ASBUILT_ASSIGN_OR_RETURN(const PairRegistration lines, RegisterSides(*s, *t, prior, o, out));
      r = RefineByIcp(store, source, target, lines, o, out);
      break;
    }
    case PairMethod::kTargets:
      r = ByTargets(store, source, target, prior, options, out);
      break;
    case PairMethod::kAuto:
      r = ByAuto(store, source, target, prior, o, features, out);
      break;
  }
  if (!r.ok()) return r.status();
  out.registration = std::move(*r);
  out.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return out;
}

}  // namespace asbuilt
