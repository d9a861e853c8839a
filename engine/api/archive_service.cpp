#include "engine/api/archive_service.hpp"

// Cap'n Proto's generated Server classes have a protected non-virtual destructor (they are
// destroyed through Capability::Server); GCC 12 also reports false maybe-uninitialized warnings
// when kj's Maybe moves a value holding a std::string (as GCC bug 105651 for -Wrestrict).
#pragma GCC diagnostic ignored "-Wnon-virtual-dtor"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include <capnp/message.h>
#include <kj/async.h>
#include <kj/debug.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <optional>

#include "engine/api/access.hpp"
#include "engine/api/asbuilt.capnp.h"
#include "engine/api/call_support.hpp"
#include "engine/api/job_runner.hpp"
#include "engine/api/model_calls.hpp"
#include "engine/api/render_calls.hpp"
#include "engine/api/tile_stream.hpp"
#include "engine/api/wire_convert.hpp"
#include "engine/archive/pose_history_json.hpp"
#include "index/tile_grid.hpp"
#include "storage/blob_codec.hpp"
#include "storage/tile_key.hpp"

namespace asbuilt::api {
namespace {

using kj::Exception;

// The budget of one call: the answer limit, a worker's memory, the server's threads.
CallBudget Budget(const ServerCore& core) {
  return {core.options.limits.max_result_bytes, core.call_memory, core.options.threads};
}

// ------------------------------------------------------------------ calls

// One call in progress: counted on its connection and in the server's stats.
class CallGuard {
 public:
  CallGuard(ServerCore& core, std::shared_ptr<ConnectionControl> control)
      : core_(core), control_(std::move(control)) {
    core_.counters.calls_in_flight.fetch_add(1);
  }
  ~CallGuard() {
    core_.counters.calls_in_flight.fetch_sub(1);
    control_->EndCall();
  }
  CallGuard(const CallGuard&) = delete;
  CallGuard& operator=(const CallGuard&) = delete;

 private:
  ServerCore& core_;
  std::shared_ptr<ConnectionControl> control_;
};

// What Archive and Writer share: admission of calls and the per-call bookkeeping.
class ServiceBase {
 public:
  ServiceBase(ServerCore& core, kj::Timer& timer, std::shared_ptr<ConnectionControl> control)
      : core_(core), timer_(timer), control_(std::move(control)) {}

 protected:
  // Admits a call: refused when the server stops or the connection has its limit of calls in
  // progress; a request that is not a tree within the nesting and traversal limits ends the
  // connection (it is hostile or broken).
  template <typename Params>
  kj::Own<CallGuard> Begin(Params params) {
    if (core_.stopping.load()) Fail(Exception::Type::DISCONNECTED, "cancelled", "server stopping");
    KJ_IF_MAYBE (error, kj::runCatchingExceptions([&] { (void)params.totalSize(); })) {
      core_.counters.calls_failed.fetch_add(1);
      const std::string reason = "the request breaks the message limits (nesting " +
                                 std::to_string(core_.options.limits.nesting_limit) +
                                 "): " + error->getDescription().cStr();
      control_->Abort(reason);
      Fail(Exception::Type::FAILED, "badInput", reason);
    }
    if (!control_->BeginCall()) {
      core_.counters.calls_failed.fetch_add(1);
      Fail(Exception::Type::OVERLOADED, "overloaded",
           "this connection has " + std::to_string(control_->max_calls()) +
               " calls in progress, the server's limit per connection");
    }
    return kj::heap<CallGuard>(core_, control_);
  }

