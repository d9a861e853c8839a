// Listen addresses, tokens and their comparison (engine/api/access.hpp).
#include "engine/api/access.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <thread>

#include "engine/api/server.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt::api {
namespace {

TEST(Access, LoopbackAndUnixSocketsAreLocalOtherHostsAreNot) {
  const auto loopback = ParseListenAddress("127.0.0.1:7411");
  ASSERT_TRUE(loopback.ok());
  EXPECT_TRUE(loopback->local);
  EXPECT_EQ(loopback->port, 7411);
  EXPECT_EQ(loopback->host, "127.0.0.1");
  EXPECT_TRUE(ParseListenAddress("127.1.2.3:0")->local);
  EXPECT_TRUE(ParseListenAddress("localhost:80")->local);
  EXPECT_TRUE(ParseListenAddress("[::1]:9")->local);
  const auto unix_socket = ParseListenAddress("unix:/tmp/a.sock");
  ASSERT_TRUE(unix_socket.ok());
  EXPECT_TRUE(unix_socket->unix_socket);
  EXPECT_TRUE(unix_socket->local);
  EXPECT_EQ(unix_socket->path, "/tmp/a.sock");
  EXPECT_FALSE(ParseListenAddress("0.0.0.0:7411")->local);
  EXPECT_FALSE(ParseListenAddress("*:7411")->local);
  EXPECT_FALSE(ParseListenAddress("192.168.1.5:7411")->local);
  EXPECT_FALSE(ParseListenAddress("127.example.com:7411")->local);
  EXPECT_FALSE(ParseListenAddress("[::]:7411")->local);
}

TEST(Access, MalformedAddressesAreRefusedWithTheReason) {
  for (const char* bad :
       {"", "7411", "host:", ":7411", "host:port", "host:70000", "::1:80", "[::1:80", "unix:"}) {
    const auto address = ParseListenAddress(bad);
    ASSERT_FALSE(address.ok()) << bad;
    EXPECT_EQ(address.status().code(), StatusCode::kInvalidArgument) << bad;
  }
}

TEST(Access, TokenFilesAreTrimmedAndMustBeLongEnough) {
  testing::TempDir dir;
  std::ofstream(dir.Sub("good")) << "0123456789abcdef-token\n";
  std::ofstream(dir.Sub("short")) << "short\n";
  std::ofstream(dir.Sub("control")) << "0123456789\x01"
                                       "abcdefgh\n";
  EXPECT_EQ(ReadTokenFile(dir.Sub("good")).value(), "0123456789abcdef-token");
  EXPECT_EQ(ReadTokenFile(dir.Sub("short")).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ReadTokenFile(dir.Sub("control")).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ReadTokenFile(dir.Sub("missing")).status().code(), StatusCode::kNotFound);
}

TEST(Access, TokensCompareEqualOnlyWhenIdentical) {
  EXPECT_TRUE(TokensEqual("0123456789abcdef", "0123456789abcdef"));
  EXPECT_FALSE(TokensEqual("0123456789abcdef", "0123456789abcdeF"));
  EXPECT_FALSE(TokensEqual("0123456789abcdef", "X123456789abcdef"));
  EXPECT_FALSE(TokensEqual("0123456789abcdef", "0123456789abcde"));
  EXPECT_FALSE(TokensEqual("0123456789abcde", "0123456789abcdef"));
  EXPECT_FALSE(TokensEqual("", "0"));
  EXPECT_TRUE(TokensEqual("", ""));
}

}  // namespace
}  // namespace asbuilt::api

namespace asbuilt::api {
namespace {

TEST(Workers, NoMoreThanTheCoresNorThanTheMemoryHoldsCallsInFlight) {
  ServerOptions options;
  options.memory_bytes = 64ull << 30;  // room for many calls
  const std::size_t cores = std::max(2u, std::thread::hardware_concurrency());
  EXPECT_EQ(WorkerCount(options), std::min<std::size_t>(32, cores));
  options.memory_bytes = 1;  // room for none: still two, so a slow call does not block all
  EXPECT_EQ(WorkerCount(options), 2u);
}

}  // namespace
}  // namespace asbuilt::api
