// ModelRegister: one scan registered to a model given as a file (a mesh or STEP, its frame the
// world's), as seed 001 registers M to M^S — the `asbuilt register --to-model` chain.
//
// Owns: the model as a registration target (its planes, lines and triangles), and the chain: the
// scan's lines against the model's (pair_stages.hpp's RegisterSides), then ICP against points
// sampled on the model's triangles (model_sampling.hpp), their normals turned to the scanner,
// from the lines' fit and from each of the matching's distinct poses; the rays choose
// (model_view.hpp): fits with half their samples on the model first, then the fewest behind it,
// then the most on it; a distinct pose as good is a rival ("ambiguous"). Method icp: ICP from the
// scan's current pose, judged the same way.
// Thread-safety: functions are independent per call.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "algorithms/registration/pair_register.hpp"

namespace asbuilt {

// A model to register a scan to: its planes and lines, and the triangles the ICP refinement
// samples (none: no refinement, said in the stages).
struct ModelTarget {
  SideLines lines;
  std::vector<Vec3> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::string name;
};

// Lines of the model's planes; kInvalidArgument for a triangle naming a vertex it lacks.
Result<ModelTarget> ModelTargetOf(std::string name, GaussMapPlanes planes,
                                  std::vector<Vec3> vertices,
                                  std::vector<std::array<std::uint32_t, 3>> triangles,
                                  const PlaneLineOptions& lines);

// Registers `source` to the model (model ← scan) by its lines (auto and lines; a match file
// names model lines as targets), refined by ICP against the model's surface; icp: from the
// scan's current pose (the model's frame taken as the world's). targets: kInvalidArgument.
Result<PairOutcome> RegisterScanToModel(const TileStore& store, const ScanInfo& source,
                                        const ModelTarget& model,
                                        const PairRegisterOptions& options);

}  // namespace asbuilt
