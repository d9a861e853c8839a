// The visitors of asbuilt's algorithms, in one explicit table (engine/visitor_registry.hpp).
// Thread-safety: an immutable table.
#pragma once

#include <span>

#include "engine/visitor_registry.hpp"

namespace asbuilt {

// Every algorithm visitor: smooth, normals, mesh.
std::span<const VisitorEntry> AlgorithmVisitors();

}  // namespace asbuilt
