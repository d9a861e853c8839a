#include "engine/api/access.hpp"

#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <sstream>

namespace asbuilt::api {
namespace {

bool IsLoopbackHost(const std::string& host) {
  if (host == "localhost" || host == "::1") return true;
  // 127.0.0.0/8, written as dotted decimal.
  if (!host.starts_with("127.")) return false;
  int dots = 0;
  for (char c : host) {
    if (c == '.') {
      ++dots;
    } else if (c < '0' || c > '9') {
      return false;
    }
  }
  return dots == 3;
}

}  // namespace

Result<ListenAddress> ParseListenAddress(std::string_view text) {
  ListenAddress address;
  address.text = std::string(text);
  if (text.starts_with("unix:")) {
    address.unix_socket = true;
    address.path = std::string(text.substr(5));
    address.local = true;
    if (address.path.empty())
      return Status::InvalidArgument("listen address '" + address.text + "' names no socket path");
    return address;
  }
  const std::size_t colon = text.rfind(':');
  if (colon == std::string_view::npos || colon == 0 || colon + 1 == text.size())
    return Status::InvalidArgument("listen address '" + address.text +
                                   "' is not HOST:PORT or unix:PATH");
  std::string_view host = text.substr(0, colon);
  if (host.starts_with('[')) {
    if (!host.ends_with(']') || host.size() < 3)
      return Status::InvalidArgument("listen address '" + address.text +
                                     "': an IPv6 host goes in brackets, [::1]:PORT");
    host = host.substr(1, host.size() - 2);
  } else if (host.find(':') != std::string_view::npos) {
    return Status::InvalidArgument("listen address '" + address.text +
                                   "': an IPv6 host goes in brackets, [::1]:PORT");
  }
  const std::string_view port = text.substr(colon + 1);
  unsigned value = 0;
  const auto [end, error] = std::from_chars(port.data(), port.data() + port.size(), value);
  if (error != std::errc() || end != port.data() + port.size() || value > 65535)
    return Status::InvalidArgument("listen address '" + address.text + "': port '" +
                                   std::string(port) + "' is not 0..65535");
  address.host = std::string(host);
  address.port = static_cast<std::uint16_t>(value);
  address.local = IsLoopbackHost(address.host);
  return address;
}

Result<std::string> ReadTokenFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int error = errno;
    if (error == ENOENT) return Status::NotFound(path + ": no such token file");
    return Status::IoError(path + ": cannot read token file: " + std::strerror(error));
  }
  std::ostringstream content;
  content << in.rdbuf();
  std::string token = content.str();
  while (!token.empty() && (token.back() == '\n' || token.back() == '\r' || token.back() == ' ' ||
                            token.back() == '\t'))
    token.pop_back();
  for (char c : token)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      return Status::InvalidArgument(path + ": the token holds a control character");
  if (token.size() < kMinTokenBytes)
    return Status::InvalidArgument(path + ": the token is " + std::to_string(token.size()) +
                                   " bytes; at least " + std::to_string(kMinTokenBytes) +
                                   " are needed");
  return token;
}

bool TokensEqual(std::string_view a, std::string_view b) {
  // Every byte of the longer is looked at whatever the contents; only the lengths leak.
  const std::size_t n = a.size() > b.size() ? a.size() : b.size();
  unsigned char difference = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const unsigned char y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    difference = static_cast<unsigned char>(difference | (x ^ y));
  }
  // Keep the compiler from turning the loop into an early exit.
  volatile unsigned char result = difference;
  return result == 0;
}

}  // namespace asbuilt::api
