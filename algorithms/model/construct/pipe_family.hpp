// Which family, ASME or JIS, a run's pipe is where its outside diameter cannot tell: NPS 4 and
// 100A are both 114.3 mm, NPS 3 and 80A 88.9 and 89.1 mm, NPS 2 and 50A 60.3 and 60.5 mm — under
// a fit's noise (the rack's NPS 3 and 80A lines fitted 88.6–89.1 mm each). Their flanges differ by
// millimetres (NPS 3 class 150 190.5 mm, 80A 10K 185 mm; NPS 4 228.6, 100A 210): a flange found
// on the run decides its family, and through it every piece of the run and what joins it.
//
// Owns: the other family's size of one DN within the fits' noise (the twin), the vote of a run's
// flanges, and the record of a size left ambiguous (no flange on the run to decide it).
// Thread-safety: pure functions.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "algorithms/standards.hpp"

namespace asbuilt {

// The other family's pipe of `size`'s DN whose outside diameter is within `noise` of size's
// (metres), else nullopt: then the diameter alone decides the family.
std::optional<PipeSize> AmbiguousTwin(const StandardsCatalogue& catalogue, const PipeSize& size,
                                      double noise = 0.001);

bool IsJis(const PipeSize& size);
bool IsJis(const FlangeSize& flange);

// The family the flanges found on a run vote for (`jis` and `asme`: how many of each), as
// `size` or its twin; nullopt on a tie (none found, or as many each way).
std::optional<PipeSize> SizeByFlanges(const StandardsCatalogue& catalogue, const PipeSize& size,
                                      int jis, int asme);

// A pipe whose family no flange decided although its diameter fits both (`--json`:
// "ambiguous").
struct AmbiguousSize {
  std::uint64_t feature = 0;  // the pipe's id in the model
  std::string size, other;    // the size given ("NPS 3") and the other family's ("80A")
};

}  // namespace asbuilt
