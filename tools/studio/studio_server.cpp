#include "tools/studio/studio_server.hpp"

// cpp-httplib (Debian libcpp-httplib-dev) stays inside this file.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wold-style-cast"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wpedantic"
#include <httplib.h>
#pragma GCC diagnostic pop
#include <malloc.h>
#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "algorithms/jobs/job_table.hpp"
#include "algorithms/visitor_table.hpp"
#include "engine/api/access.hpp"
#include "storage/archive_meta.hpp"
#include "tools/cli/model_api.hpp"
#include "tools/studio/studio_api.hpp"

namespace asbuilt::studio {
namespace {

std::string ErrorBody(const std::string& code, const std::string& message) {
  return nlohmann::json{{"error", "[" + code + "] " + message}}.dump();
}

bool IsWrite(const std::string& method) {
  return method == "POST" || method == "PUT" || method == "PATCH" || method == "DELETE";
}

// The Host names a page served from this loopback address arrives with.
std::vector<std::string> LoopbackHosts(std::uint16_t port) {
  const std::string p = ":" + std::to_string(port);
  return {"127.0.0.1" + p, "localhost" + p, "[::1]" + p};
}

// Who may call: the Host check, then the token of a write. Empty when allowed, else the answer.
struct Refusal {
  int status = 0;
  std::string body;
};

Refusal Admit(const httplib::Request& req, const StudioOptions& options, bool loopback,
              const std::vector<std::string>& hosts) {
  if (loopback) {
    const std::string host = req.get_header_value("Host");
    if (std::find(hosts.begin(), hosts.end(), host) == hosts.end())
      return {403, ErrorBody("permissionDenied", "Host '" + host +
                                                     "' is not this loopback server's name (" +
                                                     hosts.front() + ")")};
  }
  if (!req.path.starts_with("/api/") || !IsWrite(req.method)) return {};
  const std::string authorization = req.get_header_value("Authorization");
  if (!authorization.starts_with("Bearer ") || authorization.size() <= 7)
    return {401, ErrorBody("permissionDenied",
                           req.method + " " + req.path +
                               " writes the archive: it needs 'Authorization: Bearer TOKEN' "
                               "(the token of --token-file)")};
  if (!options.writable)
    return {403, ErrorBody("permissionDenied",
                           "this studio is read-only (start it with --writable --token-file F)")};
  if (!api::TokensEqual(std::string_view(authorization).substr(7), options.token))
    return {403, ErrorBody("permissionDenied", "wrong token")};
  return {};
}

// SIGINT and SIGTERM stop the server: blocked in every thread, awaited by one.
class StopOnSignal {
 public:
  explicit StopOnSignal(httplib::Server& server) {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set, &previous_);
    waiter_ = std::thread([this, set, &server] {
      int signal = 0;
      sigwait(&set, &signal);
      if (!done_.load()) server.stop();
    });
  }
  ~StopOnSignal() {
    done_.store(true);
    pthread_kill(waiter_.native_handle(), SIGTERM);
    waiter_.join();
    pthread_sigmask(SIG_SETMASK, &previous_, nullptr);
  }
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;

 private:
  sigset_t previous_{};
  std::atomic<bool> done_{false};
  std::thread waiter_;
};

// At most `max` calls in progress; as many more wait for a slot (a page asks for a dozen tiles at
// once: they queue), and past those a call is refused at once (a flood is cut).
class CallSlots {
 public:
  explicit CallSlots(std::uint32_t max) : max_(max) {}
  bool Acquire() {
    std::unique_lock lock(mutex_);
    if (running_ < max_) {
      ++running_;
      return true;
    }
    if (waiting_ >= max_) return false;
    ++waiting_;
    freed_.wait(lock, [this] { return running_ < max_; });
    --waiting_;
    ++running_;
    return true;
  }
  void Release() {
    {
      std::lock_guard lock(mutex_);
      --running_;
    }
    freed_.notify_one();
  }

 private:
  const std::uint32_t max_;
  std::mutex mutex_;
  std::condition_variable freed_;
  std::uint32_t running_ = 0, waiting_ = 0;
};

void AddSecurityHeaders(httplib::Response& res) {
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_header(
      "Content-Security-Policy",
      "default-src 'self'; img-src 'self' blob: data:; style-src 'self' 'unsafe-inline'");
  res.set_header("Cache-Control", "no-store");
}

}  // namespace

