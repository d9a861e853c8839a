// The visitor commands (`smooth`, `normals`, `mesh`, and whatever the visitor table lists): one
// `asbuilt NAME ARCHIVE [--scan ID] [options]` per table entry, its summary the entry's
// description and its options generated from the entry's declared parameters
// (tools/cli/parameter_options.hpp). A new visitor gets its command with no code here.
// Owns: the commands' shape (with --cluster), SIGINT as cancel, and the run report.
// Thread-safety: main thread only.
#pragma once

#include <span>
#include <string>

#include "engine/visit/visitor_registry.hpp"
#include "tools/cli/command.hpp"

namespace asbuilt::cli {

// Adds a command per entry of `table` (the entries must outlive `app`).
void AddVisitorCommands(CLI::App& app, Invocation& invocation, std::span<const VisitorEntry> table);

// The same for the algorithms' visitor table (algorithms/visitor_table.hpp).
void AddAlgorithmVisitorCommands(CLI::App& app, Invocation& invocation);

// Builds `entry`'s visitor with `texts` and runs it over `scan` (empty: every scan) of `archive`
// — every store's scans when the archive has unmerged shards — or, with `cluster_spec`
// (`--cluster`), across workers (tools/cli/cluster_command.hpp). SIGINT stops taking tiles;
// finished tiles are committed, the status is kCancelled (exit 130), and rerunning the same
// command resumes.
Status RunVisitorCommand(Invocation& invocation, const std::string& archive,
                         const std::string& scan, const std::string& cluster_spec,
                         const VisitorEntry& entry, const ParameterTexts& texts);
// The same in this process alone.
Status RunVisitorCommand(const CommonOptions& common, const std::string& archive,
                         const std::string& scan, const VisitorEntry& entry,
                         const ParameterTexts& texts);

}  // namespace asbuilt::cli