  // Archive.runJob and Writer.runJob: a job of the table with progress and cancel. Only a
  // writer (`writer`) may run a job that writes; jobs that only read are bounded to as many at
  // once as there are workers, with a worker's share of the memory.
  template <typename Context>
  kj::Promise<void> RunJobCall(Context context, bool writer) {
    auto guard = Begin(context.getParams());
    auto query = ReadJobRequest(context.getParams().getRequest());
    if (!query.ok()) FailStatus(query.status());
    auto found = FindJob(core_.job_table, query->job);
    if (!found.ok()) FailStatus(found.status());
    const JobEntry& job = **found;
    if (job.writes && !writer)
      Fail(Exception::Type::FAILED, "permissionDenied",
           "job " + std::string(job.name) +
               " writes the archive: run it through a Writer (openWriter, on a server started "
               "with --writable)");
    if (!job.writes && core_.jobs.Running() >= core_.pool.threads())
      Fail(Exception::Type::OVERLOADED, "overloaded",
           std::to_string(core_.pool.threads()) + " jobs are running, the server's limit");
    // Checked here too, so that a bad request costs no thread.
    if (auto values = ParseParameters(job.parameters, query->parameters); !values.ok())
      FailStatus(values.status().WithContext("job " + std::string(job.name)));
    JobOptions options;
    options.scan = query->scan;
    options.threads = core_.options.threads;
    options.memory_bytes = job.writes ? JobMemory() : core_.call_memory;
    options.progress = ProgressMode::kNone;
    auto result = std::make_shared<JobResult>();
    auto placed = JobStore(job, options.scan);
    if (!placed.ok()) FailStatus(placed.status());
    TileStore& store = **placed;
    auto run = RunAsJob(
        core_, timer_, context.getParams().getProgress(),
        [&job, &store, options, texts = std::move(query->parameters), result](
            const std::atomic<bool>& cancel, const JobObserver& observer) -> Status {
          ASBUILT_ASSIGN_OR_RETURN(*result, RunJob(store, job, texts, options, &cancel, &observer));
          return Status::Ok();
        });
    const std::uint64_t max_bytes = core_.options.limits.max_result_bytes;
    return Track(run.then([context, result, max_bytes]() mutable {
      const std::uint64_t bytes = result->json.size() + result->summary.size();
      if (bytes > max_bytes)
        Fail(Exception::Type::FAILED, "tooLarge",
             "the job's result takes " + MiB(bytes) + ", over what one answer may hold (" +
                 MiB(max_bytes) + ")");
      auto out = context.getResults(capnp::MessageSize{bytes / 8 + 64, 0}).initResult();
      out.setJson(result->json);
      out.setSummary(result->summary);
    }),
                 kj::mv(guard));
  }

  // The store a job runs on: the base, or on an archive with unmerged shards the store holding
  // the scan of a job that only reads; a job that writes is refused there (RefuseLayerWrites).
  Result<TileStore*> JobStore(const JobEntry& job, const std::string& scan) const {
    const FederatedArchive& archive = core_.archive;
    if (archive.shards() == 0) return &core_.store;
    if (job.writes) {
      ASBUILT_RETURN_IF_ERROR(
          archive.RefuseLayerWrites(core_.options.archive, "job " + std::string(job.name)));
    }
    if (scan.empty())
      return Status::Unsupported("job " + std::string(job.name) + " over every scan of " +
                                 core_.options.archive +
                                 ", which holds unmerged shards: name a scan, or run `asbuilt "
                                 "merge` first");
    ASBUILT_ASSIGN_OR_RETURN(const FederatedArchive::Located found, archive.FindScan(scan));
    return archive.stores()[found.index].get();
  }

  // The memory of a job that writes (a visitor job, detection): half the server's budget.
  std::uint64_t JobMemory() const {
    return std::max<std::uint64_t>(core_.options.memory_bytes / 2, 64ull << 20);
  }

  kj::Promise<void> Track(kj::Promise<void> call, kj::Own<CallGuard> guard) {
    ServerCounters& counters = core_.counters;
    return call
        .then([&counters] { counters.calls_served.fetch_add(1); },
              [&counters](Exception&& error) {
                counters.calls_failed.fetch_add(1);
                kj::throwFatalException(kj::mv(error));
              })
        .attach(kj::mv(guard));
  }

  ServerCore& core_;
  kj::Timer& timer_;
  std::shared_ptr<ConnectionControl> control_;
};

class WriterService final : public wire::Writer::Server, private ServiceBase {
 public:
  using ServiceBase::ServiceBase;

