// The visitor table the API tests' server runs jobs from: the server takes its table from its
// caller (the CLI passes algorithms'), so the engine's tests give it one of their own.
// "copy_intensity" writes layer `intensity_copy`: channel "intensity", float32 0..1 per point;
// "quad_mesh" writes mesh layer `mesh`: both triangles of every quad whose corners have returns.
// Thread-safety: an immutable table.
#pragma once

#include <span>

#include "engine/visit/visitor_registry.hpp"

namespace asbuilt::testing {

std::span<const VisitorEntry> TestVisitors();

}  // namespace asbuilt::testing
