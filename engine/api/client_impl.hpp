// Internal to the C++ client (client.cpp, client_model.cpp): the connection behind a Client,
// turning Cap'n Proto's exceptions into client::Error, and list copies out of messages.
// Thread-safety: as Client (one thread at a time).
#pragma once

#include <capnp/any.h>
#include <capnp/ez-rpc.h>
#include <kj/async.h>

#include <cstring>
#include <string>
#include <vector>

#include "engine/api/asbuilt.capnp.h"
#include "engine/api/client.hpp"

namespace asbuilt::client {

// "remote exception: [notFound] no scan 'x'" → (kNotFound, "no scan 'x'"); an exception without
// a code takes it from its kj type.
Error Translate(const kj::Exception& exception);

// A primitive list as a vector: one copy of its bytes when the list has the plain layout, element
// by element otherwise (a list the sender wrote in struct form, which Cap'n Proto allows).
template <typename T, typename List>
inline std::vector<T> ToVector(List list) {
  std::vector<T> out(list.size());
  const capnp::AnyList::Reader any(list);
  const auto bytes = any.getRawBytes();
  if (bytes.size() == out.size() * sizeof(T)) {
    if (!out.empty()) std::memcpy(out.data(), bytes.begin(), bytes.size());
  } else {
    for (unsigned i = 0; i < list.size(); ++i)
      out[i] = list[i];
  }
  return out;
}

inline std::string ToString(capnp::Text::Reader text) {
  return {text.cStr(), text.size()};
}

struct Client::Impl {
  Impl(const std::string& address, const ClientOptions& options)
      : rpc(address, 0, Options(options)), archive(rpc.getMain<wire::Archive>()) {}

  static capnp::ReaderOptions Options(const ClientOptions& options) {
    capnp::ReaderOptions reader;
    reader.traversalLimitInWords = options.max_message_bytes / sizeof(capnp::word);
    return reader;
  }

  // Runs `body` (which waits on the event loop), turning Cap'n Proto's exceptions into Errors.
  template <typename F>
  auto Call(F&& body) -> decltype(body()) {
    try {
      return body();
    } catch (const kj::Exception& exception) {
      throw Translate(exception);
    }
  }

  capnp::EzRpcClient rpc;
  wire::Archive::Client archive;
};

}  // namespace asbuilt::client
