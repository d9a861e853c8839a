#include "tests/tools/cli_runner.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>

namespace asbuilt::testing {

CommandResult Cli(std::vector<std::string> args) {
  args.insert(args.begin(), ASBUILT_CLI);
  return RunCommand(args);
}

std::unique_ptr<ChildProcess> StartCli(const std::vector<std::string>& args, Pipe* input,
                                       Pipe* errors) {
  auto child = std::make_unique<ChildProcess>([args, input, errors] {
    const int null = ::open("/dev/null", O_WRONLY);
    dup2(null, 1);
    dup2(errors ? errors->write_fd() : null, 2);
    if (errors) ::close(errors->read_fd());
    if (input) {
      dup2(input->read_fd(), 0);
      ::close(input->write_fd());  // else the CLI never sees the end of its input
    }
    std::vector<char*> argv{const_cast<char*>(ASBUILT_CLI)};
    for (const std::string& arg : args)
      argv.push_back(const_cast<char*>(arg.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    return 127;
  });
  if (input) input->CloseRead();
  if (errors) errors->CloseWrite();
  return child;
}

bool HasExited(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string pid_text, name, state;
  stat >> pid_text >> name >> state;
  return !stat || state == "Z";
}

CommandResult SimulateScan(const TempDir& dir, const SimulatedScan& scan) {
  std::vector<std::string> simulate = {"simulate",       "--scene", scan.scene,        "-o",
                                       dir.Sub("s.ptx"), "--truth", dir.Sub("t.json"), "--labels",
                                       dir.Sub("l.bin"), "-q"};
  // One station unless the extra options name the stations.
  if (std::find(scan.simulate.begin(), scan.simulate.end(), "--stations") == scan.simulate.end())
    simulate.insert(simulate.end(), {"--stations", "1"});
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
