#include "engine/ingest/ingest.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cstring>
#include <filesystem>

#include "engine/ingest/ingest_ledger.hpp"
#include "engine/ingest/ptx_ingest.hpp"
#include "engine/ingest/text_source.hpp"
#include "storage/tile_writer.hpp"

namespace asbuilt {
namespace {

class ArchiveLock {
 public:
  ~ArchiveLock() {
    if (fd_ >= 0) ::close(fd_);  // closing releases the flock
  }
  Status Acquire(const std::string& archive) {
    const std::string path = archive + "/ingest.lock";
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) return Status::IoError(path + ": " + std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0)
      return Status::InvalidArgument(archive + ": another ingest is writing to this archive");
    return Status::Ok();
  }

 private:
  int fd_ = -1;
};

std::span<const std::uint8_t> Bytes(std::string_view text) {
  return {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()};
}

Result<std::uint32_t> NextScanId(const TileStore& store) {
  ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store.Snapshot());
  std::uint32_t next = 0;
  ASBUILT_ASSIGN_OR_RETURN(auto stored, snapshot.Get(Db::kMeta, kNextScanIdKey));
  if (stored && stored->size() == 4)
    next = (std::uint32_t{(*stored)[0]} << 24) | (std::uint32_t{(*stored)[1]} << 16) |
           (std::uint32_t{(*stored)[2]} << 8) | (*stored)[3];
  ASBUILT_ASSIGN_OR_RETURN(auto scans, ReadScans(snapshot));
  for (const ScanInfo& scan : scans)
    next = std::max(next, scan.id + 1);
  return next;
}

Result<std::optional<SourceProgress>> ReadProgress(const TileStore& store,
                                                   const std::string& path) {
  ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store.Snapshot());
  ASBUILT_ASSIGN_OR_RETURN(auto blob, snapshot.Get(Db::kLedger, LedgerKey(path)));
  if (!blob) return std::optional<SourceProgress>();
  ASBUILT_ASSIGN_OR_RETURN(SourceProgress progress, DecodeSourceProgress(*blob));
  return std::optional<SourceProgress>(std::move(progress));
}

// Deletes every tile of `scan` (all layers), in batches, and optionally its meta record first
// (so a published scan disappears at once) and the ledger record of `path`.
Status DeleteScanData(TileStore& store, std::uint32_t scan, bool meta) {
  if (meta) {
    WriteBatch batch;
    DeleteScanRecord(batch, scan);
    ASBUILT_RETURN_IF_ERROR(store.Apply(batch).status());
  }
  const std::uint8_t prefix[4] = {
      static_cast<std::uint8_t>(scan >> 24), static_cast<std::uint8_t>(scan >> 16),
      static_cast<std::uint8_t>(scan >> 8), static_cast<std::uint8_t>(scan)};
  while (true) {
    std::vector<std::vector<std::uint8_t>> keys;
    {
      ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store.Snapshot());
      const Status listed = snapshot.ForEach(Db::kTiles, prefix, [&](auto key, auto) {
        keys.emplace_back(key.begin(), key.end());
        // Stop after a batch's worth; the next round starts over with what is left.
        return keys.size() < 20000 ? Status::Ok() : Status::Cancelled("batch full");
      });
      if (!listed.ok() && listed.code() != StatusCode::kCancelled) return listed;
    }
    if (keys.empty()) return Status::Ok();
    WriteBatch batch;
    for (const auto& key : keys)
      batch.Delete(Db::kTiles, key);
    ASBUILT_RETURN_IF_ERROR(store.Apply(batch).status());
  }
}

Status ForgetSource(TileStore& store, const std::string& path) {
  WriteBatch batch;
  batch.Delete(Db::kLedger, Bytes(LedgerKey(path)));
  return store.Apply(batch).status();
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

std::string Stem(const std::string& file) {
  if (file == "-") return "stdin";
  return std::filesystem::path(file).stem().string();
}

}  // namespace

Result<InputFormat> DetectFormat(std::string_view head, const std::string& path) {
  // PTX starts with two integer lines (columns, rows).
  std::size_t pos = 0;
  int integer_lines = 0;
  while (integer_lines < 2 && pos < head.size()) {
    const std::size_t end = head.find('\n', pos);
    std::string_view line =
        head.substr(pos, end == std::string_view::npos ? std::string_view::npos : end - pos);
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back())))
      line.remove_suffix(1);
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.front())))
      line.remove_prefix(1);
    if (line.empty() || !std::all_of(line.begin(), line.end(), [](char c) {
          return std::isdigit(static_cast<unsigned char>(c));
        }))
      break;
    ++integer_lines;
    if (end == std::string_view::npos) break;
    pos = end + 1;
  }
  if (integer_lines == 2) return InputFormat::kPtx;
  if (std::all_of(head.begin(), head.end(),
                  [](char c) { return std::isspace(static_cast<unsigned char>(c)); }))
    return Status::BadInput(path + ": is empty");
  std::string shown;
  for (char c : head.substr(0, 16))
    shown += std::isprint(static_cast<unsigned char>(c)) ? c : '.';
  return Status::Unsupported(path + ": not a recognised scan format (begins with '" + shown +
                             "'); this build reads PTX");
}

