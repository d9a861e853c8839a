// The visitors of asbuilt's algorithms, in one explicit table (engine/visit/visitor_registry.hpp).
// A visitor's file pair defines its entry (name, description, declared parameters, factory);
// adding a visitor is one line here, and the CLI command, its options and the query API's listing
// follow from the entry.
// Thread-safety: an immutable table.
#pragma once

#include <span>

#include "engine/visit/visitor_registry.hpp"

namespace asbuilt {

// Every algorithm visitor: smooth, normals, mesh.
std::span<const VisitorEntry> AlgorithmVisitors();

}  // namespace asbuilt
