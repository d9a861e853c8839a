// What the query server's calls share: the API's "[code] message" errors, the Answer a worker
// hands back, and running blocking work on a worker with the result delivered to the event loop.
// Internal to the server library (its .cpp files include it; it holds kj templates).
// Thread-safety: OnWorker is called on the event loop thread; the work runs on a worker.
#pragma once

#include <kj/async.h>
#include <kj/debug.h>

#include <atomic>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "engine/api/server_core.hpp"
#include "storage/status.hpp"

namespace asbuilt::api {

// ------------------------------------------------------------------ errors

inline std::string_view WireCode(StatusCode code) {
  switch (code) {
    case StatusCode::kOk:
      return "ok";
    case StatusCode::kInvalidArgument:
      return "invalidArgument";
    case StatusCode::kBadInput:
      return "badInput";
    case StatusCode::kNotFound:
      return "notFound";
    case StatusCode::kCorruption:
      return "corruption";
    case StatusCode::kIoError:
      return "ioError";
    case StatusCode::kUnsupported:
      return "unsupported";
    case StatusCode::kCancelled:
      return "cancelled";
    case StatusCode::kInternal:
      return "internal";
  }
  return "internal";
}

[[noreturn]] inline void Fail(kj::Exception::Type type, std::string_view code,
                              const std::string& message) {
  const std::string text = "[" + std::string(code) + "] " + message;
  kj::throwFatalException(kj::Exception(type, __FILE__, __LINE__, kj::heapString(text.c_str())));
}

[[noreturn]] inline void FailStatus(const Status& status) {
  Fail(kj::Exception::Type::FAILED, WireCode(status.code()), status.message());
}

// What a worker hands back: a value, or why there is none. `too_large` marks an answer over the
// per-call result limit (the API's own code, which Status has no word for).
template <typename T>
struct Answer {
  std::optional<T> value;
  Status status;
  bool too_large = false;

  Answer(T v) : value(std::move(v)) {}        // NOLINT: implicit by design
  Answer(Status s) : status(std::move(s)) {}  // NOLINT: implicit by design
  Answer(Result<T> r) {                       // NOLINT: implicit by design
    if (r.ok())
      value = std::move(r).value();
    else
      status = r.status();
  }
  static Answer TooLarge(std::string message) {
    Answer answer(Status::InvalidArgument(std::move(message)));
    answer.too_large = true;
    return answer;
  }
  // The value on the event loop thread, or the call's exception.
  T Take() {
    if (too_large) Fail(kj::Exception::Type::FAILED, "tooLarge", status.message());
    if (!value) FailStatus(status);
    return std::move(*value);
  }
};

inline std::string MiB(std::uint64_t bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f MiB", static_cast<double>(bytes) / (1 << 20));
  return text;
}

// ------------------------------------------------------------------ running on a worker

// Runs `work` on a worker thread; the promise resolves on the event loop with its answer.
// Dropping the promise (the call was cancelled) raises the flag `work` is given, and a task not
// started yet is skipped.
template <typename T>
kj::Promise<Answer<T>> OnWorker(ServerCore& core,
                                std::function<Answer<T>(const std::atomic<bool>& cancelled)> work) {
  auto paf = kj::newPromiseAndCrossThreadFulfiller<Answer<T>>();
  struct Pending {
    kj::Own<kj::CrossThreadPromiseFulfiller<Answer<T>>> fulfiller;
    std::atomic<bool> cancelled{false};
  };
  auto pending = std::make_shared<Pending>();
  pending->fulfiller = kj::mv(paf.fulfiller);
  core.pool.Submit([pending, work = std::move(work)](bool dropped) {
    if (dropped || pending->cancelled.load()) {
      pending->fulfiller->fulfill(Answer<T>(Status::Cancelled("the server is stopping")));
      return;
    }
    try {
      pending->fulfiller->fulfill(work(pending->cancelled));
    } catch (const std::exception& e) {
      pending->fulfiller->fulfill(Answer<T>(Status::Internal(e.what())));
    }
  });
  return paf.promise.attach(kj::defer([pending] { pending->cancelled.store(true); }));
}

}  // namespace asbuilt::api
