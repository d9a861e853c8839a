// The text a worker of a distributed site registration (tools/cluster/cluster_site.hpp) hands
// rank 0 for each pair it registered: the pair's outcome (pair_register.hpp) or its failure,
// exactly — every double as its 64 bits — so the site rank 0 adjusts from them is the site one
// process adjusts.
// Owns: that encoding (JSON; a version field) and its decoding.
// Thread-safety: pure functions.
#pragma once

#include <string>

#include "algorithms/registration/site_register.hpp"

namespace asbuilt {

std::string EncodeRegisteredPair(const RegisteredPair& pair);
// kCorruption naming what does not decode.
Result<RegisteredPair> DecodeRegisteredPair(const std::string& text);

}  // namespace asbuilt
