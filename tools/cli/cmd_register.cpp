// `asbuilt register ARCHIVE --scan A --to B | --to-model FILE | --site [--scans ID,...]
// [--fixed ID,...] [--method lines|icp|targets|auto] [--matches FILE] [--dry-run] [--json]
// [--accept-flagged] [--cluster local:N|mpi]`: where scans stand, written as one version of the
// pose history (storage/pose_history.hpp; `asbuilt pose undo` takes it back). The stages are
// algorithms/registration/pair_register.hpp's and site_register.hpp's; this file parses, reads
// the model file, prints and writes. A flagged result (low overlap, degenerate, ambiguous, not
// converged; a site scan left unjoined) is not written unless --accept-flagged: it is printed
// with its flags and the command exits 2. Writes take the archive lock after the registration
// (which reads a read-only snapshot), as `asbuilt pose set` does.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "algorithms/model/solids/model_export.hpp"
#include "algorithms/registration/model_planes.hpp"
#include "algorithms/registration/model_register.hpp"
#include "algorithms/registration/site_register.hpp"
#include "algorithms/registration/site_report.hpp"
#include "algorithms/update/mesh_input.hpp"
#include "engine/formats/mesh_file_reader.hpp"
#include "engine/run/archive_lock.hpp"
#include "storage/pose_history.hpp"
#include "tools/cli/cluster_command.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/federated_scan.hpp"
#include "tools/cli/interrupt.hpp"
#include "tools/cluster/cluster_site.hpp"

namespace asbuilt::cli {
namespace {

struct RegisterCliOptions {
  std::string archive, scan, to, to_model, method = "auto", matches, scans, fixed,
                                           pairs = "overlapping", cluster;
  bool site = false, dry_run = false, json = false, accept_flagged = false, no_refine = false,
       no_prior = false;
  std::size_t min_lines = 6;
  double prior_translation = 0;
  double target_radius = 0;     // metres: the sphere targets' catalogue radius; 0: detection's
  std::string max_tilt = "10";  // degrees, or "off"
};

// --max-tilt: degrees in [0, 180] or "off" (180: no limit).
Result<double> ParseMaxTilt(const std::string& text) {
  if (text == "off") return 180.0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !(v >= 0 && v <= 180))
    return Status::InvalidArgument("--max-tilt '" + text +
                                   "': expected degrees from 0 to 180, or off");
  return v;
}

nlohmann::json TransformJson(const RigidTransform& t) {
  return {{"quaternion", ToQuaternion(t)}, {"translation", t.translation}, {"matrix", ToPose(t)}};
}

nlohmann::json RegistrationJson(const PairRegistration& r) {
  return {{"target_from_source", TransformJson(r.target_from_source)},
          {"method", r.method},
          {"iterations", r.iterations},
          {"converged", r.converged},
          {"residual_rms_m", r.residual_rms},
          {"residuals_m", r.residuals},
          {"correspondences", r.correspondences},
          {"overlap", r.overlap},
          {"warnings", r.warnings}};
}

nlohmann::json OutcomeJson(const PairOutcome& o) {
  nlohmann::json matches = nlohmann::json::array();
  for (const LineMatch& m : o.matches)
    matches.push_back({{"source", m.source}, {"target", m.target}});
  nlohmann::json j{{"method_asked", PairMethodName(o.method)},
                   {"registration", RegistrationJson(o.registration)},
                   {"stages", o.stages},
                   {"source_lines", o.source_lines},
                   {"target_lines", o.target_lines},
                   {"matched_lines", std::move(matches)},
                   {"flags", FlagsOf(o.registration)},
                   {"mixed_left_out",
                    {{"source", o.source_mixed_left_out}, {"target", o.target_mixed_left_out}}},
                   {"seconds", o.seconds}};
  nlohmann::json candidates = nlohmann::json::array();
  for (const LineCandidate& c : o.line_candidates)
    candidates.push_back({{"support", c.support},
                          {"votes", c.votes},
                          {"matched_lines", c.matches.size()},
                          {"target_from_source", TransformJson(c.target_from_source)}});
  if (!candidates.empty()) j["line_candidates"] = std::move(candidates);
  if (o.method == PairMethod::kTargets) {
    j["source_spheres"] = o.source_spheres;
    j["target_spheres"] = o.target_spheres;
    j["matched_spheres"] = o.target_matches.size();
  }
  return j;
}

Result<std::vector<std::uint32_t>> ParseIds(const std::string& text, const char* option,
                                            const std::vector<ScanInfo>& scans) {
  std::vector<std::uint32_t> ids;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, ',')) {
    auto scan = FindScan(scans, part);
    if (!scan.ok())
      return Status(scan.status().code(), std::string(option) + ": " + scan.status().message());
    ids.push_back(scan->id);
  }
  return ids;
}

