// MpiSession: this process as one rank of an MPI job — the only file that includes mpi.h.
//
// Owns: MPI_Init / MPI_Finalize, the rank and size, and the few collectives a job needs to place
// partitions and collect results: element-wise sums of counts, the largest exit code, rank 0's
// text to every rank, and every rank's text gathered on rank 0; and the count of bytes this rank
// handed MPI (what the job moved between workers, the bench's figure). A rank that dies
// (SIGKILL) ends the job: mpirun stops the others and exits non-zero; what the ranks committed
// stays, and a rerun resumes. Ranks wait for each other asleep (Barrier, SumAllAsleep).
// Thread-safety: MPI_THREAD_FUNNELED: only the thread that made the session calls it (a job's
// work may run on other threads meanwhile); one session per process.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace asbuilt::cluster {

class MpiSession {
 public:
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }

  // Every rank's `values` summed element-wise into every rank's (all the same length).
  void SumAll(std::vector<std::uint64_t>& values) const;
  // The same, a rank that arrives early sleeping in 1 ms steps (as Barrier) — for the progress
  // rounds, which every rank enters at its own moment.
  void SumAllAsleep(std::vector<std::uint64_t>& values) const;
  // Rank 0's `text` on every rank.
  std::string Broadcast(const std::string& text) const;
  // The largest of every rank's `value`, on every rank.
  int MaxAll(int value) const;
  // Rank 0 gets every rank's text in rank order; the others get an empty vector.
  std::vector<std::string> Gather(const std::string& text) const;
  // Returns once every rank called it. A rank that arrives early sleeps in 1 ms steps rather than
  // spinning in MPI's progress loop, so on an oversubscribed machine it leaves its core to the
  // ranks still working (a blocking collective polls; measured, tools/cluster/README.md).
  void Barrier() const;

  // Payload bytes this rank has handed MPI so far (sent by collectives, its own share).
  std::uint64_t bytes_sent() const { return bytes_sent_; }

 private:
  int rank_ = 0, size_ = 1;
  mutable std::uint64_t bytes_sent_ = 0;
};

}  // namespace asbuilt::cluster
