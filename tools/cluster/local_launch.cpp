#include "tools/cluster/local_launch.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <thread>

namespace asbuilt::cluster {
namespace {

// The path of this executable, which every rank runs.
Result<std::string> SelfPath() {
  std::string path(4096, '\0');
  const ssize_t length = ::readlink("/proc/self/exe", path.data(), path.size());
  if (length <= 0) return Status::IoError(std::string("/proc/self/exe: ") + std::strerror(errno));
  path.resize(static_cast<std::size_t>(length));
  return path;
}

// SIGTERM to this process, to be forwarded to mpirun (which forwards it to every rank).
std::atomic<int> g_forward{0};
extern "C" void OnForwardedSignal(int signal) {
  g_forward.store(signal);
}

}  // namespace

std::vector<std::string> RankArguments(std::uint32_t workers, std::vector<std::string> arguments,
                                       unsigned cores) {
  bool threads = false;
  for (std::size_t i = 0; i < arguments.size(); ++i) {
    std::string& argument = arguments[i];
    if (argument == "--cluster" && i + 1 < arguments.size()) arguments[i + 1] = "mpi";
    if (argument.rfind("--cluster=", 0) == 0) argument = "--cluster=mpi";
    if (argument == "--threads" || argument.rfind("--threads=", 0) == 0) threads = true;
  }
  if (!threads) {
    arguments.push_back("--threads");
    arguments.push_back(std::to_string(std::max(1u, cores / std::max(1u, workers))));
  }
  return arguments;
}

Result<int> RunLocalCluster(std::uint32_t workers, std::vector<std::string> arguments) {
  ASBUILT_ASSIGN_OR_RETURN(const std::string self, SelfPath());
  std::vector<std::string> command = {"mpirun", "--oversubscribe",      "--bind-to", "none",
                                      "-n",     std::to_string(workers)};
  if (::geteuid() == 0) command.push_back("--allow-run-as-root");
  command.push_back(self);
  for (std::string& argument :
       RankArguments(workers, std::move(arguments), std::thread::hardware_concurrency()))
    command.push_back(std::move(argument));
  std::vector<char*> argv;
  for (std::string& part : command)
    argv.push_back(part.data());
  argv.push_back(nullptr);
  const pid_t child = ::fork();
  if (child < 0) return Status::IoError(std::string("fork: ") + std::strerror(errno));
  if (child == 0) {
    ::execvp(argv[0], argv.data());
    _exit(127);
  }
  // SIGINT reaches mpirun through the terminal's process group; this process waits for it. A
  // SIGTERM sent to this process alone is handed on to mpirun.
  struct sigaction ignore {
  }, previous{}, forward{}, previous_term{};
  ignore.sa_handler = SIG_IGN;
  sigaction(SIGINT, &ignore, &previous);
  g_forward.store(0);
  forward.sa_handler = OnForwardedSignal;
  sigaction(SIGTERM, &forward, &previous_term);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR)
    if (const int signal = g_forward.exchange(0); signal != 0) ::kill(child, signal);
  sigaction(SIGINT, &previous, nullptr);
  sigaction(SIGTERM, &previous_term, nullptr);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127)
    return Status::NotFound("mpirun could not be started (Debian: apt-get install openmpi-bin)");
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return WEXITSTATUS(status);
}

}  // namespace asbuilt::cluster
