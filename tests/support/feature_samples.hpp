// One valid feature of every type (storage/feature.hpp), for the tests of the model's codec,
// store, edits, JSON and CLI: a small plant whose pipe and elbow are connected and whose box and
// ball are the operands of a difference.
// Thread-safety: pure functions.
#pragma once

#include <vector>

#include "storage/feature.hpp"

namespace asbuilt::testing {

// Ids 1..11 in the variant's order (pipe 1, elbow 2, ..., box 10, boolean 11 = box 10 − ball 8);
// every field set (a field the codec dropped would decode as zero and show); sources name scan 0.
std::vector<Feature> SampleFeatures();

}  // namespace asbuilt::testing
