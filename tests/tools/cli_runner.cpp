#include "tests/tools/cli_runner.hpp"

namespace asbuilt::testing {

CommandResult Cli(std::vector<std::string> args) {
  args.insert(args.begin(), ASBUILT_CLI);
  return RunCommand(args);
}

CommandResult SimulateScan(const TempDir& dir, const SimulatedScan& scan) {
  std::vector<std::string> simulate = {
      "simulate", "--scene",         scan.scene, "--stations",     "1", "-o", dir.Sub("s.ptx"),
      "--truth",  dir.Sub("t.json"), "--labels", dir.Sub("l.bin"), "-q"};
  if (!scan.grid.empty()) simulate.insert(simulate.end(), {"--grid", scan.grid});
  simulate.insert(simulate.end(), scan.simulate.begin(), scan.simulate.end());
  std::vector<std::vector<std::string>> commands = {
      simulate, {"ingest", dir.Sub("a"), dir.Sub("s.ptx"), "-q"}};
  commands.back().insert(commands.back().end(), scan.ingest.begin(), scan.ingest.end());
  for (const std::string& visitor : scan.visitors)
    commands.push_back({visitor, dir.Sub("a"), "-q"});
  for (const auto& command : commands) {
    CommandResult result = Cli(command);
    if (result.exit_code != 0) return result;
  }
  return CommandResult{0, "", ""};
}

}  // namespace asbuilt::testing
