#include "engine/ingest/ingest.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <optional>

#include "engine/ingest/e57_reader.hpp"
#include "engine/ingest/ingest_ledger.hpp"
#include "engine/ingest/las_format.hpp"
#include "engine/ingest/pcd_format.hpp"
#include "engine/ingest/ply_format.hpp"
#include "engine/ingest/ptx_ingest.hpp"
#include "engine/ingest/text_numbers.hpp"
#include "engine/ingest/text_source.hpp"
#include "engine/ingest/unstructured_ingest.hpp"
#include "engine/ingest/xyz_format.hpp"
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

// Standard input copied to a file in the archive directory, so every format can read it twice
// and detection can look at its first bytes; removed when the ingest of it ends.
class StdinSpill {
 public:
  ~StdinSpill() {
    if (!path_.empty()) ::unlink(path_.c_str());
  }
  // Writes `already_read` (what detection buffered), then the rest of standard input.
  Status Copy(const std::string& archive, std::string_view already_read) {
    path_ = archive + "/ingest-stdin.spill";
    const int out = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
    if (out < 0) return Status::IoError(path_ + ": " + std::strerror(errno));
    std::vector<char> block(1u << 20);
    Status status;
    for (std::size_t done = 0; done < already_read.size() && status.ok();) {
      const ssize_t put = ::write(out, already_read.data() + done, already_read.size() - done);
      if (put < 0 && errno == EINTR) continue;
      if (put < 0)
        status = Status::IoError(path_ + ": " + std::strerror(errno));
      else
        done += static_cast<std::size_t>(put);
    }
    while (status.ok()) {
      const ssize_t got = ::read(0, block.data(), block.size());
      if (got < 0 && errno == EINTR) continue;
      if (got < 0) status = Status::IoError(std::string("standard input: ") + std::strerror(errno));
      if (got <= 0) break;
      for (ssize_t done = 0; done < got && status.ok();) {
        const ssize_t put = ::write(out, block.data() + done, static_cast<std::size_t>(got - done));
        if (put < 0 && errno == EINTR) continue;
        if (put < 0)
          status = Status::IoError(path_ + ": " + std::strerror(errno));
        else
          done += put;
      }
    }
    if (::close(out) != 0 && status.ok())
      status = Status::IoError(path_ + ": " + std::strerror(errno));
    return status;
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// The first bytes of a file, for DetectFormat.
Result<std::string> ReadHead(const std::string& path, const std::string& name) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) return Status::NotFound(name + ": no such file");
    return Status::IoError(name + ": cannot open: " + std::strerror(errno));
  }
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISDIR(st.st_mode)) {
    ::close(fd);
    return Status::BadInput(name + ": is a directory");
  }
  std::string head(4096, '\0');
  ssize_t got;
  do {
    got = ::pread(fd, head.data(), head.size(), 0);
  } while (got < 0 && errno == EINTR);
  const int error = errno;
  ::close(fd);
  if (got < 0) return Status::IoError(name + ": read: " + std::strerror(error));
  head.resize(static_cast<std::size_t>(got));
  return head;
}

// Messages about standard input name "-", not the spill file that holds it.
Status Renamed(const Status& status, const std::string& from, const std::string& to) {
  if (status.ok() || from.empty()) return status;
  std::string message = status.message();
  for (std::size_t at = message.find(from); at != std::string::npos;
       at = message.find(from, at + to.size()))
    message.replace(at, from.size(), to);
  return {status.code(), message};
}

bool IsNumericLine(std::string_view line, std::vector<std::string_view>& fields) {
  const char delimiter = line.find(',') != std::string_view::npos   ? ','
                         : line.find(';') != std::string_view::npos ? ';'
                                                                    : '\0';
  SplitFields(line, delimiter, fields);
  if (fields.size() < 3) return false;
  double value;
  return std::all_of(fields.begin(), fields.end(),
                     [&](std::string_view f) { return ParseNumber(f, value); });
}

}  // namespace

