// What the visitor commands (`smooth`, `normals`) share: SIGINT handling and the run report.
// Thread-safety: main thread only.
#pragma once

#include <string>

#include "engine/visitor_registry.hpp"
#include "tools/cli/command.hpp"

namespace asbuilt::cli {

// Builds visitor `name` of the algorithm table with `parameters` and runs it over `scan` (empty:
// every scan) of `archive`. SIGINT stops taking tiles; finished tiles are committed, the status
// is kCancelled (exit 130), and rerunning the same command resumes.
Status RunVisitorCommand(const CommonOptions& common, const std::string& archive,
                         const std::string& scan, const std::string& name,
                         const VisitorParameters& parameters);

}  // namespace asbuilt::cli
