// A directory tree that the process reading it cannot write, as a user meets an archive on
// read-only media or another user's published archive: every file and folder is made
// read-only for everyone (chmod -R a-w, a+rX), and a process that must read it as someone else
// drops to the unprivileged user `nobody` when it runs as root (root writes through permission
// bits, so chmod alone would prove nothing there).
// Thread-safety: call DropToOtherUser only in a forked child or a process about to exec.
#pragma once

#include <string>

namespace asbuilt::testing {

// chmod -R a-w,a+rX on `root` and a+x on every folder above it, so another user can read it but
// nobody can write it. Restore with MakeWritable before removing it as a non-root user.
void MakeReadOnly(const std::string& root);
void MakeWritable(const std::string& root);

// As root: setgid/setuid to nobody (65534), so permissions apply; otherwise nothing.
// Returns false when the switch failed.
bool DropToOtherUser();

}  // namespace asbuilt::testing