  kj::Promise<void> runVisitor(RunVisitorContext context) override {
    auto guard = Begin(context.getParams());
    auto query = ReadVisitorRequest(context.getParams().getRequest());
    if (!query.ok()) FailStatus(query.status());
    auto made = MakeVisitor(core_.visitors, query->visitor, query->parameters);
    if (!made.ok()) FailStatus(made.status());
    if (auto refused =
            core_.archive.RefuseLayerWrites(core_.options.archive, "visitor " + query->visitor);
        !refused.ok())
      FailStatus(refused);
    std::shared_ptr<const Visitor> visitor(std::move(made).value());
    const std::string output = visitor->output();
    VisitorJobOptions options;
    options.scan = query->scan;
    options.threads = core_.options.threads;
    options.memory_bytes = JobMemory();
    auto report = std::make_shared<VisitorJobReport>();
    TileStore& store = core_.store;
    auto run =
        RunAsJob(core_, timer_, context.getParams().getProgress(),
                 [visitor, options, report, &store](const std::atomic<bool>& cancel,
                                                    const JobObserver& observer) -> Status {
                   ASBUILT_ASSIGN_OR_RETURN(
                       *report, RunVisitorJob(store, options, {visitor.get()}, &cancel, &observer));
                   return Status::Ok();
                 });
    return Track(run.then([context, output, report]() mutable {
      FillVisitorReport(
          *report, output,
          context.getResults().initScans(static_cast<unsigned>(report->scans.size())));
    }),
                 kj::mv(guard));
  }

  kj::Promise<void> runJob(RunJobContext context) override { return RunJobCall(context, true); }

  kj::Promise<void> editModel(EditModelContext context) override {
    auto guard = Begin(context.getParams());
    const auto text = context.getParams().getJson();
    ServerCore& core = core_;
    return Track(OnWorker<std::string>(core_,
                                       [&core, json = std::string(text.cStr(), text.size())](
                                           const std::atomic<bool>&) -> Answer<std::string> {
                                         return EditModel(core.store, core.options.archive,
                                                          core.model, json);
                                       })
                     .then([context](Answer<std::string>&& answer) mutable {
                       context.getResults().setJson(answer.Take());
                     }),
                 kj::mv(guard));
  }

  kj::Promise<void> undoModel(UndoModelContext context) override { return UndoRedo(context, true); }
  kj::Promise<void> redoModel(RedoModelContext context) override {
    return UndoRedo(context, false);
  }

 private:
  template <typename Context>
  kj::Promise<void> UndoRedo(Context context, bool undo) {
    auto guard = Begin(context.getParams());
    ServerCore& core = core_;
    return Track(OnWorker<std::string>(
                     core_,
                     [&core, undo](const std::atomic<bool>&) -> Answer<std::string> {
                       return UndoRedoModel(core.store, core.options.archive, core.model, undo);
                     })
                     .then([context](Answer<std::string>&& answer) mutable {
                       context.getResults().setJson(answer.Take());
                     }),
                 kj::mv(guard));
  }
};

// The version a model call reads: the head, or the one asked for.
std::optional<std::uint64_t> RequestedVersion(wire::ModelRequest::Reader request) {
  if (request.getAtHead()) return std::nullopt;
  return request.getVersion();
}

class ArchiveService final : public wire::Archive::Server, private ServiceBase {
 public:
  using ServiceBase::ServiceBase;

  kj::Promise<void> server(ServerContext context) override {
    auto guard = Begin(context.getParams());
    auto info = context.getResults().initInfo();
    info.setApiVersion(wire::API_VERSION);
    info.setServerVersion(core_.options.version);
    info.setFormatVersion(kFormatVersion);
    info.setBlobCodecVersion(kBlobCodecVersion);
    info.setWritable(core_.options.writable);
    info.setTokenRequired(!core_.options.token.empty());
    info.setArchive(core_.archive_name);
    const ServerLimits& l = core_.options.limits;
    auto limits = info.initLimits();
    limits.setMaxMessageBytes(l.max_message_bytes);
    limits.setNestingLimit(l.nesting_limit);
    limits.setMaxResultBytes(l.max_result_bytes);
    limits.setMaxCallsPerConnection(l.max_calls_per_connection);
    limits.setMaxConnections(l.max_connections);
    limits.setStreamChunkBytes(l.stream_chunk_bytes);
    limits.setStreamStallSeconds(l.stream_stall_seconds);
    return Track(kj::READY_NOW, kj::mv(guard));
  }

  kj::Promise<void> info(InfoContext context) override {
    auto guard = Begin(context.getParams());
    const FederatedArchive& archive = core_.archive;
    return Track(
        OnWorker<ArchiveSummary>(core_,
                                 [&archive](const std::atomic<bool>&) {
                                   // The base's and every shard's (one store: SummarizeArchive's).
                                   return Answer<ArchiveSummary>(SummarizeFederated(archive));
                                 })
            .then([context](Answer<ArchiveSummary>&& answer) mutable {
              FillSummary(answer.Take(), context.getResults().initSummary());
            }),
        kj::mv(guard));
  }