Result<InputFormat> DetectFormat(std::string_view head, const std::string& path) {
  if (head.starts_with("ASTM-E57")) return InputFormat::kE57;
  if (head.starts_with("LASF")) return InputFormat::kLas;
  if (head.starts_with("ply\n") || head.starts_with("ply\r\n")) return InputFormat::kPly;
  // Whole lines of the head (the last one only when the head is the whole file).
  std::vector<std::string_view> lines;
  for (std::size_t pos = 0; pos < head.size();) {
    const std::size_t end = head.find('\n', pos);
    if (end == std::string_view::npos) {
      if (head.size() < 4096) lines.push_back(head.substr(pos));
      break;
    }
    lines.push_back(head.substr(pos, end - pos));
    pos = end + 1;
  }
  for (std::string_view line : lines) {
    if (line.starts_with("# .PCD")) return InputFormat::kPcd;
    if (line.starts_with("#")) continue;
    if (line.starts_with("VERSION") || line.starts_with("FIELDS")) return InputFormat::kPcd;
    break;
  }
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
  // XYZ: the first data line has three or more numbers, after at most one line of names.
  {
    std::vector<std::string_view> fields;
    int seen = 0;
    for (std::string_view line : lines) {
      if (IsBlankOrComment(line)) continue;
      if (IsNumericLine(line, fields)) return InputFormat::kXyz;
      if (++seen == 2) break;
    }
  }
  if (std::all_of(head.begin(), head.end(),
                  [](char c) { return std::isspace(static_cast<unsigned char>(c)); }))
    return Status::BadInput(path + ": is empty");
  std::string shown;
  for (char c : head.substr(0, 16))
    shown += std::isprint(static_cast<unsigned char>(c)) ? c : '.';
  return Status::Unsupported(path + ": not a recognised scan format (begins with '" + shown +
                             "'); this build reads PTX, PLY, PCD, XYZ/TXT/CSV, E57 and LAS");
}

