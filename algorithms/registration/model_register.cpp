#include "algorithms/registration/model_register.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

#include "algorithms/registration/model_sampling.hpp"
#include "algorithms/registration/pair_stages.hpp"
#include "storage/vec3.hpp"

namespace asbuilt {
namespace {

using namespace pair_stages;
using Clock = std::chrono::steady_clock;

// A model's hypothesis lines: a site's model holds hundreds of lines in each direction where a
// scan holds tens.
constexpr std::size_t kModelHypothesisLines = 120;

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
  out.source_mixed_left_out = scan_cloud.mixed_skipped;
  ScanCloud model_cloud = ModelCloud(model, o);
  const std::vector<Vec3f> normals = model_cloud.normals;
  IcpOptions icp = o.icp.icp;
  // Not refine_distance after lines, as between scans: against a site's model the lines' poses
  // are good to centimetres or off by one of its periods (the rack's x lines agree with the beam
  // 0.3 m or 1.25 m over, and ICP from 0.2 m stays there: 61.5 % on the model, 20 % behind it,
  // where from 1 m it comes to the truth, 92 % on, 0.9 % behind).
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

// The model's lines a scan standing about `station` could see: each clipped to the sphere of
// `reach` about it, so that a 68 m run along a rack weighs by its part in reach, not its whole
// length; lines outside it left out; nearest first, the order the balanced choice keeps among
// lines of equal length (the bays of a periodic model nearest the scan first). index[k] is the
// model's index of the kth line.
struct LinesInReach {
  SideLines side;
  std::vector<std::uint32_t> index;
};

LinesInReach ModelLinesInReach(const SideLines& model, const Vec3& station, double reach) {
  std::vector<std::pair<double, std::uint32_t>> near;  // distance to the station, model index
  std::vector<PlaneLine> clipped(model.lines.lines.size());
  for (std::uint32_t k = 0; k < model.lines.lines.size(); ++k) {
    PlaneLine line = model.lines.lines[k];
    const Vec3 from = vec3::Sub(line.start, station);
    const double length = vec3::Norm(vec3::Sub(line.end, line.start));
    // |from + s d|² ≤ reach² for s in [0, length].
    const double b = vec3::Dot(line.direction, from);
    const double disc = b * b - (vec3::Dot(from, from) - reach * reach);
    if (disc < 0) continue;
    const double lo = std::max(0.0, -b - std::sqrt(disc));
    const double hi = std::min(length, -b + std::sqrt(disc));
    if (lo > hi) continue;
    const Vec3 start = line.start;
    line.start = vec3::Add(start, vec3::Scale(line.direction, lo));
    line.end = vec3::Add(start, vec3::Scale(line.direction, hi));
    const double nearest = std::clamp(-b, lo, hi);
    near.push_back({vec3::Norm(vec3::Add(from, vec3::Scale(line.direction, nearest))), k});
    clipped[k] = line;
  }
  std::stable_sort(near.begin(), near.end());
  LinesInReach out;
  out.side.planes = model.planes;
  for (const auto& [distance, k] : near) {
    out.side.lines.lines.push_back(clipped[k]);
    out.index.push_back(k);
  }
  return out;
}

// How far from its scanner a scan's planes reach (their boxes' farthest corner), metres.
double ScanReach(const SideLines& scan) {
  double reach = 0;
  for (const SupportedPlane& p : scan.planes.planes)
    for (int corner = 0; corner < 8; ++corner)
      reach = std::max(reach, std::hypot(p.bbox[corner & 1 ? 3 : 0], p.bbox[corner & 2 ? 4 : 1],
                                         p.bbox[corner & 4 ? 5 : 2]));
  return reach;
}

// Line registration of the scan to the model: with a prior, on the model's lines in reach of the
// scan (its planes' reach plus the prior's translation bound about the prior's scanner position),
// the target's hypothesis lines balanced over its directions; the matches given back in the
// model's line indices.
Result<PairRegistration> LinesToModel(const SideLines& scan, const ModelTarget& model,
                                      const std::optional<RigidTransform>& prior,
                                      const PairRegisterOptions& options, PairOutcome& out) {
  PairRegisterOptions o = options;
  o.matching.target_max_lines = kModelHypothesisLines;
  o.matching.balance_target_directions = true;
  if (!prior) return RegisterSides(scan, model.lines, prior, o, out);
  const double reach = ScanReach(scan) + PriorTranslation(scan, model.lines, options);
  const LinesInReach near = ModelLinesInReach(model.lines, prior->translation, reach);
  out.stages.push_back("model lines within " + Fixed(reach, 1) +
                       " m of the current pose: " + std::to_string(near.index.size()) + " of " +
                       std::to_string(model.lines.lines.lines.size()));
  ASBUILT_ASSIGN_OR_RETURN(PairRegistration r, RegisterSides(scan, near.side, prior, o, out));
  out.target_lines = model.lines.lines.lines.size();
  for (LineMatch& m : out.matches)
    m.target = near.index[m.target];
  for (LineCandidate& c : out.line_candidates)
    for (LineMatch& m : c.matches)
      m.target = near.index[m.target];
  return r;
}

// Whether `auto` goes on by ICP from the current pose where the lines fix none: no hypothesis
// agrees (kNotFound) or the scan's lines are all parallel (kBadInput) — a view whose every line
// with a counterpart in the model runs one way (a rack station seeing the bents' feet, its lines
// along the rack all on the top pipes' undersides) — with a pose to start from, no match file,
// and refinement asked. The model check then judges ICP's result as any other.
bool LinesFixNoPose(const Status& status, bool has_pose, const PairRegisterOptions& o) {
  return o.method == PairMethod::kAuto && has_pose && o.refine && o.matches_file.empty() &&
         (status.code() == StatusCode::kNotFound || status.code() == StatusCode::kBadInput);
}
}  // namespace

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
    Result<PairRegistration> lines = LinesToModel(*s, model, prior, options, out);
    if (!lines.ok() && LinesFixNoPose(lines.status(), prior.has_value(), options)) {
      out.stages.push_back("lines not used: " + lines.status().message() +
                           "; icp from the current pose");
      PairRegistration from_pose;
      from_pose.target_from_source = *prior;
      from_pose.method = "pose";
      r = RefineToModel(store, source, model, from_pose, false, options, out);
    } else if (!lines.ok()) {
      return lines.status();
    } else {
      r = options.refine ? RefineToModel(store, source, model, *lines, true, options, out) : lines;
    }
  }
  if (!r.ok()) return r.status();
  out.registration = std::move(*r);
  out.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return out;
}

}  // namespace asbuilt
