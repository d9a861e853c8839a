// Who may reach a query server and who may write through it.
//
// Owns: the listen-address forms (`HOST:PORT` over TCP, `unix:PATH`), deciding whether an address
// is local (loopback or a unix socket, reachable only from this machine), the token file, and the
// constant-time token comparison. The rule `asbuilt serve` enforces with them: writable on a
// non-local address only with a token.
// Thread-safety: pure functions.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "storage/status.hpp"

namespace asbuilt::api {

inline constexpr const char* kDefaultListen = "127.0.0.1:7411";
inline constexpr std::size_t kMinTokenBytes = 16;

struct ListenAddress {
  std::string text;  // as given, for kj's parseAddress: "127.0.0.1:7411", "unix:/run/a.sock"
  bool unix_socket = false;
  std::string path;  // unix socket path
  std::string host;  // TCP host ("127.0.0.1", "::1", "localhost", "0.0.0.0", ...)
  std::uint16_t port = 0;
  bool local = false;  // loopback or unix socket
};

// kInvalidArgument for anything but HOST:PORT ([V6]:PORT for IPv6) or unix:PATH.
Result<ListenAddress> ParseListenAddress(std::string_view text);

// The token: the file's content without trailing white space. kNotFound / kIoError for a file
// that cannot be read, kInvalidArgument for a token shorter than kMinTokenBytes or one with
// control characters.
Result<std::string> ReadTokenFile(const std::string& path);

// a == b in time that depends only on their lengths, not on where they differ.
bool TokensEqual(std::string_view a, std::string_view b);

}  // namespace asbuilt::api
