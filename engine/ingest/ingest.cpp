#include "engine/ingest/ingest.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <optional>

#include "engine/ingest/pipeline/ingest_ledger.hpp"
#include "engine/ingest/pipeline/source_ingest.hpp"
#include "engine/ingest/pipeline/source_replace.hpp"
#include "engine/ingest/sources/stdin_spill.hpp"
#include "engine/ingest/sources/text_source.hpp"
#include "engine/run/archive_lock.hpp"
#include "storage/tile_writer.hpp"

namespace asbuilt {
namespace {

Result<std::uint32_t> NextScanId(const TileStore& store) {
  ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store.Snapshot());
  return ReadNextScanId(snapshot);
}

struct FileIdentity {
  std::string path;
  std::uint64_t size = 0;
  std::int64_t mtime_ns = 0;
};

Result<FileIdentity> Identify(const std::string& file) {
  FileIdentity id;
  if (file == "-") {
    id.path = "-";
    return id;
  }
  std::error_code ec;
  const auto absolute = std::filesystem::absolute(file, ec).lexically_normal();
  id.path = ec ? file : absolute.string();
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) {
    if (errno == ENOENT) return Status::NotFound(file + ": no such file");
    return Status::IoError(file + ": " + std::strerror(errno));
  }
  id.size = static_cast<std::uint64_t>(st.st_size);
  id.mtime_ns = static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
  return id;
}

// "2026-12-19 04:22:44.123456789 UTC": how a changed file's mtime is shown.
std::string FormatMtime(std::int64_t ns) {
  std::int64_t whole = ns / 1000000000, fraction = ns % 1000000000;
  if (fraction < 0) {  // before 1970
    fraction += 1000000000;
    --whole;
  }
  const std::time_t seconds = static_cast<std::time_t>(whole);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char text[64];
  const std::size_t n = std::strftime(text, sizeof text, "%Y-%m-%d %H:%M:%S", &tm);
  std::snprintf(text + n, sizeof text - n, ".%09lld UTC", static_cast<long long>(fraction));
  return text;
}

// The refusal of a file whose size or mtime differs from its record's: what changed, and what
// --replace would do.
Status Changed(const std::string& file, const SourceProgress& recorded, const SourceProgress& now) {
  std::string what;
  if (recorded.size != now.size)
    what = "size " + std::to_string(recorded.size) + " -> " + std::to_string(now.size) + " bytes";
  if (recorded.mtime_ns != now.mtime_ns)
    what += (what.empty() ? "" : ", ") + std::string("modified ") + FormatMtime(recorded.mtime_ns) +
            " -> " + FormatMtime(now.mtime_ns);
  std::string scans;
  for (std::uint32_t id : recorded.scans)
    scans += (scans.empty() ? "" : ", ") + std::to_string(id);
  return Status::BadInput(
      file + ": changed since its " + (recorded.done ? "ingest" : "interrupted ingest") + " (" +
      what + "); " +
      (scans.empty() ? std::string("nothing of it is published")
                     : "its scan(s) " + scans + " stay as they are") +
      "; rerun with --replace to ingest it again (its scans keep their ids and names, their "
      "derived layers are deleted)");
}

// What the ledger says to do with `file` (ingest.hpp): skip it, resume it (`progress` then holds
// its record), or ingest it from the start (`progress` holds a replace's plan, if one). Standard
// input always starts afresh: a record of it was dropped at the start of the call.
enum class Start { kSkip, kResume, kFresh };
Result<Start> DecideStart(TileStore& store, const IngestOptions& options, const std::string& file,
                          const std::optional<SourceProgress>& recorded, SourceProgress& progress) {
  if (!recorded || file == "-") return Start::kFresh;
  const bool same = recorded->size == progress.size && recorded->mtime_ns == progress.mtime_ns;
  if (same && !recorded->done && !recorded->replacing.empty()) {
    // An interrupted --replace of this very file: it finishes, with or without --replace.
    progress = *recorded;
    if (progress.replace_cleared) return Start::kResume;
    ASBUILT_RETURN_IF_ERROR(ClearReplaced(store, progress));
    return Start::kFresh;
  }
  if (!options.replace) {
    if (!same) return Changed(file, *recorded, progress);
    if (recorded->done) return Start::kSkip;
    progress = *recorded;
    return Start::kResume;
  }
  ASBUILT_ASSIGN_OR_RETURN(progress, BeginReplace(store, *recorded, progress));
  ASBUILT_RETURN_IF_ERROR(ClearReplaced(store, progress));
  return Start::kFresh;
}

