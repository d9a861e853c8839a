#include "engine/api/server.hpp"

// capnp::MessageStream has no virtual destructor; ours is never deleted through it.
#pragma GCC diagnostic ignored "-Wnon-virtual-dtor"

#include <capnp/rpc-twoparty.h>
#include <capnp/serialize-async.h>
#include <kj/async-io.h>
#include <kj/async-unix.h>
#include <kj/debug.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <thread>

#include "engine/api/access.hpp"
#include "engine/api/archive_service.hpp"
#include "engine/api/server_core.hpp"
#include "storage/archive_meta.hpp"

namespace asbuilt::api {

// ------------------------------------------------------------------ JobThreads

void JobThreads::Start(std::function<void(const std::function<void()>& ended)> body) {
  std::lock_guard lock(mutex_);
  // Reap the jobs that ended, so the list does not grow with the server's age.
  for (auto it = jobs_.begin(); it != jobs_.end();) {
    if (it->done->load()) {
      it->thread.join();
      it = jobs_.erase(it);
    } else {
      ++it;
    }
  }
  auto done = std::make_shared<std::atomic<bool>>(false);
  jobs_.push_back({std::thread([body = std::move(body), done] {
                     body([&done] { done->store(true); });
                     done->store(true);
                   }),
                   done});
}

std::uint32_t JobThreads::Running() {
  std::lock_guard lock(mutex_);
  std::uint32_t running = 0;
  for (const Job& job : jobs_)
    running += job.done->load() ? 0 : 1;
  return running;
}

void JobThreads::JoinAll() {
  std::vector<Job> jobs;
  {
    std::lock_guard lock(mutex_);
    jobs.swap(jobs_);
  }
  for (Job& job : jobs)
    job.thread.join();
}

namespace {

// ------------------------------------------------------------------ connections

// The peer reset the connection (ECONNRESET reading, EPIPE writing): a client that ended with
// our last answer unread. A clean end between messages raises nothing, and one in the middle of a
// message ("Message ends prematurely", also DISCONNECTED) is a cut-off frame: broken or hostile.
bool PeerEnded(const kj::Exception& error) {
  if (error.getType() != kj::Exception::Type::DISCONNECTED) return false;
  const char* description = error.getDescription().cStr();
  return std::strstr(description, strerror(ECONNRESET)) != nullptr ||
         std::strstr(description, strerror(EPIPE)) != nullptr;
}

// Reads every incoming message under the server's request limits (size before allocation,
// traversal, nesting), whatever the RPC system asks for: TwoPartyVatNetwork also uses its own
// reader limit as the ceiling on messages it sends, which must stay at the answer size.
class LimitedMessageStream final : public capnp::MessageStream {
 public:
  LimitedMessageStream(kj::AsyncIoStream& stream, capnp::ReaderOptions limits, ServerCore& core)
      : inner_(stream), limits_(limits), core_(core) {}

  // A message that breaks the limits, is not Cap'n Proto or is cut off fails here; the RPC
  // system then ends the connection. Counted and logged as an aborted connection. A client that
  // resets its connection between messages has ended (it closed with our last answer unread):
  // that is the end of its stream, not an abort.
  kj::Promise<kj::Maybe<capnp::MessageReaderAndFds>> tryReadMessage(
      kj::ArrayPtr<kj::AutoCloseFd> fdSpace, capnp::ReaderOptions,
      kj::ArrayPtr<capnp::word> scratchSpace) override {
    return inner_.tryReadMessage(fdSpace, limits_, scratchSpace)
        .catch_([this](kj::Exception&& error) -> kj::Maybe<capnp::MessageReaderAndFds> {
          if (PeerEnded(error)) return nullptr;
          core_.counters.connections_aborted.fetch_add(1);
          if (!core_.options.quiet)
            std::fprintf(stderr, "asbuilt serve: closing a connection: %s\n",
                         error.getDescription().cStr());
          kj::throwFatalException(kj::mv(error));
        });
  }
  kj::Promise<void> writeMessage(
      kj::ArrayPtr<const int> fds,
      kj::ArrayPtr<const kj::ArrayPtr<const capnp::word>> segments) override {
    return inner_.writeMessage(fds, segments);
  }
  kj::Promise<void> writeMessages(
      kj::ArrayPtr<kj::ArrayPtr<const kj::ArrayPtr<const capnp::word>>> messages) override {
    return inner_.writeMessages(messages);
  }
  kj::Maybe<int> getSendBufferSize() override { return inner_.getSendBufferSize(); }
  kj::Promise<void> end() override { return inner_.end(); }

