// The feature model's calls of `asbuilt query ADDRESS`: `model [--version V]` and
// `model-history` (the JSON `asbuilt model A list|history --json` prints), `model-edit --json
// FILE|-`, `model-undo`, `model-redo` (through a writer, `--token-file`), and `model-mesh
// [--feature ID]... [--chordal M] -o FILE` (the solids' meshes in one PLY/OBJ/OFF/STL, the
// feature id in PLY's per-vertex intensity as `export-model` writes it; `--json` prints per
// feature its triangles, the mesh's volume and the solid's).
// Owns: those subcommands and how their answers print.
// Thread-safety: main thread only.
#pragma once

#include <memory>

#include "tools/cli/query_jobs.hpp"

namespace asbuilt::cli {

// Adds the subcommands to `query`; the one chosen stores its call in `*action`.
void AddQueryModelCalls(CLI::App& query, const std::shared_ptr<QueryCall>& action);

}  // namespace asbuilt::cli