  kj::Promise<void> scans(ScansContext context) override {
    auto guard = Begin(context.getParams());
    struct Listing {
      std::uint64_t snapshot = 0;
      std::vector<ScanInfo> scans;
      std::vector<LayerInfo> layers;
    };
    const FederatedArchive& archive = core_.archive;
    return Track(
        OnWorker<Listing>(core_,
                          [&archive](const std::atomic<bool>&) -> Answer<Listing> {
                            Listing listing;
                            ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot,
                                                     archive.base().Snapshot());
                            listing.snapshot = snapshot.txn_id();
                            if (archive.shards() == 0) {  // all three from one snapshot
                              ASBUILT_ASSIGN_OR_RETURN(listing.scans, ReadScans(snapshot));
                              ASBUILT_ASSIGN_OR_RETURN(listing.layers, ReadLayers(snapshot));
                            } else {  // every store's, by id
                              ASBUILT_ASSIGN_OR_RETURN(listing.scans, archive.Scans());
                              ASBUILT_ASSIGN_OR_RETURN(listing.layers, archive.Layers());
                            }
                            return listing;
                          })
            .then([context](Answer<Listing>&& answer) mutable {
              const Listing listing = answer.Take();
              auto results = context.getResults();
              results.setSnapshot(listing.snapshot);
              auto scans = results.initScans(static_cast<unsigned>(listing.scans.size()));
              for (unsigned i = 0; i < listing.scans.size(); ++i)
                FillScan(listing.scans[i], scans[i]);
              auto layers = results.initLayers(static_cast<unsigned>(listing.layers.size()));
              for (unsigned i = 0; i < listing.layers.size(); ++i)
                FillLayer(listing.layers[i], layers[i]);
            }),
        kj::mv(guard));
  }

  kj::Promise<void> tiles(TilesContext context) override {
    auto guard = Begin(context.getParams());
    auto query = ReadTilesRequest(context.getParams().getRequest());
    if (!query.ok()) FailStatus(query.status());
    auto streamed =
        StreamTiles(core_, timer_, std::move(query).value(), context.getParams().getSink());
    context.releaseParams();
    return Track(streamed.then([context](StreamOutcome outcome) mutable {
      auto summary = context.getResults().initSummary();
      summary.setSnapshot(outcome.snapshot);
      summary.setScan(outcome.scan);
      summary.setLayer(outcome.layer);
      summary.setTiles(outcome.tiles);
      summary.setBytes(outcome.bytes);
    }),
                 kj::mv(guard));
  }

  kj::Promise<void> points(PointsContext context) override {
    auto guard = Begin(context.getParams());
    auto query = ReadPointsRequest(context.getParams().getRequest());
    if (!query.ok()) FailStatus(query.status());
    const std::uint64_t max_bytes = core_.options.limits.max_result_bytes;
    const std::uint64_t per_point = kQueryPointBytes + 3;
    if (query->limit > max_bytes / per_point)
      Fail(Exception::Type::FAILED, "tooLarge",
           "a limit of " + std::to_string(query->limit) +
               " points exceeds what one answer may "
               "hold (" +
               std::to_string(max_bytes / per_point) + " points in " + MiB(max_bytes) +
               "); lower the limit, raise the step, or query smaller boxes");
    const FederatedArchive& archive = core_.archive;
    return Track(
        OnWorker<PointQueryResult>(
            core_,
            [&archive, query = std::move(query).value()](const std::atomic<bool>& cancel) {
              return Answer<PointQueryResult>(
                  QueryPointsInBox(archive.StorePointers(), query, &cancel));
            })
            .then([context](Answer<PointQueryResult>&& answer) mutable {
              const PointQueryResult result = answer.Take();
              const std::uint64_t words = result.points() * 32 / 8 + 256;
              FillPoints(result, context.getResults(capnp::MessageSize{words, 0}).initResult());
            }),
        kj::mv(guard));
  }

