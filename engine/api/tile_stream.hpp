// Tile streams of the query API: the tiles of a layer in a rectangle, read on a worker from one
// snapshot and sent to the client's TileSink in chunks as its flow-control window allows.
// Internal to the server library.
//
// Owns: the hand-over between the reading worker and the event loop (at most two chunks wait, so
// a slow receiver stops the reader instead of filling memory), the stall timeout (a receiver
// that takes nothing for stream_stall_seconds ends the stream, since the reader pins its
// snapshot), and the final TileSink.done() that confirms every put arrived.
// Thread-safety: StreamTiles is called on the event loop thread.
#pragma once

#include <kj/async.h>
#include <kj/timer.h>

#include <cstdint>

#include "engine/api/asbuilt.capnp.h"
#include "engine/api/server_core.hpp"
#include "engine/api/wire_convert.hpp"

namespace asbuilt::api {

struct StreamOutcome {
  std::uint64_t snapshot = 0;
  std::uint32_t scan = 0;
  std::uint16_t layer = 0;
  std::uint64_t tiles = 0, bytes = 0;
};

// Streams the tiles `query` asks for to `sink`; resolves with what was sent once the client has
// taken all of it. Dropping the promise cancels the stream (the worker stops at its next chunk
// and releases its snapshot).
kj::Promise<StreamOutcome> StreamTiles(ServerCore& core, kj::Timer& timer, TilesQuery query,
                                       wire::TileSink::Client sink);

}  // namespace asbuilt::api