PairRegisterOptions PairOptionsOf(const RegisterCliOptions& o, PairMethod method,
                                  const CommonOptions& common, const InterruptFlag& interrupt) {
  PairRegisterOptions p;
  p.method = method;
  p.matches_file = o.matches;
  p.min_lines = o.min_lines;
  p.refine = !o.no_refine;
  p.use_prior = !o.no_prior;
  p.prior_translation = o.prior_translation;
  const Result<double> tilt = ParseMaxTilt(o.max_tilt);  // refused in RunRegister when bad
  p.max_tilt_degrees = tilt.ok() ? *tilt : 180;
  p.sphere_targets.radius = o.target_radius;
  p.memory_bytes = common.memory_bytes;
  p.icp.memory_bytes = common.memory_bytes;
  p.progress = common.quiet ? ProgressMode::kNone : common.progress;
  p.cancel = interrupt.flag();
  return p;
}

// Writes `edit` under the archive lock; nullopt (nothing written) for a dry run or a flagged
// result without --accept-flagged.
Result<std::uint64_t> Write(const RegisterCliOptions& o, const PoseEdit& edit) {
  ASBUILT_ASSIGN_OR_RETURN(auto store, OpenArchive(o.archive, {}));
  ASBUILT_ASSIGN_OR_RETURN(const ArchiveLock lock, ArchiveLock::Acquire(o.archive, "register"));
  ASBUILT_ASSIGN_OR_RETURN(const PoseVersion v, ApplyPoseEdit(*store, edit));
  return v.id;
}

// Prints, writes unless told not to or flagged, and says why it did not.
Status Finish(const RegisterCliOptions& o, const CommonOptions& common, nlohmann::json document,
              const std::vector<std::string>& flags, const PoseEdit& edit) {
  const bool flagged = !flags.empty();
  const bool write = !o.dry_run && (!flagged || o.accept_flagged) && !edit.poses.empty();
  document["flags"] = flags;
  document["written"] = false;
  if (write) {
    ASBUILT_ASSIGN_OR_RETURN(const std::uint64_t version, Write(o, edit));
    document["written"] = true;
    document["pose_version"] = version;
  }
  if (o.json) {
    std::printf("%s\n", document.dump(2).c_str());
  } else if (!common.quiet) {
    for (const std::string& s : document.value("stages", std::vector<std::string>{}))
      std::printf("  %s\n", s.c_str());
    for (const std::string& f : flags)
      std::printf("  FLAGGED: %s\n", f.c_str());
    if (write)
      std::printf("pose version %llu: %s\n",
                  static_cast<unsigned long long>(document["pose_version"].get<std::uint64_t>()),
                  edit.description.c_str());
    else
      std::printf("not written (%s)\n", o.dry_run ? "--dry-run"
                                        : flagged ? "flagged; --accept-flagged writes it"
                                                  : "no pose changed");
  }
  if (flagged && !o.accept_flagged)
    return Status::BadInput(o.archive + ": the registration is flagged and was not written: " +
                            flags.front() + (flags.size() > 1 ? " (and more)" : ""));
  return Status::Ok();
}

std::string PoseLine(const RigidTransform& t) {
  const auto q = ToQuaternion(t);
  char text[160];
  std::snprintf(text, sizeof text, "q %.9f,%.9f,%.9f,%.9f  t %.4f,%.4f,%.4f", q[0], q[1], q[2],
                q[3], t.translation[0], t.translation[1], t.translation[2]);
  return text;
}

Status RunPair(const RegisterCliOptions& o, const CommonOptions& common, const TileStore& store,
               const std::vector<ScanInfo>& scans, const PairRegisterOptions& pair) {
  ASBUILT_ASSIGN_OR_RETURN(const ScanInfo source, FindScan(scans, o.scan));
  ASBUILT_ASSIGN_OR_RETURN(const ScanInfo target, FindScan(scans, o.to));
  ASBUILT_ASSIGN_OR_RETURN(const RigidTransform world_from_target, FromPose(target.pose));
  ASBUILT_ASSIGN_OR_RETURN(const PairOutcome outcome,
                           RegisterScanPair(store, source, target, std::nullopt, pair));
  const RigidTransform world_from_source =
      Compose(world_from_target, outcome.registration.target_from_source);
  nlohmann::json document = OutcomeJson(outcome);
  document["mode"] = "pair";
  document["source"] = {{"id", source.id}, {"name", source.name}};
  document["target"] = {{"id", target.id}, {"name", target.name}};
  document["pose"] = TransformJson(world_from_source);
  if (!o.json && !common.quiet)
    std::printf("scan %u -> scan %u by %s: %s\n  residual %.2f mm, overlap %.2f, %d iterations\n",
                source.id, target.id, outcome.registration.method.c_str(),
                PoseLine(world_from_source).c_str(), 1e3 * outcome.registration.residual_rms,
                outcome.registration.overlap, outcome.registration.iterations);
  const PoseEdit edit{"register scan " + std::to_string(source.id) + " to scan " +
                          std::to_string(target.id) + " (" + outcome.registration.method + ")",
                      {{source.id, ToPose(world_from_source)}}};
  return Finish(o, common, std::move(document), FlagsOf(outcome.registration), edit);
}