  kj::Promise<void> mesh(MeshContext context) override {
    auto guard = Begin(context.getParams());
    auto query = ReadMeshRequest(context.getParams().getRequest());
    if (!query.ok()) FailStatus(query.status());
    const ServerCore& core = core_;
    return Track(
        OnWorker<StitchedMesh>(
            core_,
            [&core,
             query = std::move(query).value()](const std::atomic<bool>&) -> Answer<StitchedMesh> {
              ASBUILT_ASSIGN_OR_RETURN(const FederatedArchive::Located found,
                                       core.archive.FindScan(query.scan));
              const ScanInfo& scan = found.scan;
              if (query.region.rect) {
                const CellRect& r = *query.region.rect;
                if (r.column0 >= r.column1 || r.row0 >= r.row1 || r.column1 > scan.columns ||
                    r.row1 > scan.rows)
                  return Status::InvalidArgument(
                      "cells " + std::to_string(r.column0) + "," + std::to_string(r.row0) + "," +
                      std::to_string(r.column1) + "," + std::to_string(r.row1) +
                      " are not a non-empty rectangle of the " + std::to_string(scan.columns) +
                      " x " + std::to_string(scan.rows) + " grid");
              }
              ASBUILT_ASSIGN_OR_RETURN(
                  auto view, MeshView::Open(*found.store, scan, query.layer, core.call_memory / 2));
              // 12 bytes of indices a triangle, and about half a vertex (28 bytes) with it.
              const std::uint64_t max_triangles = core.options.limits.max_result_bytes / 32;
              auto mesh = CollectMesh(*view, query.region, query.frame, max_triangles);
              // The region is checked above: what CollectMesh refuses now is the size.
              if (!mesh.ok() && mesh.status().code() == StatusCode::kInvalidArgument)
                return Answer<StitchedMesh>::TooLarge(
                    mesh.status().message() + ", over what one answer may hold (" +
                    MiB(core.options.limits.max_result_bytes) + "); ask for a smaller region");
              // A fragmented mesh has more vertices a triangle than the estimate: the answer's
              // real size is checked too, so it is refused here as too large rather than by the
              // transport's message limit with a generic error.
              if (mesh.ok()) {
                const std::uint64_t bytes =
                    mesh->vertices.size() * 28 + mesh->triangles.size() * 12;
                if (bytes > core.options.limits.max_result_bytes)
                  return Answer<StitchedMesh>::TooLarge("the region's mesh takes " + MiB(bytes) +
                                                        ", over what one answer may hold (" +
                                                        MiB(core.options.limits.max_result_bytes) +
                                                        "); ask for a smaller region");
              }
              return Answer<StitchedMesh>(std::move(mesh));
            })
            .then([context](Answer<StitchedMesh>&& answer) mutable {
              const StitchedMesh mesh = answer.Take();
              const std::uint64_t words =
                  (mesh.vertices.size() * 28 + mesh.triangles.size() * 12) / 8 + 64;
              FillMesh(mesh, context.getResults(capnp::MessageSize{words, 0}).initMesh());
            }),
        kj::mv(guard));
  }

  kj::Promise<void> image(ImageContext context) override {
    auto guard = Begin(context.getParams());
    auto query = ReadImageRequest(context.getParams().getRequest());
    if (!query.ok()) FailStatus(query.status());
    const ServerCore& core = core_;
    return Track(
        OnWorker<RenderedImage>(
            core_,
            [&core,
             query = std::move(query).value()](const std::atomic<bool>&) -> Answer<RenderedImage> {
              bool too_large = false;
              auto image = ImageCall(core.archive, query, Budget(core), &too_large);
              if (too_large) return Answer<RenderedImage>::TooLarge(image.status().message());
              return Answer<RenderedImage>(std::move(image));
            })
            .then([context](Answer<RenderedImage>&& answer) mutable {
              const RenderedImage image = answer.Take();
              auto result =
                  context.getResults(capnp::MessageSize{image.png.size() / 8 + 64, 0}).initImage();
              result.setPng(capnp::Data::Reader(image.png.data(), image.png.size()));
              result.setWidth(image.size.width);
              result.setHeight(image.size.height);
            }),
        kj::mv(guard));
  }

  kj::Promise<void> view(ViewContext context) override {
    auto guard = Begin(context.getParams());
    auto query = ReadViewRequest(context.getParams().getRequest());
    if (!query.ok()) FailStatus(query.status());
    const ServerCore& core = core_;
    return Track(
        OnWorker<RenderedView>(core_,
                               [&core, query = std::move(query).value()](
                                   const std::atomic<bool>&) -> Answer<RenderedView> {
                                 bool too_large = false;
                                 auto view =
                                     ViewCall(core.archive, query, Budget(core), &too_large);
                                 if (too_large)
                                   return Answer<RenderedView>::TooLarge(view.status().message());
                                 return Answer<RenderedView>(std::move(view));
                               })
            .then([context](Answer<RenderedView>&& answer) mutable {
              const RenderedView view = answer.Take();
              const std::uint64_t words = (view.png.size() + view.pick_map.size()) / 8 + 64;
              auto result = context.getResults(capnp::MessageSize{words, 0}).initView();
              result.setPng(capnp::Data::Reader(view.png.data(), view.png.size()));
              result.setPickMap(capnp::Data::Reader(view.pick_map.data(), view.pick_map.size()));
              result.setWidth(view.width);
              result.setHeight(view.height);
              result.setYawDeg(view.yaw_deg);
              result.setPitchDeg(view.pitch_deg);
              result.setFovDeg(view.fov_deg);
              result.setPixelsWithPoint(view.pixels_with_point);
            }),
        kj::mv(guard));
  }

