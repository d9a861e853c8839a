// Hostile and broken clients against a real server process: garbage, a truncated frame, an
// oversized and a deeply nested message end their own connection; too many calls or connections
// are refused as overloaded; everyone else is served meanwhile.
#include <arpa/inet.h>
#include <capnp/ez-rpc.h>
#include <capnp/message.h>
#include <capnp/rpc.capnp.h>
#include <capnp/serialize.h>
#include <gtest/gtest.h>
#include <kj/async-io.h>
#include <kj/async.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <thread>

#include "engine/api/asbuilt.capnp.h"
#include "engine/api/client.hpp"
#include "tests/engine/api/api_fixture.hpp"

// Cap'n Proto's generated Server classes have a protected non-virtual destructor.
#pragma GCC diagnostic ignored "-Wnon-virtual-dtor"

namespace asbuilt {
namespace {

using testing::ServerProcess;
using testing::TempDir;

// A plain TCP connection to the server, for writing bytes no client library would.
class RawSocket {
 public:
  explicit RawSocket(const std::string& address) {
    const std::size_t colon = address.rfind(':');
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(static_cast<std::uint16_t>(std::stoi(address.substr(colon + 1))));
    inet_pton(AF_INET, address.substr(0, colon).c_str(), &to.sin_addr);
    fd_ = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    connected_ = fd_ >= 0 && connect(fd_, reinterpret_cast<sockaddr*>(&to), sizeof to) == 0;
  }
  ~RawSocket() {
    if (fd_ >= 0) close(fd_);
  }
  bool connected() const { return connected_; }
  void Write(const void* bytes, std::size_t size) {
    ASSERT_EQ(send(fd_, bytes, size, MSG_NOSIGNAL), static_cast<ssize_t>(size));
  }
  void Write(const kj::Array<capnp::word>& words) { Write(words.begin(), words.asBytes().size()); }
  void ShutdownWrite() { shutdown(fd_, SHUT_WR); }
  // Closes with a reset (RST, not FIN), as a client that ends with answers unread does.
  void Reset() {
    const linger abort{1, 0};
    setsockopt(fd_, SOL_SOCKET, SO_LINGER, &abort, sizeof abort);
    close(fd_);
    fd_ = -1;
  }
  // Reads until the server closes the connection (true) or `seconds` pass (false); what was
  // read is kept in `received`.
  bool ClosedWithin(int seconds) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd p{fd_, POLLIN, 0};
      if (poll(&p, 1, 50) <= 0) continue;
      char buffer[4096];
      const ssize_t n = recv(fd_, buffer, sizeof buffer, 0);
      if (n == 0 || (n < 0 && errno == ECONNRESET)) return true;
      if (n > 0) received.append(buffer, static_cast<std::size_t>(n));
    }
    return false;
  }
  std::string received;

 private:
  int fd_ = -1;
  bool connected_ = false;
};

kj::Array<capnp::word> Bootstrap() {
  capnp::MallocMessageBuilder message;
  message.initRoot<capnp::rpc::Message>().initBootstrap().setQuestionId(0);
  return capnp::messageToFlatArray(message);
}

// A call to Archive.points on the bootstrap capability whose parameters nest `depth` structs.
kj::Array<capnp::word> NestedCall(int depth) {
  capnp::MallocMessageBuilder message;
  auto call = message.initRoot<capnp::rpc::Message>().initCall();
  call.setQuestionId(1);
  call.initTarget().initPromisedAnswer().setQuestionId(0);
  call.setInterfaceId(capnp::typeId<wire::Archive>());
  call.setMethodId(4);  // points
  capnp::AnyStruct::Builder at = call.initParams().getContent().initAsAnyStruct(0, 1);
  for (int i = 0; i < depth; ++i)
    at = at.getPointerSection()[0].initAsAnyStruct(1, 1);
  return capnp::messageToFlatArray(message);
}

class HostileClients : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    archive_ = dir_->Sub("archive");
    testing::BuildTestArchive(archive_);
  }
  static void TearDownTestSuite() { delete dir_; }

  std::unique_ptr<ServerProcess> Start(const std::vector<std::string>& extra = {}) {
    return testing::StartTestServer(archive_, extra, dir_->Sub("server.err"));
  }

  static TempDir* dir_;
  static std::string archive_;
};

