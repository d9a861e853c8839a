// Running the `asbuilt` CLI built with these tests (ASBUILT_CLI) as a child process, as a user
// would (to its end, or started for a test to interrupt), and the simulate → ingest → visitors
// sequence most CLI tests start from.
// Thread-safety: as tests/support/run_command.hpp.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "tests/support/child_process.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt::testing {

// `asbuilt args...`: exit code, standard output and standard error.
CommandResult Cli(std::vector<std::string> args);

// Starts `asbuilt args...` with its output discarded, for a test that kills or waits for it;
// `input`: its standard input is that pipe's read end (the test writes and closes the other);
// `errors`: its standard error goes into that pipe.
std::unique_ptr<ChildProcess> StartCli(const std::vector<std::string>& args, Pipe* input = nullptr,
                                       Pipe* errors = nullptr);

// True once the (unreaped) child `pid` has ended: it is then a zombie.
bool HasExited(pid_t pid);

// What SimulateScan makes in its directory: the scan, its truth and labels, the archive.
struct SimulatedScan {
  std::string scene = {};                  // a built-in scene's name or a scene file
  std::string grid = {};                   // "COLSxROWS", or "" for the scene's own
  std::vector<std::string> simulate = {};  // more `simulate` options ("--seed", "3"; "--stations")
  std::vector<std::string> ingest = {};    // more `ingest` options ("--tile", "32")
  std::vector<std::string> visitors = {};  // run on the archive in order ("normals", "mesh")
};

// `asbuilt simulate` of `scan` into dir/s.ptx (truth dir/t.json, labels dir/l.bin), `ingest` into
// dir/a, then each visitor. The first failing command's result, else an ok (exit 0) one.
CommandResult SimulateScan(const TempDir& dir, const SimulatedScan& scan);

}  // namespace asbuilt::testing