  kj::Promise<void> pick(PickContext context) override {
    auto guard = Begin(context.getParams());
    auto query = ReadPickRequest(context.getParams().getRequest());
    if (!query.ok()) FailStatus(query.status());
    const FederatedArchive& archive = core_.archive;
    return Track(OnWorker<PickResult>(core_,
                                      [&archive, query = std::move(query).value()](
                                          const std::atomic<bool>&) -> Answer<PickResult> {
                                        return Answer<PickResult>(PickCall(archive, query));
                                      })
                     .then([context](Answer<PickResult>&& answer) mutable {
                       FillPick(answer.Take(), context.getResults().initPick());
                     }),
                 kj::mv(guard));
  }

  kj::Promise<void> visitors(VisitorsContext context) override {
    auto guard = Begin(context.getParams());
    auto list = context.getResults().initVisitors(static_cast<unsigned>(core_.visitors.size()));
    for (unsigned i = 0; i < core_.visitors.size(); ++i)
      FillVisitorDescription(core_.visitors[i], list[i]);
    return Track(kj::READY_NOW, kj::mv(guard));
  }

  kj::Promise<void> jobs(JobsContext context) override {
    auto guard = Begin(context.getParams());
    auto list = context.getResults().initJobs(static_cast<unsigned>(core_.job_table.size()));
    for (unsigned i = 0; i < core_.job_table.size(); ++i)
      FillJobDescription(core_.job_table[i], list[i]);
    return Track(kj::READY_NOW, kj::mv(guard));
  }

  kj::Promise<void> runJob(RunJobContext context) override { return RunJobCall(context, false); }

  kj::Promise<void> model(ModelContext context) override {
    auto guard = Begin(context.getParams());
    const auto version = RequestedVersion(context.getParams().getRequest());
    const ServerCore& core = core_;
    return Track(
        OnWorker<std::string>(core_,
                              [&core, version](const std::atomic<bool>&) -> Answer<std::string> {
                                return ModelDocument(core.store, core.model, version);
                              })
            .then([context](Answer<std::string>&& answer) mutable {
              const std::string json = answer.Take();
              context.getResults(capnp::MessageSize{json.size() / 8 + 16, 0}).setJson(json);
            }),
        kj::mv(guard));
  }

  kj::Promise<void> modelHistory(ModelHistoryContext context) override {
    auto guard = Begin(context.getParams());
    const ServerCore& core = core_;
    return Track(
        OnWorker<std::string>(core_,
                              [&core](const std::atomic<bool>&) -> Answer<std::string> {
                                return HistoryDocument(core.store, core.model);
                              })
            .then([context](Answer<std::string>&& answer) mutable {
              const std::string json = answer.Take();
              context.getResults(capnp::MessageSize{json.size() / 8 + 16, 0}).setJson(json);
            }),
        kj::mv(guard));
  }

  kj::Promise<void> poseHistory(PoseHistoryContext context) override {
    auto guard = Begin(context.getParams());
    const auto params = context.getParams();
    const std::optional<std::uint32_t> scan =
        params.getOneScan() ? std::optional<std::uint32_t>(params.getScan()) : std::nullopt;
    const ServerCore& core = core_;
    return Track(
        OnWorker<std::string>(
            core_,
            [&core, scan](const std::atomic<bool>&) -> Answer<std::string> {
              ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, core.store.Snapshot());
              // The scan may lie in an unmerged shard; its poses' history is the base's.
              ASBUILT_ASSIGN_OR_RETURN(const std::vector<ScanInfo> scans, core.archive.Scans());
              return PoseHistoryJson(snapshot, scan, -1, &scans);  // as `pose history --json`
            })
            .then([context](Answer<std::string>&& answer) mutable {
              const std::string json = answer.Take();
              context.getResults(capnp::MessageSize{json.size() / 8 + 16, 0}).setJson(json);
            }),
        kj::mv(guard));
  }

