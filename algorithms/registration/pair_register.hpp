// PairRegister: one scan registered to another scan of the archive, or to a model, by the method
// the user names — the orchestration behind `asbuilt register` (and, later, the query API), so
// that the CLI only parses and prints.
//
// Owns: the chains of stages over the pieces of algorithms/registration/ and when a result is too
// doubtful to write.
//   lines    planes of both scans (gauss_map_planes.hpp) → the lines where they meet
//            (plane_lines.hpp) → matches found automatically (line_matching.hpp) or read from a
//            match file → Kamgar-Parsi line registration (line_registration.hpp, seed 001
//            §4.3.2) → refined by point-to-plane ICP from that pose (icp.hpp; seed 001 §5.1 refines
//            its feature registration by ICP). Where the matching offers several distinct poses
//            (a periodic scene), ICP runs from each and the points choose (candidate_check.hpp);
//            two as good leave the result ambiguous. The current poses bound the matching's
//            rotation and translation (a prior), unless both scans stand at the identity.
//   icp      point-to-plane ICP from the pose the archive's poses imply (or the caller's).
//   targets  the spheres `DetectPrimitives` finds in each scan (radius within a window) matched
//            and solved by Horn (target_registration.hpp); the archive's poses as the prior that
//            tells a symmetric layout's poses apart.
//   auto     lines when both sides have at least `min_lines` lines and the matching finds a pose;
//            else (too few lines, a corridor, no agreeing hypothesis) the global alignment without
//            pose (global_alignment.hpp: FPFH + RANSAC + ICP); then refined by ICP.
// To a model (a mesh or STEP file, its frame the world's): model_register.hpp.
// Flagged: a result whose warnings say low or no overlap, a degenerate geometry, an ambiguous
// match, a wrong match or no convergence (FlagsOf) is flagged; the CLI writes it only when told.
// Thread-safety: functions are independent per call; a ScanFeatureCache is one caller's.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "algorithms/detect.hpp"
#include "algorithms/registration/candidate_check.hpp"
#include "algorithms/registration/gauss_map_planes.hpp"
#include "algorithms/registration/global_alignment.hpp"
#include "algorithms/registration/icp.hpp"
#include "algorithms/registration/line_matching.hpp"
#include "algorithms/registration/model_view.hpp"
#include "algorithms/registration/plane_lines.hpp"
#include "algorithms/registration/registration_types.hpp"
#include "algorithms/registration/sphere_targets.hpp"
#include "algorithms/registration/target_registration.hpp"
#include "engine/run/progress.hpp"
#include "storage/archive_meta.hpp"
#include "storage/status.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

enum class PairMethod : std::uint8_t { kLines, kIcp, kTargets, kAuto };

// "lines", "icp", "targets", "auto"; kInvalidArgument naming the others.
Result<PairMethod> ParsePairMethod(std::string_view name);
const char* PairMethodName(PairMethod method);