// The model file as planes, lines and triangles: a STEP model's planar faces and tessellation,
// or a mesh file's planes (its faces' and the clustering's, as `asbuilt planes --mesh`).
Result<ModelTarget> ReadModel(const std::string& path, const PlaneLineOptions& lines) {
  const auto dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  for (char& c : ext)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  // One loader of model files (algorithms/update/mesh_input.hpp): a mesh file, or a STEP
  // model tessellated at 1 mm.
  ASBUILT_ASSIGN_OR_RETURN(SolidMesh model, ReadSolidMesh(path, 1e-3));
  GaussMapPlanes planes;
  if (ext == "step" || ext == "stp") {
    ASBUILT_ASSIGN_OR_RETURN(planes, FindStepPlanes(path));
  } else {
    // Faces and clustering both: a CAD mesh draws its walls with a few large triangles, which
    // the clustering over vertices cannot see, and its curved parts with many.
    ASBUILT_ASSIGN_OR_RETURN(
        planes, FindMeshModelPlanes(model.mesh.vertices, model.mesh.triangles, GaussMapOptions{}));
  }
  return ModelTargetOf(path, std::move(planes), std::move(model.mesh.vertices),
                       std::move(model.mesh.triangles), lines);
}

Status RunModel(const RegisterCliOptions& o, const CommonOptions& common, const TileStore& store,
                const std::vector<ScanInfo>& scans, const PairRegisterOptions& pair) {
  ASBUILT_ASSIGN_OR_RETURN(const ScanInfo source, FindScan(scans, o.scan));
  ASBUILT_ASSIGN_OR_RETURN(const ModelTarget model, ReadModel(o.to_model, pair.lines));
  ASBUILT_ASSIGN_OR_RETURN(const PairOutcome outcome,
                           RegisterScanToModel(store, source, model, pair));
  const RigidTransform& world_from_source = outcome.registration.target_from_source;
  nlohmann::json document = OutcomeJson(outcome);
  document["mode"] = "model";
  document["source"] = {{"id", source.id}, {"name", source.name}};
  document["model"] = {{"file", o.to_model},
                       {"planes", model.lines.planes.planes.size()},
                       {"lines", model.lines.lines.lines.size()},
                       {"triangles", model.triangles.size()}};
  document["pose"] = TransformJson(world_from_source);
  if (!o.json && !common.quiet)
    std::printf("scan %u -> %s by %s: %s\n  residual %.2f mm, overlap %.2f\n", source.id,
                o.to_model.c_str(), outcome.registration.method.c_str(),
                PoseLine(world_from_source).c_str(), 1e3 * outcome.registration.residual_rms,
                outcome.registration.overlap);
  const PoseEdit edit{"register scan " + std::to_string(source.id) + " to model " + o.to_model +
                          " (" + outcome.registration.method + ")",
                      {{source.id, ToPose(world_from_source)}}};
  return Finish(o, common, std::move(document), FlagsOf(outcome.registration), edit);
}

// The site pipeline's report (site_report.hpp), each pair with what its registration did, and
// the loops before and after the adjustment.
nlohmann::json SiteJson(const SiteRegisterResult& r) {
  nlohmann::json j = SiteReportJson(r.site);
  for (std::size_t k = 0; k < r.site.pairs.size(); ++k) {
    const SitePairReport& p = r.site.pairs[k];
    if (const auto it = r.outcomes.find({p.target, p.source}); it != r.outcomes.end())
      j["pairs"][k]["outcome"] = OutcomeJson(it->second);
  }
  j["mode"] = "site";
  j["worst_loop_pairwise"] = {{"rotation_deg", r.worst_loop_deg_pairwise},
                              {"translation_mm", r.worst_loop_mm_pairwise}};
  j["worst_loop_adjusted"] = {{"rotation_deg", r.worst_loop_deg_adjusted},
                              {"translation_mm", r.worst_loop_mm_adjusted}};
  j["notes"] = r.notes;
  j["pair_seconds"] = r.pair_seconds;
  j["graph_seconds"] = r.graph_seconds;
  return j;
}

