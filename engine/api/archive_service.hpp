// The query API's bootstrap capability for one connection: the `Archive` and `Writer` interfaces
// of engine/api/asbuilt.capnp implemented over the engine. Internal to the server library.
//
// Owns: each call's checks (limits, read-only, token), running its blocking work on a worker
// (one snapshot per call), tile streams with back-pressure and a stall timeout, the visitor and
// job listings, visitor jobs and jobs (through engine/api/job_runner.hpp; jobs that write only
// for a Writer), and turning Status into the API's "[code] message" errors.
// Thread-safety: the capability lives on the event loop thread; workers only see plain data.
#pragma once

#include <capnp/capability.h>
#include <kj/timer.h>

#include <memory>

#include "engine/api/server_core.hpp"

namespace asbuilt::api {

capnp::Capability::Client MakeArchiveService(ServerCore& core, kj::Timer& timer,
                                             std::shared_ptr<ConnectionControl> control);

}  // namespace asbuilt::api
