#include "tools/cluster/mpi_session.hpp"

// The C API only: OpenMPI's deprecated C++ bindings need a library of their own.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>

#include <chrono>
#include <thread>

namespace asbuilt::cluster {

namespace {

// Waits for `request`, asleep between tests: a blocking collective polls and would hold a core
// an oversubscribed machine's working ranks need.
void WaitAsleep(MPI_Request& request) {
  int done = 0;
  for (MPI_Test(&request, &done, MPI_STATUS_IGNORE); !done;
       MPI_Test(&request, &done, MPI_STATUS_IGNORE))
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

}  // namespace

MpiSession::MpiSession() {
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSession::~MpiSession() {
  MPI_Finalize();
}

void MpiSession::SumAll(std::vector<std::uint64_t>& values) const {
  bytes_sent_ += values.size() * sizeof(std::uint64_t);
  MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_UINT64_T, MPI_SUM,
                MPI_COMM_WORLD);
}

void MpiSession::SumAllAsleep(std::vector<std::uint64_t>& values) const {
  bytes_sent_ += values.size() * sizeof(std::uint64_t);
  MPI_Request request = MPI_REQUEST_NULL;
  MPI_Iallreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_UINT64_T,
                 MPI_SUM, MPI_COMM_WORLD, &request);
  WaitAsleep(request);
}

std::string MpiSession::Broadcast(const std::string& text) const {
  std::uint64_t length = text.size();
  if (rank_ == 0) bytes_sent_ += sizeof length + length;
  MPI_Bcast(&length, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
  std::string all = rank_ == 0 ? text : std::string(length, '\0');
  MPI_Bcast(all.data(), static_cast<int>(length), MPI_CHAR, 0, MPI_COMM_WORLD);
  return all;
}

int MpiSession::MaxAll(int value) const {
  bytes_sent_ += sizeof value;
  int largest = value;
  MPI_Allreduce(&value, &largest, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  return largest;
}

std::vector<std::string> MpiSession::Gather(const std::string& text) const {
  const int length = static_cast<int>(text.size());
  bytes_sent_ += sizeof length + text.size();
  std::vector<int> lengths(rank_ == 0 ? static_cast<std::size_t>(size_) : 0);
  MPI_Gather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::vector<int> offsets(lengths.size());
  int total = 0;
  for (std::size_t r = 0; r < lengths.size(); ++r) {
    offsets[r] = total;
    total += lengths[r];
  }
  std::string all(static_cast<std::size_t>(total), '\0');
  MPI_Gatherv(text.data(), length, MPI_CHAR, all.data(), lengths.data(), offsets.data(), MPI_CHAR,
              0, MPI_COMM_WORLD);
  std::vector<std::string> texts;
  for (std::size_t r = 0; r < lengths.size(); ++r)
    texts.push_back(
        all.substr(static_cast<std::size_t>(offsets[r]), static_cast<std::size_t>(lengths[r])));
  return texts;
}

void MpiSession::Barrier() const {
  MPI_Request request = MPI_REQUEST_NULL;
  MPI_Ibarrier(MPI_COMM_WORLD, &request);
  WaitAsleep(request);
}

}  // namespace asbuilt::cluster