Result<SiteRegisterOptions> SiteOptionsOf(const RegisterCliOptions& o,
                                          const std::vector<ScanInfo>& scans,
                                          const PairRegisterOptions& pair) {
  SiteRegisterOptions site;
  site.pair = pair;
  if (o.pairs == "all")
    site.site.pairs = SitePairs::kAll;
  else if (o.pairs != "overlapping")
    return Status::InvalidArgument("--pairs '" + o.pairs + "': expected overlapping or all");
  if (!o.scans.empty()) {
    ASBUILT_ASSIGN_OR_RETURN(site.scans, ParseIds(o.scans, "--scans", scans));
  }
  if (!o.fixed.empty()) {
    ASBUILT_ASSIGN_OR_RETURN(site.fixed, ParseIds(o.fixed, "--fixed", scans));
  }
  site.accept_flagged_pairs = o.accept_flagged;
  return site;
}

Status ReportSite(const RegisterCliOptions& o, const CommonOptions& common,
                  const SiteRegisterResult& r) {
  if (!o.json && !common.quiet) {
    for (const SitePairReport& p : r.site.pairs)
      std::printf("  %u <- %u: %s%s%s\n", p.target, p.source, p.linked ? "linked" : "no link",
                  p.reason.empty() ? "" : ": ", p.reason.c_str());
    std::printf(
        "%zu pairs, %zu links, %zu cycles; worst loop %.4f deg %.2f mm pairwise, "
        "%.4f deg %.2f mm after the pose graph\n",
        r.site.pairs.size(), r.site.graph.links.size(), r.site.graph.cycles.size(),
        r.worst_loop_deg_pairwise, r.worst_loop_mm_pairwise, r.worst_loop_deg_adjusted,
        r.worst_loop_mm_adjusted);
    for (const std::string& n : r.notes)
      std::printf("  note: %s\n", n.c_str());
  }
  return Finish(o, common, SiteJson(r), r.flags, r.site.edit);
}

Status RunSite(const RegisterCliOptions& o, const CommonOptions& common, const TileStore& store,
               const std::vector<ScanInfo>& scans, const PairRegisterOptions& pair) {
  ASBUILT_ASSIGN_OR_RETURN(const SiteRegisterOptions site, SiteOptionsOf(o, scans, pair));
  ASBUILT_ASSIGN_OR_RETURN(const SiteRegisterResult r, RegisterArchiveSite(store, scans, site));
  return ReportSite(o, common, r);
}

// --cluster mpi: this rank's pairs; rank 0 adjusts the site, prints and writes as RunSite.
Status RunClusterSite(const RegisterCliOptions& o, const CommonOptions& common,
                      const TileStore& store, const std::vector<ScanInfo>& scans,
                      const PairRegisterOptions& pair) {
  ASBUILT_ASSIGN_OR_RETURN(const SiteRegisterOptions site, SiteOptionsOf(o, scans, pair));
  const cluster::MpiSession session;
  ASBUILT_ASSIGN_OR_RETURN(const auto report, cluster::RunMpiSite(session, store, scans, site));
  if (!report) return Status::Ok();
  if (!o.json && !common.quiet)
    std::printf("%zu pair(s) registered on %d worker(s); MPI moved %llu bytes\n", report->pairs,
                session.size(), static_cast<unsigned long long>(report->mpi_bytes));
  return ReportSite(o, common, report->result);
}