Status RunStudio(const StudioOptions& options,
                 const std::function<void(const std::string& address)>& on_listening) {
  ASBUILT_ASSIGN_OR_RETURN(const api::ListenAddress address,
                           api::ParseListenAddress(options.listen));
  if (address.unix_socket)
    return Status::InvalidArgument("--listen: the studio serves HTTP on HOST:PORT, not " +
                                   options.listen);
  if (options.writable && options.token.empty())
    return Status::InvalidArgument(
        "a writable studio needs --token-file: any page a browser on this machine opens may "
        "post to localhost");
  // Every tile and view decodes hundreds of tiles on the call's threads, whose glibc arenas gave
  // their memory back after each (heap trimming, madvise) and faulted it in again for the next:
  // a third of a coarse tile's time on a 100 M-point scan. The server keeps what it freed.
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_TOP_PAD, 64 << 20);
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  StoreOptions store_options;
  store_options.read_only = !options.writable;
  // The base (writable with --writable) and an unmerged --cluster job's shards (read-only).
  ASBUILT_ASSIGN_OR_RETURN(const FederatedArchive archive,
                           FederatedArchive::Open(options.archive, store_options));
  StudioApiOptions api_options;
  api_options.archive = options.archive;
  api_options.writable = options.writable;
  api_options.budget = options.budget;
  api_options.version = options.version;
  api_options.jobs = AlgorithmJobs();
  api_options.visitors = AlgorithmVisitors();
  api_options.job_memory_bytes = options.job_memory_bytes;
  api_options.cells_cache_bytes = options.cells_cache_bytes;
  StudioApi api(archive, api_options, cli::AlgorithmModelFunctions());

  httplib::Server server;
  // Calls in progress, calls waiting for a slot, and threads for refusals and the page's files.
  const std::uint32_t threads = 2 * options.max_calls + 4;
  server.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  server.set_payload_max_length(options.max_body_bytes);
  server.set_read_timeout(options.stall_seconds, 0);
  server.set_write_timeout(options.stall_seconds, 0);
  server.set_keep_alive_timeout(5);
  server.set_keep_alive_max_count(1000);
  // Small answers (a pick's JSON) go out at once: with Nagle's algorithm on a kept-alive
  // connection the body waited for the ACK of the headers, which the browser delays (40 ms).
  server.set_tcp_nodelay(true);

  std::vector<std::string> hosts;
  server.set_pre_routing_handler([&](const httplib::Request& req, httplib::Response& res) {
    // No compressed answers: Debian's cpp-httplib compresses text and JSON with Brotli at its
    // highest quality, which took 4.6 s for the page's 326 KB bundle (the PNGs are deflated
    // already). The request is the server's own, not a const object: dropping the header is safe.
    const_cast<httplib::Request&>(req).headers.erase("Accept-Encoding");
    AddSecurityHeaders(res);
    const Refusal refusal = Admit(req, options, address.local, hosts);
    if (refusal.status == 0) return httplib::Server::HandlerResponse::Unhandled;
    res.status = refusal.status;
    if (refusal.status == 401) res.set_header("WWW-Authenticate", "Bearer");
    res.set_content(refusal.body, "application/json");
    return httplib::Server::HandlerResponse::Handled;
  });
  CallSlots slots(options.max_calls);
  const auto serve_api = [&](const httplib::Request& req, httplib::Response& res) {
    if (!slots.Acquire()) {
      res.status = 503;
      res.set_header("Retry-After", "1");
      res.set_content(ErrorBody("overloaded", std::to_string(options.max_calls) +
                                                  " calls are in progress, the studio's limit "
                                                  "(--max-calls)"),
                      "application/json");
      return;
    }
    ApiRequest request{req.method, req.path, {}, req.body};
    for (const auto& [key, value] : req.params)
      request.query[key] = value;
    const ApiAnswer answer = api.Handle(request);
    slots.Release();
    res.status = answer.status;
    res.set_content(answer.body, answer.content_type.c_str());
  };
  const std::string api_pattern = R"(/api/.*)";
  server.Get(api_pattern, serve_api);
  server.Post(api_pattern, serve_api);
  server.Put(api_pattern, serve_api);
  server.Patch(api_pattern, serve_api);
  server.Delete(api_pattern, serve_api);
  if (!options.web_dir.empty() && std::filesystem::exists(options.web_dir))
    server.set_mount_point("/", options.web_dir);
  // Answers httplib makes itself (413 past the body limit, 400 for a request it cannot parse,
  // 404 for a file of the page that is not there) get a message too.
  server.set_error_handler([&](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return;
    std::string message = "request refused";
    if (res.status == 413)
      message = "the request body is over the studio's limit of " +
                std::to_string(options.max_body_bytes) + " bytes";
    else if (res.status == 400)
      message = "the request is malformed";
    else if (res.status == 404)
      message = "no file " + req.path +
                (std::filesystem::exists(options.web_dir + "/index.html")
                     ? std::string()
                     : " (the page is not built: run 'npm ci' in tools/studio/web and build)");
    res.set_content(ErrorBody(res.status == 404 ? "notFound" : "badInput", message),
                    "application/json");
  });

  const int port = address.port == 0
                       ? server.bind_to_any_port(address.host)
                       : (server.bind_to_port(address.host, address.port) ? address.port : -1);
  if (port < 0) return Status::IoError("cannot listen on " + options.listen);
  hosts = LoopbackHosts(static_cast<std::uint16_t>(port));
  const std::string host =
      address.host.find(':') != std::string::npos ? "[" + address.host + "]" : address.host;
  {
    StopOnSignal stop(server);
    on_listening(host + ":" + std::to_string(port));
    if (!server.listen_after_bind())
      return Status::IoError("the server on " + options.listen + " failed");
  }
  return Status::Ok();
}

}  // namespace asbuilt::studio
