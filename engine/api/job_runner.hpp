// Running a job for a client: visitor jobs (Writer.runVisitor) and jobs of the job table
// (Archive.runJob, Writer.runJob). Internal to the server library.
//
// Owns: the job's thread (a job runs for minutes, so it takes no worker), its progress sent to
// the client's ProgressSink about every 250 ms while it changes, and cancel: when the sink
// fails (the client is gone or stopped listening) or the call is dropped, the job's cancel flag
// is raised and the call ends once the job has stopped (its finished work committed, the
// archive lock released).
// Thread-safety: RunAsJob is called on the event loop thread; `body` runs on the job's thread.
#pragma once

#include <kj/async.h>
#include <kj/timer.h>

#include <atomic>
#include <functional>

#include "engine/api/asbuilt.capnp.h"
#include "engine/api/server_core.hpp"
#include "engine/jobs/job_progress.hpp"

namespace asbuilt::api {

// The work of a job: it polls `cancel`, reports its scans to `observer`, keeps its result where
// its caller reads it once the promise resolves, and returns why it failed.
using JobBody = std::function<Status(const std::atomic<bool>& cancel, const JobObserver& observer)>;

// Resolves when `body` has returned Ok; fails with its Status as "[code] message", or with the
// sink's error when the client stopped taking progress (after the job has stopped).
kj::Promise<void> RunAsJob(ServerCore& core, kj::Timer& timer, wire::ProgressSink::Client sink,
                           JobBody body);

}  // namespace asbuilt::api
