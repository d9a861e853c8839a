// Declarations of every command's Add* function; main.cpp's table lists them in --help order.
// Each is defined in its own cmd_<name>.cpp; the visitor commands (smooth, normals, mesh) come
// from the visitor table (tools/cli/visitor_command.hpp). Thread-safety: main thread only.
#pragma once

#include "tools/cli/command.hpp"

namespace asbuilt::cli {

void AddInfoCommand(CLI::App& app, Invocation& invocation);
void AddVerifyCommand(CLI::App& app, Invocation& invocation);
void AddIngestCommand(CLI::App& app, Invocation& invocation);
void AddMergeCommand(CLI::App& app, Invocation& invocation);
void AddExportPointsCommand(CLI::App& app, Invocation& invocation);
void AddExportImageCommand(CLI::App& app, Invocation& invocation);
void AddSimulateCommand(CLI::App& app, Invocation& invocation);
void AddImageCommand(CLI::App& app, Invocation& invocation);
void AddViewCommand(CLI::App& app, Invocation& invocation);
void AddPickCommand(CLI::App& app, Invocation& invocation);
void AddTilesCommand(CLI::App& app, Invocation& invocation);
void AddServeCommand(CLI::App& app, Invocation& invocation);
void AddStudioCommand(CLI::App& app, Invocation& invocation);
void AddQueryCommand(CLI::App& app, Invocation& invocation);
void AddExportMeshCommand(CLI::App& app, Invocation& invocation);
void AddFitCommand(CLI::App& app, Invocation& invocation);
void AddDetectCommand(CLI::App& app, Invocation& invocation);
void AddPlanesCommand(CLI::App& app, Invocation& invocation);
void AddLinesCommand(CLI::App& app, Invocation& invocation);
void AddDistanceCommand(CLI::App& app, Invocation& invocation);
void AddSegmentCommand(CLI::App& app, Invocation& invocation);
void AddModelCommand(CLI::App& app, Invocation& invocation);
void AddPoseCommand(CLI::App& app, Invocation& invocation);
void AddRegisterCommand(CLI::App& app, Invocation& invocation);
void AddExportModelCommand(CLI::App& app, Invocation& invocation);
void AddCheckSolidCommand(CLI::App& app, Invocation& invocation);
void AddMeshToSolidCommand(CLI::App& app, Invocation& invocation);
void AddRemeshCommand(CLI::App& app, Invocation& invocation);
void AddCloseCommand(CLI::App& app, Invocation& invocation);
void AddBooleanCommand(CLI::App& app, Invocation& invocation);
void AddUpdateSolidCommand(CLI::App& app, Invocation& invocation);
void AddBenchCommand(CLI::App& app, Invocation& invocation);

}  // namespace asbuilt::cli
