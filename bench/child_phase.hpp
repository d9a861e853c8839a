// ChildPhase: one phase of an end-to-end benchmark run in a forked child, so its peak RSS and its
// CPU time are its own; and ReadToDevNull, the baseline of reading a file. Header-only,
// benchmarks only (bench/ingest_bench.cpp, bench/ingest_formats_bench.cpp).
// Thread-safety: call from one thread (fork).
#pragma once

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <functional>
#include <string>
#include <vector>

namespace asbuilt::bench {

struct Phase {
  double seconds = 0;      // wall time of the body
  double cpu_seconds = 0;  // user + system time of the child
  long peak_rss_kib = 0;
  long long items = -1;  // what the body returned; -1: it failed
};

// Runs `body` (its item count, or −1 on failure) in a child process.
inline Phase RunChild(const std::function<long long()>& body) {
  int fds[2];
  if (pipe(fds) != 0) return {};
  const pid_t pid = fork();
  if (pid < 0) {  // no child: a failed phase (wait4(-1) would reap any child)
    close(fds[0]);
    close(fds[1]);
    return {};
  }
  if (pid == 0) {
    close(fds[0]);
    const auto start = std::chrono::steady_clock::now();
    const long long items = body();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double message[2] = {seconds, static_cast<double>(items)};
    if (write(fds[1], message, sizeof message) != sizeof message) _exit(2);
    _exit(items < 0 ? 1 : 0);
  }
  close(fds[1]);
  double message[2] = {0, -1};
  const bool got = read(fds[0], message, sizeof message) == sizeof message;
  close(fds[0]);
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  Phase phase;
  if (got) {
    phase.seconds = message[0];
    phase.items = static_cast<long long>(message[1]);
  }
  phase.cpu_seconds = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                      1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  phase.peak_rss_kib = usage.ru_maxrss;
  return phase;
}

// The file to /dev/null in 1 MiB blocks; its size in bytes, or −1.
inline long long ReadToDevNull(const std::string& path) {
  const int in = open(path.c_str(), O_RDONLY), out = open("/dev/null", O_WRONLY);
  long long bytes = in >= 0 && out >= 0 ? 0 : -1;
  std::vector<char> block(1u << 20);
  for (ssize_t got; bytes >= 0 && (got = read(in, block.data(), block.size())) > 0;)
    bytes = write(out, block.data(), static_cast<std::size_t>(got)) == got ? bytes + got : -1;
  if (in >= 0) close(in);
  if (out >= 0) close(out);
  return bytes;
}

}  // namespace asbuilt::bench