Result<IngestReport> Ingest(const IngestOptions& options, const std::atomic<bool>* cancel) {
  StoreOptions store_options;
  store_options.create = true;
  ArchiveSettings settings;
  settings.quantum = options.quantum;
  settings.created_by = "asbuilt ingest";
  ASBUILT_ASSIGN_OR_RETURN(std::unique_ptr<TileStore> store,
                           OpenArchive(options.archive, store_options, settings));
  ArchiveLock lock;
  ASBUILT_RETURN_IF_ERROR(lock.Acquire(options.archive));
  {
    ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store->Snapshot());
    ASBUILT_ASSIGN_OR_RETURN(settings, ReadSettings(snapshot));
  }
  if (options.quantum_given && std::abs(settings.quantum - options.quantum) > 1e-15)
    return Status::InvalidArgument(options.archive + ": archive quantum is " +
                                   std::to_string(settings.quantum) + " m; --quantum " +
                                   std::to_string(options.quantum) + " differs");
  ASBUILT_ASSIGN_OR_RETURN(std::uint32_t next_scan_id, NextScanId(*store));

  IngestReport report;
  WriterOptions writer_options;
  writer_options.queue_bytes = std::max<std::uint64_t>(options.memory_bytes / 8, 4u << 20);
  writer_options.max_txn_bytes = std::max<std::uint64_t>(options.memory_bytes / 16, 256u << 10);
  // Commit at least every 100 ms: an interrupted ingest then loses at most that much work.
  writer_options.max_txn_delay = std::chrono::milliseconds(100);
  for (const std::string& file : options.files) {
    const auto started = std::chrono::steady_clock::now();
    IngestedFile ingested;
    ASBUILT_ASSIGN_OR_RETURN(FileIdentity identity, Identify(file));
    ingested.path = identity.path;
    ASBUILT_ASSIGN_OR_RETURN(auto recorded, ReadProgress(*store, identity.path));
    SourceProgress progress;
    progress.path = identity.path;
    progress.size = identity.size;
    progress.mtime_ns = identity.mtime_ns;
    if (recorded) {
      const bool same_file =
          file != "-" && recorded->size == identity.size && recorded->mtime_ns == identity.mtime_ns;
      if (recorded->done && same_file && !options.replace) {
        ingested.skipped = true;
        report.files.push_back(std::move(ingested));
        continue;
      }
      if (!recorded->done && same_file && !options.replace) {
        progress = *recorded;
        ingested.resumed = true;
      } else if (!recorded->done && file != "-" && !same_file && !options.replace) {
        return Status::BadInput(file +
                                ": changed since its interrupted ingest; rerun with --replace");
      } else {
        // Replace (or a stale record of standard input): drop what the record describes.
        for (std::uint32_t scan : recorded->scans)
          ASBUILT_RETURN_IF_ERROR(DeleteScanData(*store, scan, true));
        if (!recorded->done && recorded->in_scan)
          ASBUILT_RETURN_IF_ERROR(DeleteScanData(*store, recorded->scan_id, false));
        ASBUILT_RETURN_IF_ERROR(ForgetSource(*store, identity.path));
      }
    }

    ASBUILT_ASSIGN_OR_RETURN(TextSource source, TextSource::Open(file));
    if (ingested.resumed) {
      ASBUILT_RETURN_IF_ERROR(source.Seek(progress.offset, progress.line));
    } else {
      std::string_view head;
      Status read_status;
      // Peek at the first lines by reading them and starting over (files only; stdin is PTX).
      if (source.seekable()) {
        std::string first;
        for (int i = 0; i < 2 && source.NextLine(head, &read_status); ++i)
          first.append(head).push_back('\n');
        ASBUILT_RETURN_IF_ERROR(read_status);
        ASBUILT_RETURN_IF_ERROR(DetectFormat(first, file).status());
        ASBUILT_RETURN_IF_ERROR(source.Seek(0, 0));
      }
    }

    PtxIngestSettings ptx;
    ptx.quantum = settings.quantum;
    ptx.tile_size = options.tile_size;
    ptx.zstd_level = options.zstd_level;
    ptx.threads = options.threads;
    ptx.memory_bytes = options.memory_bytes;
    ptx.scan_name_stem = Stem(file);
    ProgressReporter reporter("ingest " + Stem(file), source.size_bytes(), "bytes",
                              options.progress, stderr, "points");
    TileWriter writer(*store, writer_options);
    auto result = IngestPtx(source, progress, ptx, next_scan_id, writer, &reporter, cancel);
    reporter.Finish();
    if (!result.ok()) {
      if (result.status().code() == StatusCode::kBadInput) {
        // The bad file's unfinished scan was never visible; remove its tiles and its record so
        // the archive holds exactly the scans committed before.
        (void)writer.Flush();
        auto now = ReadProgress(*store, identity.path);
        if (now.ok() && *now && (*now)->in_scan)
          (void)DeleteScanData(*store, (*now)->scan_id, false);
        if (now.ok() && *now && (*now)->scans.empty()) (void)ForgetSource(*store, identity.path);
      }
      return result.status();
    }
    ingested.scans = std::move(result->scans);
    ingested.points = result->points;
    ingested.clamped_intensity = result->clamped_intensity;
    ingested.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    report.files.push_back(std::move(ingested));
  }
  return report;
}

}  // namespace asbuilt