  kj::Promise<void> modelMesh(ModelMeshContext context) override {
    auto guard = Begin(context.getParams());
    const auto request = context.getParams().getRequest();
    const auto version = RequestedVersion(request.getModel());
    std::vector<std::uint64_t> ids;
    for (const std::uint64_t id : request.getFeatures())
      ids.push_back(id);
    const double tolerance = request.getChordalTolerance();
    const ServerCore& core = core_;
    return Track(OnWorker<ModelMeshes>(
                     core_,
                     [&core, version, ids = std::move(ids),
                      tolerance](const std::atomic<bool>&) -> Answer<ModelMeshes> {
                       bool too_large = false;
                       auto meshes = MeshModel(core.store, core.model, version, ids, tolerance,
                                               core.options.limits.max_result_bytes, &too_large);
                       if (too_large)
                         return Answer<ModelMeshes>::TooLarge(meshes.status().message());
                       return Answer<ModelMeshes>(std::move(meshes));
                     })
                     .then([context](Answer<ModelMeshes>&& answer) mutable {
                       const ModelMeshes meshes = answer.Take();
                       std::uint64_t words = 16;
                       for (const FeatureMeshData& m : meshes.meshes)
                         words += (m.vertices.size() + m.triangles.size()) / 2 + 16;
                       auto results = context.getResults(capnp::MessageSize{words, 0});
                       results.setVersion(meshes.version);
                       auto list = results.initMeshes(static_cast<unsigned>(meshes.meshes.size()));
                       for (unsigned i = 0; i < meshes.meshes.size(); ++i) {
                         const FeatureMeshData& m = meshes.meshes[i];
                         list[i].setId(m.id);
                         list[i].setVertices(kj::arrayPtr(m.vertices.data(), m.vertices.size()));
                         list[i].setTriangles(kj::arrayPtr(m.triangles.data(), m.triangles.size()));
                         list[i].setSolidVolume(m.solid_volume);
                       }
                     }),
                 kj::mv(guard));
  }

  kj::Promise<void> openWriter(OpenWriterContext context) override {
    auto guard = Begin(context.getParams());
    if (!core_.options.writable)
      Fail(Exception::Type::FAILED, "permissionDenied",
           "this server is read-only (start it with --writable)");
    const auto token = context.getParams().getToken();
    if (!core_.options.token.empty() &&
        !TokensEqual(std::string_view(token.cStr(), token.size()), core_.options.token))
      Fail(Exception::Type::FAILED, "permissionDenied", "wrong token");
    context.getResults().setWriter(kj::heap<WriterService>(core_, timer_, control_));
    return Track(kj::READY_NOW, kj::mv(guard));
  }

  kj::Promise<void> stats(StatsContext context) override {
    auto guard = Begin(context.getParams());
    const ServerCounters& c = core_.counters;
    auto stats = context.getResults().initStats();
    stats.setConnections(c.connections.load());
    // This call itself is in flight; report the others.
    stats.setCallsInFlight(c.calls_in_flight.load() - 1);
    std::size_t readers = 0;
    for (const auto& store : core_.archive.stores())
      readers += store->ActiveReaders(::getpid());
    stats.setReaders(static_cast<std::uint32_t>(readers));
    stats.setBufferedBytes(c.buffered_bytes.load());
    stats.setCallsServed(c.calls_served.load());
    stats.setCallsFailed(c.calls_failed.load());
    stats.setConnectionsRefused(c.connections_refused.load());
    stats.setConnectionsAborted(c.connections_aborted.load());
    stats.setJobs(core_.jobs.Running());
    std::ifstream statm("/proc/self/statm");
    std::uint64_t pages = 0, resident = 0;
    if (statm >> pages >> resident)
      stats.setResidentBytes(resident * static_cast<std::uint64_t>(::sysconf(_SC_PAGESIZE)));
    return Track(kj::READY_NOW, kj::mv(guard));
  }
};

}  // namespace

capnp::Capability::Client MakeArchiveService(ServerCore& core, kj::Timer& timer,
                                             std::shared_ptr<ConnectionControl> control) {
  return kj::heap<ArchiveService>(core, timer, std::move(control));
}

}  // namespace asbuilt::api