namespace {

std::string Quoted(const std::string& text) {
  return "'" + text + "'";
}

// The images of an E57 file that belong to `scan`: those naming its guid, and those naming no
// scan (or one the file lacks or skips for want of points), which go to `first`, the file's first
// scan with points.
std::vector<SourceImage> ImagesOf(const E57Document& document, std::size_t scan,
                                  std::size_t first) {
  std::vector<SourceImage> images;
  for (const E57Image& image : document.images) {
    std::size_t owner = first;
    for (std::size_t s = 0; s < document.scans.size(); ++s)
      if (!image.associated_scan_guid.empty() &&
          document.scans[s].guid == image.associated_scan_guid &&
          document.scans[s].record_count > 0)
        owner = s;
    if (owner != scan) continue;
    images.push_back({image.name, image.representation, image.encoding, image.width, image.height,
                      image.blob_bytes});
  }
  return images;
}

// One point-cloud file: PLY, PCD, XYZ or LAS (one scan "<stem>-0") or E57 (scan "<stem>-<i>" for
// its i-th data3D entry; entries without records are skipped). A scan is not resumed mid-way: an
// interrupted one (`resumed`, with the ledger record in `recorded`) starts over, after its
// partial tiles are deleted, under the same scan id; the scans of the file published before it
// stay. So the archive ends up as an uninterrupted ingest would have left it.
Status IngestCloudFile(TileStore& store, const IngestOptions& options,
                       const ArchiveSettings& settings, const std::string& file,
                       const std::string& input, const std::string& spill_path, InputFormat format,
                       const std::optional<SourceProgress>& recorded, bool resumed,
                       SourceProgress progress, const WriterOptions& writer_options,
                       std::uint32_t& next_scan_id, IngestedFile& ingested,
                       const std::atomic<bool>* cancel) {
  // The scans of the file, by index in the file.
  std::shared_ptr<const E57File> e57;
  std::vector<std::uint32_t> scans = {0};
  if (format == InputFormat::kE57) {
    auto opened =
        E57File::Open(input, file, std::max<std::uint64_t>(options.memory_bytes / 4, 1u << 20));
    if (!opened.ok()) return Renamed(opened.status(), spill_path, "-");
    e57 = std::move(opened).value();
    scans.clear();
    const auto& document = e57->document();
    for (std::uint32_t i = 0; i < document.scans.size(); ++i) {
      if (document.scans[i].record_count > 0) {
        scans.push_back(i);
        continue;
      }
      ingested.notes.push_back("E57 scan " + std::to_string(i) + " " +
                               Quoted(document.scans[i].name) + " holds no points: skipped");
    }
    if (scans.empty()) return Status::BadInput(file + ": holds no E57 scan with points");
  }

  std::size_t first = 0;  // position in `scans` where this run starts
  std::optional<std::uint32_t> resumed_id;
  if (resumed && recorded) {
    if (recorded->in_scan) {
      ASBUILT_RETURN_IF_ERROR(DeleteScanData(store, recorded->scan_id, false));
      resumed_id = recorded->scan_id;
    }
    // Scans are published in file order: the run goes on after the last one published.
    first = std::min(recorded->scans.size(), scans.size());
    SourceProgress fresh;
    fresh.path = progress.path;
    fresh.size = progress.size;
    fresh.mtime_ns = progress.mtime_ns;
    fresh.scans = recorded->scans;  // published before the interruption
    progress = std::move(fresh);
  }
  bool any_structured = false;
  for (std::size_t k = first; k < scans.size(); ++k) {
    const std::uint32_t index = scans[k];
    std::unique_ptr<PointReader> reader;
    {
      auto opened =
          format == InputFormat::kE57   ? E57File::OpenScan(e57, index)
          : format == InputFormat::kLas ? OpenLasReader(input, file, options.origin.has_value())
          : format == InputFormat::kPly ? OpenPlyReader(input, file)
          : format == InputFormat::kPcd ? OpenPcdReader(input, file, options.memory_bytes / 2)
                                        : OpenXyzReader(input, file);
      if (!opened.ok()) return Renamed(opened.status(), spill_path, "-");
      reader = std::move(opened).value();
    }
    std::uint32_t scan_id = next_scan_id;
    if (k == first && resumed_id) scan_id = *resumed_id;
    const bool reserve = scan_id >= next_scan_id;
    CloudIngestSettings cloud;
    cloud.quantum = settings.quantum;
    cloud.tile_size = options.tile_size;
    cloud.zstd_level = options.zstd_level;
    cloud.threads = options.threads;
    cloud.memory_bytes = options.memory_bytes;
    cloud.name = file;
    cloud.scan_name = Stem(file) + "-" + std::to_string(index);
    cloud.spill_dir = options.archive + "/ingest-spill";
    cloud.origin = options.origin;
    cloud.resolution = options.resolution_degrees * std::numbers::pi / 180.0;
    cloud.index_in_file = index;
    cloud.last_in_file = k + 1 == scans.size();
    if (e57) {
      cloud.source_name = e57->document().scans[index].name;
      cloud.images = ImagesOf(e57->document(), index, scans.front());
    }
    const std::uint64_t passes = reader->header().organized ? 1 : 2;
    ProgressReporter reporter("ingest " + cloud.scan_name, passes * reader->data_bytes(), "bytes",
                              options.progress, stderr, "points");
    TileWriter writer(store, writer_options);
    auto result =
        IngestPointCloud(*reader, cloud, progress, scan_id, reserve, writer, &reporter, cancel);
    reporter.Finish();
    next_scan_id = std::max(next_scan_id, scan_id + 1);
    if (!result.ok()) {
      if (result.status().code() == StatusCode::kBadInput) {
        // Never visible; remove the tiles of the bad scan, and the record when no scan of the
        // file was published before it.
        (void)writer.Flush();
        (void)DeleteScanData(store, scan_id, false);
        if (progress.scans.empty()) (void)ForgetSource(store, progress.path);
      }
      return Renamed(result.status(), spill_path, "-");
    }
    const ScanInfo& scan = result->scan;
    any_structured = any_structured || reader->header().indexed;
    if (e57) {
      std::string note = "scan " + std::to_string(scan.id) + " " + scan.name + ": E57 scan " +
                         Quoted(scan.source_name) + ", ";
      note += reader->header().indexed
                  ? "structured " + std::to_string(scan.columns) + " x " +
                        std::to_string(scan.rows) + ", lattice kept (" + result->placement + ")"
                  : "unstructured, binned around its pose";
      ingested.notes.push_back(note);
      for (const SourceImage& image : scan.images)
        ingested.notes.push_back("scan " + std::to_string(scan.id) + " " + scan.name + ": image " +
                                 Quoted(image.name) + ", " + image.representation + " " +
                                 std::to_string(image.width) + " x " +
                                 std::to_string(image.height) + " " + image.encoding + ", " +
                                 std::to_string(image.bytes) + " bytes (listed, not decoded)");
    }
    if (format == InputFormat::kLas) {
      const auto& p = scan.pose;
      char where[96];
      std::snprintf(where, sizeof where, "(%.4f, %.4f, %.4f)", p[3], p[7], p[11]);
      ingested.notes.push_back(
          options.origin ? std::string("points binned around --origin ") + where
                         : std::string("LAS has no scanner position: points binned around the "
                                       "centre of the header's bounding box ") +
                               where + "; --origin x,y,z chooses another");
    }
    if (result->dropped)
      ingested.notes.push_back("scan " + std::to_string(scan.id) + " " + scan.name + ": " +
                               std::to_string(result->dropped) + " point" +
                               (result->dropped == 1 ? "" : "s") +
                               " at the scanner's origin (no direction) dropped");
    ingested.scans.push_back(scan);
    ingested.points += result->points;
    ingested.clamped_intensity += result->clamped_intensity;
  }
  if (any_structured && options.origin)
    ingested.notes.push_back(
        "--origin applies to unstructured scans only; structured scans keep their pose");
  return Status::Ok();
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
  ArchiveLock lock;
  ASBUILT_RETURN_IF_ERROR(lock.Acquire(options.archive));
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

    // Standard input is sniffed in place: PTX streams straight from it (a simulator can pipe a
    // billion points with no text on disk); the point-cloud formats read their input twice, so
    // for them it is copied to a file first.
    StdinSpill spill;
    std::string input = file;
    std::optional<TextSource> stdin_source;
    std::string head;
    if (file == "-") {
      ASBUILT_ASSIGN_OR_RETURN(TextSource opened, TextSource::Open(file));
      stdin_source.emplace(std::move(opened));
      ASBUILT_ASSIGN_OR_RETURN(const std::string_view buffered, stdin_source->Peek(4096));
      head = std::string(buffered.substr(0, 4096));
    } else {
      ASBUILT_ASSIGN_OR_RETURN(head, ReadHead(input, file));
    }
    ASBUILT_ASSIGN_OR_RETURN(const InputFormat format, DetectFormat(head, file));
    if (file == "-" && format != InputFormat::kPtx) {
      ASBUILT_ASSIGN_OR_RETURN(const std::string_view buffered, stdin_source->Peek(0));
      ASBUILT_RETURN_IF_ERROR(spill.Copy(options.archive, buffered));
      stdin_source.reset();
      input = spill.path();
    }
    if (format != InputFormat::kPtx) {
      ASBUILT_RETURN_IF_ERROR(IngestCloudFile(*store, options, settings, file, input, spill.path(),
                                              format, recorded, ingested.resumed, progress,
                                              writer_options, next_scan_id, ingested, cancel));
      ingested.seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      report.files.push_back(std::move(ingested));
      continue;
    }
    if (!stdin_source) {
      ASBUILT_ASSIGN_OR_RETURN(TextSource opened, TextSource::Open(input));
      stdin_source.emplace(std::move(opened));
    }
    TextSource& source = *stdin_source;
    if (ingested.resumed) {
      ASBUILT_RETURN_IF_ERROR(source.Seek(progress.offset, progress.line));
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
    if (!result.ok()) result = Renamed(result.status(), spill.path(), "-");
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