Status RunRegister(const RegisterCliOptions& o, Invocation& invocation) {
  const CommonOptions& common = invocation.common;
  const int modes = !o.to.empty() + !o.to_model.empty() + o.site;
  if (modes != 1)
    return Status::InvalidArgument(
        "register needs one of --scan A --to B, --scan A --to-model FILE, or --site");
  if (!o.site && o.scan.empty())
    return Status::InvalidArgument("--to and --to-model need --scan A (the scan that moves)");
  if (o.site && !o.scan.empty())
    return Status::InvalidArgument("--site takes --scans ID,... rather than --scan");
  if ((!o.scans.empty() || !o.fixed.empty()) && !o.site)
    return Status::InvalidArgument("--scans and --fixed go with --site");
  ASBUILT_ASSIGN_OR_RETURN(const PairMethod method, ParsePairMethod(o.method));
  ASBUILT_RETURN_IF_ERROR(ParseMaxTilt(o.max_tilt).status());
  if (!o.matches.empty() && method != PairMethod::kLines && method != PairMethod::kAuto)
    return Status::InvalidArgument("--matches goes with --method lines or auto");
  if (!o.matches.empty() && o.site)
    return Status::InvalidArgument("--matches names the lines of one pair, not of a site");
  ASBUILT_RETURN_IF_ERROR(RequireMergedArchive(o.archive, "register"));
  std::optional<cluster::ClusterSpec> spec;
  if (!o.cluster.empty()) {
    if (!o.site) return Status::InvalidArgument("--cluster goes with --site");
    ASBUILT_ASSIGN_OR_RETURN(spec, cluster::ParseClusterSpec(o.cluster));
    if (spec->kind == cluster::ClusterSpec::Kind::kLocal)
      return LaunchLocalCluster(spec->workers, invocation);
  }
  StoreOptions read;
  read.read_only = true;
  ASBUILT_ASSIGN_OR_RETURN(auto store, OpenArchive(o.archive, read));
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<ScanInfo> scans, ReadScans(*store));
  const InterruptFlag interrupt(/*also_terminate=*/spec.has_value());
  const PairRegisterOptions pair = PairOptionsOf(o, method, common, interrupt);
  if (spec) return RunClusterSite(o, common, *store, scans, pair);
  if (o.site) return RunSite(o, common, *store, scans, pair);
  if (!o.to_model.empty()) return RunModel(o, common, *store, scans, pair);
  return RunPair(o, common, *store, scans, pair);
}

}  // namespace

void AddRegisterCommand(CLI::App& app, Invocation& invocation) {
  auto o = std::make_shared<RegisterCliOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "register",
      "Register a scan to another (--scan A --to B), to a model (--to-model FILE) or a whole site "
      "(--site) by lines, ICP, sphere targets or auto; the poses written as one pose version",
      [o, &invocation]() -> Status { return RunRegister(*o, invocation); });
  command->add_option("archive", o->archive, "Archive directory")->required();
  command->add_option("--scan", o->scan, "The scan that moves (id or name)");
  command->add_option("--to", o->to, "The scan it is registered to (it keeps its pose)");
  command->add_option("--to-model", o->to_model,
                      "A model instead, in the world frame: OBJ/OFF/PLY/STL mesh or STEP");
  command->add_flag("--site", o->site, "Register the scans of the site together (pose graph)");
  command->add_option("--scans", o->scans, "--site: the scans, ID,... (default all)");
  command->add_option("--fixed", o->fixed, "--site: the scans held, ID,... (default the first)");
  command->add_option(
      "--pairs", o->pairs,
      "--site: overlapping (world boxes at the current poses) or all (overlapping)");
  command->add_option("--method", o->method,
                      "lines (planes, lines, matching), icp (from the current poses), targets "
                      "(detected spheres) or auto (lines, else global alignment; then ICP) (auto)");
  command->add_option("--matches", o->matches,
                      "Line matches [{\"source\": i, \"target\": j}, ...] instead of matching "
                      "automatically (indices of `asbuilt lines`)");
  command->add_option("--min-lines", o->min_lines, "auto: lines a side needs for lines (6)");
  command->add_flag("--no-refine", o->no_refine, "No ICP refinement after lines or targets");
  command->add_flag("--no-prior", o->no_prior,
                    "Lines: match without the current poses as prior (they are wrong, not rough)");
  command
      ->add_option("--prior-translation", o->prior_translation,
                   "Lines: metres the pose found may lie from the current poses' (default a "
                   "tenth of the larger scan's extent, at least 1)")
      ->check(CLI::NonNegativeNumber);
  command
      ->add_option("--target-radius", o->target_radius,
                   "Targets: the spheres' catalogue radius in metres; each scan's targets are "
                   "found and their centres fitted at it (default: the radius detection names)")
      ->check(CLI::PositiveNumber);
  command->add_option("--max-tilt", o->max_tilt,
                      "Degrees a pose may tilt one scanner's vertical from the other's (a "
                      "levelled terrestrial scanner: 10); off for handheld or tilted scanners");
  command->add_option("--cluster", o->cluster,
                      "--site across workers (tools/cluster/README.md): local:N starts N MPI "
                      "workers on this machine, mpi is one rank of a job mpirun started; the "
                      "pairs are registered by the workers, the site adjusted once by rank 0");
  command->add_flag("--dry-run", o->dry_run, "Register and print; write nothing");
  command->add_flag("--accept-flagged", o->accept_flagged,
                    "Write a flagged result (low overlap, degenerate, ambiguous) all the same");
  command->add_flag("--json", o->json, "Print the poses, residuals, matches and flags as JSON");
}

}  // namespace asbuilt::cli
