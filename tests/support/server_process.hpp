// A server process for tests of the query API: started from a binary (the `asbuilt` CLI's
// `serve`, or the API tests' own server), its address read from the "listening on ADDRESS" line
// it prints, stopped with a signal.
// Thread-safety: one owner.
#pragma once

#include <sys/types.h>

#include <optional>
#include <string>
#include <vector>

namespace asbuilt::testing {

class ServerProcess {
 public:
  // Runs argv (argv[0] a path; fork + exec, safe from a test process with threads), standard
  // error into `stderr_path`, and waits up to `timeout_s` for the line holding `ready` (the
  // address follows it: address() is the word after it). Throws std::runtime_error when the
  // process ends or says nothing in time (with its stderr). Any process that announces itself
  // with a line can be run this way (the API tests' slow client prints "streaming ...").
  ServerProcess(const std::vector<std::string>& argv, const std::string& stderr_path,
                int timeout_s = 30, const std::string& ready = "listening on ");
  ~ServerProcess();  // Stop(SIGKILL) when still running
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  const std::string& address() const { return address_; }
  pid_t pid() const { return pid_; }
  // Sends `signal` and waits up to `timeout_s`: the exit code, 128 + signal when a signal ended
  // it, or nullopt when it is still running (it is then killed).
  std::optional<int> Stop(int signal, int timeout_s = 30);
  // True while the process has not exited.
  bool Running();
  std::string Stderr() const;

 private:
  pid_t pid_ = -1;
  int stdout_fd_ = -1;
  std::string address_, stderr_path_;
  std::optional<int> exit_code_;
};

// Resident memory of process `pid` in bytes (from /proc), 0 when unknown.
std::size_t ResidentBytes(pid_t pid);

}  // namespace asbuilt::testing