 private:
  capnp::AsyncIoMessageStream inner_;
  capnp::ReaderOptions limits_;
  ServerCore& core_;
};

capnp::ReaderOptions RequestLimits(const ServerLimits& limits) {
  capnp::ReaderOptions options;
  options.traversalLimitInWords = limits.max_message_bytes / sizeof(capnp::word);
  options.nestingLimit = static_cast<int>(limits.nesting_limit);
  return options;
}

capnp::ReaderOptions SendLimits(const ServerLimits& limits) {
  capnp::ReaderOptions options;
  // The largest answer plus a chunk of tiles and the message's own structure.
  options.traversalLimitInWords =
      (limits.max_result_bytes + limits.stream_chunk_bytes + (1u << 20)) / sizeof(capnp::word);
  options.nestingLimit = static_cast<int>(limits.nesting_limit);
  return options;
}

class Connection {
 public:
  // `refused`: the server is at its connection limit; this one gets a bootstrap that fails every
  // call with `overloaded`, and is closed after a short grace so the client can read why.
  Connection(ServerCore& core, kj::Timer& timer, kj::Own<kj::AsyncIoStream> stream, bool refused)
      : core_(core),
        timer_(timer),
        refused_(refused),
        stream_(kj::mv(stream)),
        messages_(*stream_, RequestLimits(core.options.limits), core),
        network_(messages_, capnp::rpc::twoparty::Side::SERVER, SendLimits(core.options.limits)),
        control_(std::make_shared<ConnectionControl>(core.options.limits.max_calls_per_connection)),
        rpc_(capnp::makeRpcServer(network_, Bootstrap())) {
    rpc_.setFlowLimit(core.options.limits.max_message_bytes / sizeof(capnp::word) *
                      core.options.limits.max_calls_per_connection);
    auto paf = kj::newPromiseAndFulfiller<void>();
    abort_ = kj::mv(paf.fulfiller);
    aborted_ = kj::mv(paf.promise);
    control_->on_abort = [this](const std::string& reason) {
      if (!abort_->isWaiting()) return;
      core_.counters.connections_aborted.fetch_add(1);
      if (!core_.options.quiet)
        std::fprintf(stderr, "asbuilt serve: closing a connection: %s\n", reason.c_str());
      abort_->fulfill();
    };
    if (!refused_) core_.counters.connections.fetch_add(1);
  }
  ~Connection() {
    control_->on_abort = nullptr;
    if (!refused_) core_.counters.connections.fetch_sub(1);
  }
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  // Resolves when the peer disconnects, the RPC system gives up on it (a message it cannot
  // read), or a call aborted it; the owner then destroys the connection, closing the socket.
  kj::Promise<void> Run() {
    auto ended = network_.onDisconnect().exclusiveJoin(kj::mv(aborted_));
    if (refused_) ended = ended.exclusiveJoin(timer_.afterDelay(2 * kj::SECONDS));
    // A turn of the loop after an abort lets the failing call's answer go out first.
    return ended.then([] { return kj::evalLater([] {}); });
  }

 private:
  capnp::Capability::Client Bootstrap() {
    if (refused_)
      return capnp::Capability::Client(kj::Exception(
          kj::Exception::Type::OVERLOADED, __FILE__, __LINE__,
          kj::str("[overloaded] the server has ", core_.options.limits.max_connections,
                  " connections, its limit; try again later")));
    return MakeArchiveService(core_, timer_, control_);
  }

