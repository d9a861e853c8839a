// Mixed pixels flagged, as a visitor: the veil a phase-based scanner strings along the beam at a
// silhouette, where the footprint straddles a near and a far surface and the range reported lies
// between them (seed 000 §4.1: "a laser beam is reflected from multiple surfaces").
//
// Owns: the tests on lattice lines (IsMixedAlongLine, IsMixedPixel) and the `mixed` visitor. A
// cell's lattice point is mixed when, along a row or a column of the scan lattice, its range lies
// between a foreground and a background neighbour, off both by more than `min_gap` and by more than
// `ratio` times the step each of those surfaces takes from one cell to the next beside it (their
// own slope and noise): the line through the three points then runs almost along the beam, which no
// surface the neighbours belong to does. A veil two cells wide (both cells at the edge mixed, as
// the simulator and real scanners make them) is tested with the two together. A real step seen
// on both sides has no point between: its edge points lie on their surfaces (one step small) and
// are not flagged. A grazing surface (a floor far away) steps alike from cell to cell and is not
// flagged either, nor a face seen edge on one or two cells wide (an H column's flange from a
// station in the plane of its web, which sizes the section): it goes on smoothly along the edge,
// both its neighbours across the line within a quarter of the jump, where a veil's ranges vary
// with the share of the footprint each surface takes. What cannot be told apart: a real surface one
// cell wide between the two (a ledge) that does not go on along the edge; a veil that does (a
// straight edge along the lattice whose footprint shares stay alike: kept); a mixed pixel within
// `min_gap` of either surface. Output layer `mixed`: channel "flags" (uint8, kFlagMixedPixel set on
// the flagged points, one value per point as every layer; a cell's stacked points behind its
// lattice point are 0). Nothing is deleted: readers that honour the flag (the point query with
// flags, the steel search) leave flagged points out and count them. Thread-safety: the visitor is
// immutable; IsMixedAlongLine is a pure function.
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <string>

#include "engine/tiles/well_known_layers.hpp"
#include "engine/visit/visitor.hpp"
#include "engine/visit/visitor_registry.hpp"

namespace asbuilt {

struct MixedPixelOptions {
  double min_gap = 0.02;  // metres off both surfaces at least
  double ratio = 3;       // times each surface's step from cell to cell beside the veil
};

// Ranges along one lattice line about the point tested: line[3] is the point's, line[3 ± k] the
// k-th neighbour's either way (nullopt: no return, or off the grid).
using LatticeLine = std::array<std::optional<double>, 7>;

// Whether line[3] is a mixed pixel along this line (alone, or with one neighbour beside it).
bool IsMixedAlongLine(const LatticeLine& line, const MixedPixelOptions& options);
// The step from the point at (dc, dr) of the lattice (from the one tested) to its neighbours
// across the veil's line (along the column when dr is 0, else along the row): the larger, 0 when
// none.
using SurfaceStep = std::function<double(int dc, int dr)>;

// Whether the point at the middle of its lattice row and column is a mixed pixel: along either,
// unless it goes on as a surface along the other — both neighbours there within a quarter of the
// veil's jump, or within `ratio` times the near surface's own step along the edge (`step`; none:
// 0) — a face seen edge on.
bool IsMixedPixel(const LatticeLine& row, const LatticeLine& column,
                  const MixedPixelOptions& options, const SurfaceStep& step = {});

class MixedPixelVisitor final : public Visitor {
 public:
  explicit MixedPixelVisitor(MixedPixelOptions options) : options_(options) {}
  std::string name() const override { return "mixed"; }
  std::string parameters() const override;
  std::string output() const override { return std::string(layers::kMixed); }
  int halo() const override { return 1; }
  Status Visit(TileContext& context) const override;

 private:
  MixedPixelOptions options_;
};

// The registry entry of `mixed`: parameters min_gap (metres, default 0.02) and ratio (default 3);
// its report line says how many points it flagged.
const VisitorEntry& MixedPixelVisitorEntry();

}  // namespace asbuilt
