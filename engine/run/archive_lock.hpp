// ArchiveLock: the one lock that keeps two writing jobs off one archive — ingest, visitor jobs,
// detection and whatever else writes scans or layers. LMDB serialises transactions, but a job is
// many transactions (a scan deleted by one ingest while a visitor writes its layer would leave
// tiles of a scan that no longer exists), so writers take this lock for the whole job.
//
// Owns: an flock on `<archive>/writer.lock`, held while the object lives (closing the file
// releases it, also when the process dies), and the holder's description written into the file,
// so a refused job can say who holds the archive.
// Thread-safety: one object per job; the lock excludes other processes and other objects of this
// process alike.
#pragma once

#include <string>
#include <string_view>

#include "storage/status.hpp"

namespace asbuilt {

class ArchiveLock {
 public:
  // Takes the lock of `archive` for `job` ("ingest", "normals", "detect", ...) without waiting.
  // kInvalidArgument naming the holder when another job holds it; kIoError when the lock file
  // cannot be created (a read-only archive cannot be written anyway).
  static Result<ArchiveLock> Acquire(const std::string& archive, std::string_view job);

  ArchiveLock(ArchiveLock&& other) noexcept;
  ArchiveLock& operator=(ArchiveLock&& other) noexcept;
  ArchiveLock(const ArchiveLock&) = delete;
  ArchiveLock& operator=(const ArchiveLock&) = delete;
  ~ArchiveLock();

 private:
  explicit ArchiveLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

}  // namespace asbuilt
