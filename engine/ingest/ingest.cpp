#include "engine/ingest/ingest.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <optional>

#include "engine/ingest/pipeline/ingest_ledger.hpp"
#include "engine/ingest/pipeline/source_ingest.hpp"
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

// What the ledger says to do with `file`: skip it (finished earlier), resume it (`progress` then
// holds its record), or ingest it from the start — after dropping what a record of it describes
// when it is replaced, or was a stale record of standard input.
enum class Start { kSkip, kResume, kFresh };
Result<Start> DecideStart(TileStore& store, const IngestOptions& options, const std::string& file,
                          const std::optional<SourceProgress>& recorded, SourceProgress& progress) {
  if (!recorded) return Start::kFresh;
  const bool same_file =
      file != "-" && recorded->size == progress.size && recorded->mtime_ns == progress.mtime_ns;
  if (recorded->done && same_file && !options.replace) return Start::kSkip;
  if (!recorded->done && same_file && !options.replace) {
    progress = *recorded;
    return Start::kResume;
  }
  if (!recorded->done && file != "-" && !same_file && !options.replace)
    return Status::BadInput(file + ": changed since its interrupted ingest; rerun with --replace");
  for (std::uint32_t scan : recorded->scans)
    ASBUILT_RETURN_IF_ERROR(DeleteScanData(store, scan, true));
  if (!recorded->done && recorded->in_scan)
    ASBUILT_RETURN_IF_ERROR(DeleteScanData(store, recorded->scan_id, false));
  ASBUILT_RETURN_IF_ERROR(ForgetSource(store, progress.path));
  return Start::kFresh;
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
  return SourceIngest(store, options, quantum, writer_options, std::move(input),
                      std::move(progress), next_scan_id, cancel)
      .Run(ingested);
}

}  // namespace

Result<IngestReport> Ingest(const IngestOptions& options, const std::atomic<bool>* cancel) {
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
  ASBUILT_ASSIGN_OR_RETURN(std::uint32_t next_scan_id, NextScanId(*store));

  WriterOptions writer_options;
  writer_options.queue_bytes = std::max<std::uint64_t>(options.memory_bytes / 8, 4u << 20);
  writer_options.max_txn_bytes = std::max<std::uint64_t>(options.memory_bytes / 16, 256u << 10);
  // Commit at least every 100 ms: an interrupted ingest then loses at most that much work.
  writer_options.max_txn_delay = std::chrono::milliseconds(100);
  IngestReport report;
  for (const std::string& file : options.files) {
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

}  // namespace asbuilt