  ServerCore& core_;
  kj::Timer& timer_;
  bool refused_;
  kj::Own<kj::AsyncIoStream> stream_;
  LimitedMessageStream messages_;
  capnp::TwoPartyVatNetwork network_;
  std::shared_ptr<ConnectionControl> control_;
  capnp::RpcSystem<capnp::rpc::twoparty::VatId> rpc_;
  kj::Own<kj::PromiseFulfiller<void>> abort_;
  kj::Promise<void> aborted_ = nullptr;
};

class Acceptor final : private kj::TaskSet::ErrorHandler {
 public:
  Acceptor(ServerCore& core, kj::Timer& timer, kj::ConnectionReceiver& listener)
      : core_(core), timer_(timer), listener_(listener), connections_(*this) {}

  kj::Promise<void> Accept() {
    return listener_.accept()
        .then([this](kj::Own<kj::AsyncIoStream>&& stream) {
          const bool refused =
              core_.counters.connections.load() >= core_.options.limits.max_connections;
          if (refused) core_.counters.connections_refused.fetch_add(1);
          auto connection = kj::heap<Connection>(core_, timer_, kj::mv(stream), refused);
          auto run = connection->Run();
          connections_.add(run.attach(kj::mv(connection)));
          return Accept();
        })
        .catch_([this](kj::Exception&& exception) -> kj::Promise<void> {
          // accept() fails on EMFILE / ENFILE / ENOMEM (a burst of connections can exhaust the
          // descriptors): say so, back off, and keep accepting instead of going deaf.
          if (!core_.options.quiet)
            std::fprintf(stderr, "asbuilt serve: accept failed (retrying in 100 ms): %s\n",
                         exception.getDescription().cStr());
          return timer_.afterDelay(100 * kj::MILLISECONDS).then([this] { return Accept(); });
        });
  }

 private:
  void taskFailed(kj::Exception&& exception) override {
    if (!core_.options.quiet && !PeerEnded(exception))
      std::fprintf(stderr, "asbuilt serve: a connection ended: %s\n",
                   exception.getDescription().cStr());
  }

  ServerCore& core_;
  kj::Timer& timer_;
  kj::ConnectionReceiver& listener_;
  kj::TaskSet connections_;
};

Status CheckLimits(const ServerLimits& limits) {
  if (limits.max_message_bytes < 4096 || limits.max_message_bytes > (1ull << 30))
    return Status::InvalidArgument("the message limit must lie in 4 KiB .. 1 GiB");
  if (limits.nesting_limit < 8 || limits.nesting_limit > 64)
    return Status::InvalidArgument("the nesting limit must lie in 8 .. 64");
  if (limits.max_result_bytes < (1ull << 20) || limits.max_result_bytes > (2ull << 30))
    return Status::InvalidArgument("the per-call result limit must lie in 1 MiB .. 2 GiB");
  if (limits.max_calls_per_connection < 1 || limits.max_connections < 1)
    return Status::InvalidArgument("the call and connection limits must be at least 1");
  if (limits.stream_chunk_bytes < 4096 || limits.stream_chunk_bytes > limits.max_result_bytes)
    return Status::InvalidArgument("the stream chunk must lie in 4 KiB .. the result limit");
  if (limits.stream_stall_seconds < 1)
    return Status::InvalidArgument("the stream stall timeout must be at least 1 s");
  return Status::Ok();
}

// A unix socket left behind by a server that died: nobody accepts on it any more.
void RemoveStaleSocket(const std::string& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0 || !S_ISSOCK(st.st_mode)) return;
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return;
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (path.size() < sizeof address.sun_path) {
    std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 &&
        errno == ECONNREFUSED)
      ::unlink(path.c_str());
  }
  ::close(fd);
}

}  // namespace

