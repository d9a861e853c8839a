// Running the `asbuilt` CLI built with these tests (ASBUILT_CLI) as a child process, as a user
// would, and the simulate → ingest → visitors sequence most CLI tests start from.
// Thread-safety: as tests/support/run_command.hpp.
#pragma once

#include <string>
#include <vector>

#include "tests/support/run_command.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt::testing {

// `asbuilt args...`: exit code, standard output and standard error.
CommandResult Cli(std::vector<std::string> args);

// What SimulateScan makes in its directory: the scan, its truth and labels, the archive.
struct SimulatedScan {
  std::string scene = {};                  // a built-in scene's name or a scene file
  std::string grid = {};                   // "COLSxROWS", or "" for the scene's own
  std::vector<std::string> simulate = {};  // more `simulate` options ("--seed", "3")
  std::vector<std::string> ingest = {};    // more `ingest` options ("--tile", "32")
  std::vector<std::string> visitors = {};  // run on the archive in order ("normals", "mesh")
};

// `asbuilt simulate` of `scan` into dir/s.ptx (truth dir/t.json, labels dir/l.bin), `ingest` into
// dir/a, then each visitor. The first failing command's result, else an ok (exit 0) one.
CommandResult SimulateScan(const TempDir& dir, const SimulatedScan& scan);

}  // namespace asbuilt::testing