// Standard input's scans are "stdin-<n>": n goes on past the archive's earlier ones.
Result<std::uint32_t> StdinNameBase(const TileStore& store) {
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<ScanInfo> scans, ReadScans(store));
  std::uint32_t base = 0;
  for (const ScanInfo& scan : scans) {
    if (scan.name.size() <= 6 || scan.name.compare(0, 6, "stdin-") != 0) continue;
    std::uint32_t n = 0;
    const char* last = scan.name.data() + scan.name.size();
    const auto parsed = std::from_chars(scan.name.data() + 6, last, n);
    if (parsed.ec == std::errc() && parsed.ptr == last) base = std::max(base, n + 1);
  }
  return base;
}

// After a failed standard-input ingest: the scan it left half written goes (it cannot resume);
// a cancel says what stayed.
Status EndFailedStdin(TileStore& store, const Status& failure) {
  auto dropped = DropRecord(store, "-");
  if (!dropped.ok() || failure.code() != StatusCode::kCancelled) return failure;
  std::string kept;
  if (*dropped)
    for (std::uint32_t id : (*dropped)->scans)
      kept += (kept.empty() ? "" : ", ") + std::to_string(id);
  return Status::Cancelled(
      "-: interrupted; standard input cannot be resumed: " +
      (kept.empty() ? std::string("no scan of it was finished")
                    : "its finished scan(s) " + kept + " are kept") +
      ", the scan in progress was removed; ingest the rest of the input again");
}

// One file of the call, into `ingested`.
Status IngestFile(TileStore& store, const IngestOptions& options, double quantum,
                  const WriterOptions& writer_options, const std::string& file,
                  std::uint32_t& next_scan_id, const std::atomic<bool>* cancel,
                  IngestedFile& ingested) {
  ASBUILT_ASSIGN_OR_RETURN(const FileIdentity identity, Identify(file));
  ingested.path = identity.path;
  ASBUILT_ASSIGN_OR_RETURN(const auto recorded, ReadSourceProgress(store, identity.path));
  SourceProgress progress;
  progress.path = identity.path;
  progress.size = identity.size;
  progress.mtime_ns = identity.mtime_ns;
  ASBUILT_ASSIGN_OR_RETURN(const Start start,
                           DecideStart(store, options, file, recorded, progress));
  ingested.skipped = start == Start::kSkip;
  ingested.resumed = start == Start::kResume;
  if (ingested.skipped) return Status::Ok();

  // Standard input is sniffed in place: PTX streams straight from it (a simulator can pipe a
  // billion points with no text on disk); the point-cloud formats read their input twice, so
  // for them it is copied to a file first.
  SourceInput input;
  input.file = input.input = file;
  if (ingested.resumed) input.resumed = recorded;
  StdinSpill spill;
  std::optional<TextSource> stdin_source;
  std::string head;
  if (file == "-") {
    ASBUILT_ASSIGN_OR_RETURN(TextSource opened, TextSource::Open(file));
    stdin_source.emplace(std::move(opened));
    ASBUILT_ASSIGN_OR_RETURN(const std::string_view buffered, stdin_source->Peek(4096));
    head = std::string(buffered.substr(0, 4096));
  } else {
    ASBUILT_ASSIGN_OR_RETURN(head, ReadHead(file, file));
  }
  ASBUILT_ASSIGN_OR_RETURN(input.format, DetectFormat(head, file));
  if (stdin_source && input.format != InputFormat::kPtx) {
    ASBUILT_ASSIGN_OR_RETURN(const std::string_view buffered, stdin_source->Peek(0));
    ASBUILT_RETURN_IF_ERROR(spill.Copy(options.archive, buffered));
    stdin_source.reset();
    input.input = input.spill_path = spill.path();
  }
  if (stdin_source) input.stream = &*stdin_source;
  if (file == "-") {
    ASBUILT_ASSIGN_OR_RETURN(input.name_base, StdinNameBase(store));
    if (options.replace)
      ingested.notes.push_back("--replace does not apply to standard input: its scans are added");
  }
  const Status status = SourceIngest(store, options, quantum, writer_options, std::move(input),
                                     std::move(progress), next_scan_id, cancel)
                            .Run(ingested);
  if (file != "-") return status;
  // Standard input is never resumed or skipped: its record goes once it is done.
  if (!status.ok()) return EndFailedStdin(store, status);
  return ForgetSource(store, "-");
}