TempDir* HostileClients::dir_ = nullptr;
std::string HostileClients::archive_;

// A well-behaved client that stays connected across the attacks.
void ExpectServes(client::Client& client) {
  EXPECT_EQ(client.Scans().scans.size(), 2u);
}

TEST_F(HostileClients, GarbageTruncatedOversizedAndNestedMessagesEndOnlyTheirConnection) {
  auto server = Start();
  client::Client bystander(server->address());
  ExpectServes(bystander);
  {
    SCOPED_TRACE("garbage: an HTTP request");
    RawSocket raw(server->address());
    ASSERT_TRUE(raw.connected());
    const std::string http = "GET / HTTP/1.1\r\nHost: localhost\r\n\r\n";
    raw.Write(http.data(), http.size());
    EXPECT_TRUE(raw.ClosedWithin(10));
    ExpectServes(bystander);
  }
  {
    SCOPED_TRACE("garbage: random bytes after a valid bootstrap");
    RawSocket raw(server->address());
    raw.Write(Bootstrap());
    std::vector<std::uint8_t> noise(4096);
    std::uint32_t x = 12345;
    for (auto& b : noise) {
      x = x * 1664525u + 1013904223u;
      b = static_cast<std::uint8_t>(x >> 24);
    }
    raw.Write(noise.data(), noise.size());
    EXPECT_TRUE(raw.ClosedWithin(10));
    ExpectServes(bystander);
  }
  {
    SCOPED_TRACE("a truncated frame: 100 words declared, 5 sent, then end of stream");
    RawSocket raw(server->address());
    const std::uint32_t header[2] = {0, 100};
    raw.Write(header, sizeof header);
    const std::uint64_t body[5] = {};
    raw.Write(body, sizeof body);
    raw.ShutdownWrite();
    EXPECT_TRUE(raw.ClosedWithin(10));
    ExpectServes(bystander);
  }
  {
    SCOPED_TRACE("an oversized message: refused from its header, before any body arrives");
    RawSocket raw(server->address());
    const std::uint32_t header[2] = {0, (1u << 20) / 8 + 1};  // one word past 1 MiB
    raw.Write(header, sizeof header);
    EXPECT_TRUE(raw.ClosedWithin(10));
    ExpectServes(bystander);
  }
  {
    SCOPED_TRACE("a deeply nested request");
    RawSocket raw(server->address());
    raw.Write(Bootstrap());
    raw.Write(NestedCall(100));
    EXPECT_TRUE(raw.ClosedWithin(10));
    ExpectServes(bystander);
  }
  {
    SCOPED_TRACE("a request nested within the limit is answered");
    RawSocket raw(server->address());
    raw.Write(Bootstrap());
    raw.Write(NestedCall(3));
    EXPECT_FALSE(raw.ClosedWithin(1));
    EXPECT_FALSE(raw.received.empty());  // the bootstrap's and the call's returns
  }
  client::Client newcomer(server->address());
  ExpectServes(newcomer);
  const client::ServerStats stats = bystander.Stats();
  EXPECT_EQ(stats.connections_aborted, 5u);
  EXPECT_EQ(server->Stop(SIGTERM), 0) << server->Stderr();
}

TEST_F(HostileClients, ClientsThatEndBetweenMessagesAreNeitherAbortedNorLogged) {
  auto server = testing::StartTestServer(archive_, {}, dir_->Sub("ended.err"));
  client::Client bystander(server->address());
  ExpectServes(bystander);
  {
    SCOPED_TRACE("a client that ends the usual way");
    client::Client leaving(server->address());
    ExpectServes(leaving);
  }
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE("a client that resets its connection after its answer came");
    RawSocket raw(server->address());
    raw.Write(Bootstrap());
    EXPECT_FALSE(raw.ClosedWithin(1));
    EXPECT_FALSE(raw.received.empty());
    raw.Reset();
  }
  ExpectServes(bystander);
  EXPECT_EQ(bystander.Stats().connections_aborted, 0u);
  EXPECT_EQ(server->Stop(SIGTERM), 0) << server->Stderr();
  EXPECT_EQ(server->Stderr().find("reset by peer"), std::string::npos) << server->Stderr();
  EXPECT_EQ(server->Stderr().find("a connection"), std::string::npos) << server->Stderr();
}