struct PairRegisterOptions {
  PairMethod method = PairMethod::kAuto;
  std::string matches_file;  // lines: matches read from this file instead of found
  GaussMapOptions planes;
  PlaneLineOptions lines;
  LineMatchingOptions matching;
  std::size_t min_lines = 6;  // auto: lines need this many on each side
  // Lines: the current poses (the initial pose) as the matching's prior (its prior_degrees),
  // unless both scans stand at the identity: a symmetric scene's half turn is then told apart.
  bool use_prior = true;
  // Lines: metres the matching's translation may lie from the current poses' (with the prior);
  // 0: a tenth of the larger scan's extent (its scanner-frame box diagonal), at least 1 m — the
  // scale of a site whose poses are known to metres; infinity: no bound.
  double prior_translation = 0;
  // Levelled scanners: poses that tilt the source scanner's z axis from the target's (or from
  // the model's vertical) by more than this are no match — the line matching's and the targets'
  // hypotheses, and the lines' fit (the matching's pose kept) — and a global alignment beyond
  // it is flagged. 180: no limit (handheld scanners); `register --max-tilt`, 10° there.
  double max_tilt_degrees = 180;
  // Lines with ICP refinement: the check of the matching's candidate poses (its `icp` is the
  // refinement's, set here).
  CandidateCheckOptions check;
  bool refine = true;  // lines, targets and auto: ICP from the pose found
  // Lines with refinement and no pose known (no prior): the line matching returns this many
  // distinct poses, screened by visibility at their line poses, and ICP runs from the
  // `icp_candidates` with the most evidence (CandidateCheckOptions::by_evidence then ranks
  // them). With a prior the matching's own max_candidates (6) all go to ICP. 100: the truth of
  // the simulated hall's pair 6 ← 7 ranks 57th by line support (slides of bay shifts crowd it).
  std::size_t unposed_candidates = 100;
  std::size_t icp_candidates = 6;
  // ICP from the archive's poses (method icp); the refinement after lines or targets starts at
  // `refine_distance` instead of icp.icp.max_distance_start (those poses are good to centimetres).
  ScanIcpOptions icp;
  double refine_distance = 0.2;
  // --to-model: what the scan saw where the model lies under the pose found (model_view.hpp):
  // low overlap under `model_low_overlap` of those samples on the model's surface, conflicts over
  // check.max_conflicts of them behind it; ICP from another candidate pose as free of conflicts
  // with `model_ambiguity_ratio` of the chosen one's share on the model is a rival (ambiguous).
  // Not check.ambiguity_ratio: against a model the share is the fit's, not the scans' densities'.
  ModelViewOptions model_view;
  double model_low_overlap = 0.5;
  double model_ambiguity_ratio = 0.9;
  GlobalAlignmentOptions global;
  DetectOptions detect;                                      // targets: sphere detection
  double min_sphere_radius = 0.03, max_sphere_radius = 0.5;  // metres: spheres taken as targets
  TargetRegistrationOptions targets;  // its prior is set from the initial pose
  // Targets of a catalogue radius (sphere_targets.radius > 0, `--target-radius`): found by
  // FindSphereTargets instead of detection; without, detection's spheres are refitted with these
  // options at their own radius.
  SphereTargetOptions sphere_targets;
  std::uint64_t memory_bytes = std::uint64_t{1} << 30;  // planes' and detection's maps, ICP
  ProgressMode progress = ProgressMode::kNone;          // the long stages, on stderr
  const std::atomic<bool>* cancel = nullptr;
};

// One side's planes and lines (a scan's, scanner frame; or a model's, its frame).
struct SideLines {
  GaussMapPlanes planes;
  PlaneLines lines;
};

// Planes and lines by scan id, so that a site finds each scan's once.
using ScanFeatureCache = std::map<std::uint32_t, SideLines>;

struct PairOutcome {
  PairRegistration registration;          // target ← source, its warnings those of every stage
  PairMethod method = PairMethod::kAuto;  // the method asked for
  std::vector<std::string> stages;        // what ran, in words, in order
  std::size_t source_lines = 0, target_lines = 0;
  std::vector<LineMatch> matches;              // the line matches used (lines)
  std::vector<LineCandidate> line_candidates;  // the matching's distinct poses (lines)
  std::size_t source_spheres = 0, target_spheres = 0;
  std::vector<TargetMatch> target_matches;  // the spheres matched (targets)
  // ICP's samples: points of each scan its `mixed` layer flags, left out (scan_cloud.hpp).
  std::uint64_t source_mixed_left_out = 0, target_mixed_left_out = 0;
  double seconds = 0;
};

// The warnings that make `r` doubtful (and "not converged" when it did not): empty when it may be
// written without --accept-flagged.
std::vector<std::string> FlagsOf(const PairRegistration& r);

// Registers `source` to `target` (target ← source) by options.method. `initial` is the start ICP
// takes and the targets' prior; nullopt: the archive's poses (PoseInitialGuess). kNotFound for a
// scan without a `normals` layer (planes and ICP need it); the stages' errors otherwise (a lines
// method without enough lines, a corridor, a match file that does not fit, too few spheres).
Result<PairOutcome> RegisterScanPair(const TileStore& store, const ScanInfo& source,
                                     const ScanInfo& target,
                                     const std::optional<RigidTransform>& initial,
                                     const PairRegisterOptions& options,
                                     ScanFeatureCache* cache = nullptr);

}  // namespace asbuilt
