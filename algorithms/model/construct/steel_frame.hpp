// The frame a steel member stands in, from the other members found with it (steel_search.hpp):
// its frame-mates, whose sections break a near tie of its template fit (section_fit.hpp's
// BreakNearTie), and the row it stands in, onto whose line it is moved where its fit allows.
//
// Owns: who a member's mates are — the members parallel to it within 1° that are not views of
// it (on its line within half its section and overlapping it along it), sized (not weak) — and
// the row's line: the mates of its section whose centre lines lie within 2 × `reach` of its own
// across, along its section's up or side; the line fitted through them robustly (Theil–Sen; the
// section's up is rotated about the axis by a few hundredths of a degree, 9 mm over the rack's
// 30 m); a row when two or more lie within 2 mm of it and the member from 2 mm to `reach` off.
// Complexity: O(members) a member. Thread-safety: pure functions.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "algorithms/model/construct/section_fit.hpp"
#include "storage/feature.hpp"

namespace asbuilt {

struct FrameMember {
  const Feature* feature = nullptr;  // a steel feature: its line, up and standard size
  double weight = 0;                 // its vote (the points on its outline times its score)
  bool weak = false;                 // not sized: no vote, no row
};

// The votes of members[i]'s frame-mates: each one's section with its weight.
std::vector<SectionVote> FrameVotes(std::span<const FrameMember> members, std::size_t i);

// The shift across members[i]'s axis onto its row's line (world, metres), zero where none.
Vec3 RowShift(std::span<const FrameMember> members, std::size_t i, double reach);

}  // namespace asbuilt