// Whether nothing was committed to `store`: no scan and no ledger record to resume from.
Result<bool> NothingCommitted(const TileStore& store) {
  ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store.Snapshot());
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<ScanInfo> scans, ReadScans(snapshot));
  if (!scans.empty()) return false;
  bool any = false;
  ASBUILT_RETURN_IF_ERROR(
      snapshot.ForEachUntil(Db::kLedger, {}, {}, [&](auto, auto) -> Result<ReadSnapshot::Walk> {
        any = true;
        return ReadSnapshot::Walk::kStop;
      }));
  return !any;
}

Result<IngestReport> IngestInto(const IngestOptions& options, const std::atomic<bool>* cancel);

}  // namespace

Result<IngestReport> Ingest(const IngestOptions& options, const std::atomic<bool>* cancel) {
  // An ingest that fails before it committed anything leaves no archive behind it made: a user
  // who mistyped a file name must not find an empty archive directory.
  std::error_code error;
  const bool existed = std::filesystem::exists(options.archive, error);
  Result<IngestReport> report = IngestInto(options, cancel);
  if (report.ok() || existed) return report;
  bool empty = false;
  {
    StoreOptions read;
    read.read_only = true;
    auto store = OpenArchive(options.archive, read);
    if (store.ok()) {
      auto nothing = NothingCommitted(*store.value());
      empty = nothing.ok() && nothing.value();
    }
  }
  if (empty) std::filesystem::remove_all(options.archive, error);
  return report;
}

namespace {

Result<IngestReport> IngestInto(const IngestOptions& options, const std::atomic<bool>* cancel) {
  StoreOptions store_options;
  store_options.create = true;
  ArchiveSettings settings;
  settings.quantum = options.quantum;
  settings.created_by = "asbuilt ingest";
  ASBUILT_ASSIGN_OR_RETURN(std::unique_ptr<TileStore> store,
                           OpenArchive(options.archive, store_options, settings));
  ASBUILT_ASSIGN_OR_RETURN(const ArchiveLock lock, ArchiveLock::Acquire(options.archive, "ingest"));
  {
    ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store->Snapshot());
    ASBUILT_ASSIGN_OR_RETURN(settings, ReadSettings(snapshot));
  }
  // Quantising divides coordinates below 1e9 m by the quantum into int64 (cloud_frame.cpp):
  // below 1e-9 m that leaves int64's range. The CLI refuses such a --quantum; an archive's
  // stored quantum is checked here as well.
  if (!(settings.quantum >= 1e-9 && settings.quantum <= 1.0))
    return Status::InvalidArgument(options.archive + ": quantum " +
                                   std::to_string(settings.quantum) + " m is outside [1e-9, 1] m");
  if (options.quantum_given && std::abs(settings.quantum - options.quantum) > 1e-15)
    return Status::InvalidArgument(options.archive + ": archive quantum is " +
                                   std::to_string(settings.quantum) + " m; --quantum " +
                                   std::to_string(options.quantum) + " differs");
  // A standard-input ingest killed before: its half-written scan goes, its finished ones stay.
  ASBUILT_RETURN_IF_ERROR(DropRecord(*store, "-").status());
  ASBUILT_ASSIGN_OR_RETURN(std::uint32_t next_scan_id, NextScanId(*store));

  WriterOptions writer_options;
  writer_options.queue_bytes = std::max<std::uint64_t>(options.memory_bytes / 8, 4u << 20);
  writer_options.max_txn_bytes = std::max<std::uint64_t>(options.memory_bytes / 16, 256u << 10);
  // Commit at least every 100 ms: an interrupted ingest then loses at most that much work.
  writer_options.max_txn_delay = std::chrono::milliseconds(100);
  IngestReport report;
  for (std::size_t i = 0; i < options.files.size(); ++i) {
    const std::string& file = options.files[i];
    if (i < options.first_scan_ids.size())
      next_scan_id = std::max(next_scan_id, options.first_scan_ids[i]);
    const auto started = std::chrono::steady_clock::now();
    IngestedFile ingested;
    ASBUILT_RETURN_IF_ERROR(IngestFile(*store, options, settings.quantum, writer_options, file,
                                       next_scan_id, cancel, ingested));
    if (!ingested.skipped)
      ingested.seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    report.files.push_back(std::move(ingested));
  }
  return report;
}

}  // namespace
}  // namespace asbuilt
