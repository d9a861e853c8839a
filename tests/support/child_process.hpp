// Child processes for tests of multi-process behaviour (crashes, readers in another process):
// fork() a child that runs a function and _exit()s, pipes to talk to it, and a count of the
// calling process's threads.
// REQUIRES (ForkChild): the calling process has one thread and holds no open LMDB environment
// (LMDB forbids using an environment across fork()); open stores only after forking.
// Thread-safety: one owner per object.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <functional>
#include <optional>
#include <string>

namespace asbuilt::testing {

// A unidirectional pipe. Both ends are closed by the destructor.
class Pipe {
 public:
  Pipe();
  ~Pipe();
  Pipe(const Pipe&) = delete;
  Pipe& operator=(const Pipe&) = delete;

  int read_fd() const { return fds_[0]; }
  int write_fd() const { return fds_[1]; }
  void CloseRead();
  void CloseWrite();

  // Writes all of `bytes` (retrying on EINTR); false when the other end is gone.
  bool Write(const void* bytes, std::size_t size);
  bool WriteString(const std::string& text) { return Write(text.data(), text.size()); }
  // Reads exactly `size` bytes; false at end of file before that.
  bool ReadExactly(void* bytes, std::size_t size);
  // Reads until end of file (every writer closed its end).
  std::string ReadAll();
  // True when a read would not block (data or end of file is there), waiting up to `timeout_ms`.
  bool Readable(int timeout_ms) const;

 private:
  int fds_[2] = {-1, -1};
};

// A forked child running `body`; its return value is the exit code (an exception gives 99).
// The destructor SIGKILLs a child that is still running and reaps it.
class ChildProcess {
 public:
  // Forks; the child runs `body` and _exit()s without running destructors or atexit handlers, so
  // it never returns into the test framework. Throws std::runtime_error when fork() fails.
  explicit ChildProcess(const std::function<int()>& body);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  void Kill(int signal);
  // Waits for the child to end: its exit code, or 128 + signal when a signal ended it.
  int Wait();

 private:
  pid_t pid_ = -1;
  std::optional<int> exit_code_;
};

// Threads of the calling process (from /proc/self/status).
int ThreadCount();

}  // namespace asbuilt::testing