// A tile sink that never takes anything: its stream stays in progress until the stall timeout.
class StuckSink final : public wire::TileSink::Server {
 public:
  kj::Promise<void> put(PutContext) override { return kj::NEVER_DONE; }
  kj::Promise<void> done(DoneContext) override { return kj::NEVER_DONE; }
};

TEST_F(HostileClients, CallsPastTheConnectionsLimitAreOverloadedUntilOthersEnd) {
  auto server = Start({"--max-calls", "2", "--stall", "1", "--chunk", "4096"});
  capnp::EzRpcClient rpc(server->address());
  auto archive = rpc.getMain<wire::Archive>();
  auto& wait = rpc.getWaitScope();
  auto stream = [&] {
    auto request = archive.tilesRequest();
    request.initRequest().setScan("0");
    request.setSink(kj::heap<StuckSink>());
    return request.send();
  };
  auto first = stream();
  auto second = stream();
  // Let both calls reach the server and start streaming.
  kj::Promise<void> pause = rpc.getIoProvider().getTimer().afterDelay(300 * kj::MILLISECONDS);
  pause.wait(wait);
  try {
    archive.scansRequest().send().wait(wait);
    ADD_FAILURE() << "a third call on the connection was served";
  } catch (const kj::Exception& e) {
    EXPECT_EQ(e.getType(), kj::Exception::Type::OVERLOADED);
    EXPECT_NE(std::string(e.getDescription().cStr()).find("[overloaded]"), std::string::npos);
  }
  // The stalled streams end with an error after 1 s, and the connection is served again.
  for (auto* call : {&first, &second}) {
    try {
      call->wait(wait);
      ADD_FAILURE() << "a stalled stream completed";
    } catch (const kj::Exception& e) {
      EXPECT_NE(std::string(e.getDescription().cStr()).find("took nothing"), std::string::npos)
          << e.getDescription().cStr();
    }
  }
  EXPECT_EQ(archive.scansRequest().send().wait(wait).getScans().size(), 2u);
  EXPECT_EQ(server->Stop(SIGTERM), 0) << server->Stderr();
}

TEST_F(HostileClients, ConnectionsPastTheLimitAreOverloadedAndFreedOnesAreReused) {
  auto server = Start({"--max-connections", "2"});
  auto one = std::make_unique<client::Client>(server->address());
  client::Client two(server->address());
  ExpectServes(*one);
  ExpectServes(two);
  {
    client::Client three(server->address());
    try {
      three.Scans();
      ADD_FAILURE() << "a third connection was served";
    } catch (const client::Error& e) {
      EXPECT_EQ(e.code(), client::ErrorCode::kOverloaded) << e.what();
    }
  }
  one.reset();  // frees a connection
  bool served = false;
  for (int attempt = 0; attempt < 50 && !served; ++attempt) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    try {
      client::Client again(server->address());
      served = again.Scans().scans.size() == 2;
    } catch (const client::Error&) {
    }
  }
  EXPECT_TRUE(served);
  EXPECT_GE(two.Stats().connections_refused, 1u);
  EXPECT_EQ(server->Stop(SIGTERM), 0) << server->Stderr();
}

TEST_F(HostileClients, SigintAndSigtermStopTheServerCleanlyAndRemoveItsSocket) {
  for (const int signal : {SIGINT, SIGTERM}) {
    const std::string socket = dir_->Sub("s.sock");
    auto server = Start({"--listen", "unix:" + socket});
    EXPECT_EQ(server->address(), "unix:" + socket);
    client::Client c(server->address());
    ExpectServes(c);
    EXPECT_TRUE(std::filesystem::exists(socket));
    EXPECT_EQ(server->Stop(signal, 10), 0) << server->Stderr();
    EXPECT_FALSE(std::filesystem::exists(socket));
  }
}

TEST_F(HostileClients, AWritableServerOnAnOpenAddressNeedsAToken) {
  try {
    auto server = Start({"--listen", "0.0.0.0:0", "--writable"});
    ADD_FAILURE() << "started without a token";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("token"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace asbuilt