std::size_t WorkerCount(const ServerOptions& options) {
  // No more workers than cores (a 2-core machine ran 8, each competing for the same two), nor
  // than the memory holds calls in flight.
  const std::uint64_t per_call = 2 * options.limits.max_result_bytes;
  const std::uint64_t cores = std::max(2u, std::thread::hardware_concurrency());
  return static_cast<std::size_t>(std::clamp<std::uint64_t>(options.memory_bytes / per_call, 2,
                                                            std::min<std::uint64_t>(32, cores)));
}

Status RunServer(const ServerOptions& options, std::span<const VisitorEntry> visitors,
                 std::span<const JobEntry> jobs, const ServerReady& ready,
                 const ModelFunctions& model) {
  ASBUILT_RETURN_IF_ERROR(CheckLimits(options.limits));
  ASBUILT_ASSIGN_OR_RETURN(const ListenAddress address, ParseListenAddress(options.listen));
  if (options.writable && !address.local && options.token.empty())
    return Status::InvalidArgument("a writable server on " + address.text +
                                   ", which other machines can reach, needs --token-file");
  StoreOptions store_options;
  store_options.read_only = !options.writable;
  // The base (writable with --writable) and an unmerged --cluster job's shards (read-only).
  ASBUILT_ASSIGN_OR_RETURN(const FederatedArchive archive,
                           FederatedArchive::Open(options.archive, store_options));

  // Before any thread starts: the signals are blocked in every thread the server creates and
  // delivered to the event loop.
  kj::UnixEventPort::captureSignal(SIGINT);
  kj::UnixEventPort::captureSignal(SIGTERM);
  std::signal(SIGPIPE, SIG_IGN);
  if (address.unix_socket) RemoveStaleSocket(address.path);

  Status status;
  const std::size_t workers = WorkerCount(options);
  {
    auto io = kj::setupAsyncIo();
    WorkerPool pool(workers);
    ServerCore core{archive,
                    *archive.stores().front(),
                    options,
                    visitors,
                    jobs,
                    model,
                    pool,
                    std::filesystem::path(options.archive).filename().string(),
                    std::max<std::uint64_t>(options.memory_bytes / (2 * workers), 32ull << 20),
                    {},
                    {},
                    {false}};
    if (core.archive_name.empty())
      core.archive_name = std::filesystem::path(options.archive).parent_path().filename().string();
    KJ_IF_MAYBE (error, kj::runCatchingExceptions([&] {
                   auto network_address =
                       io.provider->getNetwork().parseAddress(address.text).wait(io.waitScope);
                   auto listener = network_address->listen();
                   std::string bound = address.text;
                   if (!address.unix_socket) {
                     const std::string host = address.host.find(':') != std::string::npos
                                                  ? "[" + address.host + "]"
                                                  : address.host;
                     bound = host + ":" + std::to_string(listener->getPort());
                   }
                   auto acceptor = kj::heap<Acceptor>(core, io.provider->getTimer(), *listener);
                   auto accepting = acceptor->Accept().eagerlyEvaluate(nullptr);
                   auto interrupt = io.unixEventPort.onSignal(SIGINT)
                                        .exclusiveJoin(io.unixEventPort.onSignal(SIGTERM))
                                        .then([](siginfo_t info) { return info.si_signo; });
                   if (ready) ready(bound);
                   const int signal = interrupt.wait(io.waitScope);
                   core.stopping.store(true);
                   if (!options.quiet)
                     std::fprintf(stderr, "asbuilt serve: %s: stopping\n",
                                  signal == SIGINT ? "SIGINT" : "SIGTERM");
                   // Dropping the connections cancels their calls: streams stop at their next
                   // chunk, jobs after the tiles in flight are committed.
                   accepting = nullptr;
                   acceptor = nullptr;
                   listener = nullptr;
                 })) {
      status =
          Status::IoError("serving on " + address.text + ": " + error->getDescription().cStr());
    }
    pool.Stop();
    core.jobs.JoinAll();
  }
  if (address.unix_socket) ::unlink(address.path.c_str());
  return status;
}

}  // namespace asbuilt::api
