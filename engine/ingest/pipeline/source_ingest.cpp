#include "engine/ingest/pipeline/source_ingest.hpp"

#include <cstdio>
#include <filesystem>
#include <numbers>

#include "engine/ingest/formats/e57_reader.hpp"
#include "engine/ingest/formats/las_format.hpp"
#include "engine/ingest/formats/pcd_format.hpp"
#include "engine/ingest/formats/ply_format.hpp"
#include "engine/ingest/formats/pts_format.hpp"
#include "engine/ingest/formats/ptx_reader.hpp"
#include "engine/ingest/formats/xyz_format.hpp"
#include "engine/ingest/pipeline/band_sink.hpp"
#include "engine/run/first_error.hpp"

namespace asbuilt {
namespace {

std::string Quoted(const std::string& text) {
  return "'" + text + "'";
}

// The images of an E57 file that belong to `scan`, by index in the document: those naming its
// guid, and those naming no scan (or one the file lacks or skips for want of points), which go to
// `first`, the file's first scan with points.
std::vector<std::size_t> ImagesOf(const E57Document& document, std::size_t scan,
                                  std::size_t first) {
  std::vector<std::size_t> images;
  for (std::size_t i = 0; i < document.images.size(); ++i) {
    const E57Image& image = document.images[i];
    std::size_t owner = first;
    for (std::size_t s = 0; s < document.scans.size(); ++s)
      if (!image.associated_scan_guid.empty() &&
          document.scans[s].guid == image.associated_scan_guid &&
          document.scans[s].record_count > 0)
        owner = s;
    if (owner == scan) images.push_back(i);
  }
  return images;
}

// What the archive records of an E57 image; `stored` when it has a blob to keep.
SourceImage Described(const E57Image& image) {
  SourceImage out;
  out.name = image.name;
  out.representation = image.representation;
  out.encoding = image.encoding;
  out.width = image.width;
  out.height = image.height;
  out.bytes = image.blob_bytes;
  out.guid = image.guid;
  out.associated_scan_guid = image.associated_scan_guid;
  out.pose = image.pose;
  out.parameters = image.parameters;
  out.stored = !image.encoding.empty();
  return out;
}

// What the report says about an E57 scan: how it was read, and its images.
void NoteE57Scan(const ScanIngestResult& result, bool indexed, IngestedFile& ingested) {
  const ScanInfo& scan = result.scan;
  const std::string prefix = "scan " + std::to_string(scan.id) + " " + scan.name + ": ";
  ingested.notes.push_back(prefix + "E57 scan " + Quoted(scan.source_name) + ", " +
                           (indexed ? "structured " + std::to_string(scan.columns) + " x " +
                                          std::to_string(scan.rows) + ", lattice kept (" +
                                          result.placement + ")"
                                    : std::string("unstructured, binned around its pose")));
  for (const SourceImage& image : scan.images)
    ingested.notes.push_back(prefix + "image " + Quoted(image.name) + ", " + image.representation +
                             " " + std::to_string(image.width) + " x " +
                             std::to_string(image.height) + " " + image.encoding + ", " +
                             std::to_string(image.bytes) + " bytes" +
                             (image.stored ? " (kept: asbuilt export-image)" : " (no blob)"));
}

// Where a LAS cloud, which has no scanner position, was binned around.
void NoteLasOrigin(const ScanInfo& scan, bool origin_given, IngestedFile& ingested) {
  const auto& p = scan.pose;
  char where[96];
  std::snprintf(where, sizeof where, "(%.4f, %.4f, %.4f)", p[3], p[7], p[11]);
  ingested.notes.push_back(origin_given
                               ? std::string("points binned around --origin ") + where
                               : std::string("LAS has no scanner position: points binned around "
                                             "the centre of the header's bounding box ") +
                                     where + "; --origin x,y,z chooses another");
}

}  // namespace

SourceIngest::SourceIngest(TileStore& store, const IngestOptions& options, double quantum,
                           const WriterOptions& writer_options, SourceInput input,
                           SourceProgress progress, std::uint32_t& next_scan_id,
                           const std::atomic<bool>* cancel)
    : store_(store),
      options_(options),
      quantum_(quantum),
      writer_options_(writer_options),
      input_(std::move(input)),
      progress_(std::move(progress)),
      plan_(progress_.replacing),
      next_scan_id_(next_scan_id),
      cancel_(cancel) {}

Status SourceIngest::Run(IngestedFile& ingested) {
  ASBUILT_RETURN_IF_ERROR(input_.format == InputFormat::kPtx ? RunPtx(ingested)
                                                             : RunCloud(ingested));
  NoteReplaced(ingested);
  return Status::Ok();
}

void SourceIngest::NoteReplaced(IngestedFile& ingested) const {
  for (std::size_t k = 0; k < plan_.size(); ++k)
    ingested.replaced.push_back(
        {plan_[k].id, plan_[k].name, plan_[k].layers, k < progress_.scans.size()});
}

std::uint32_t SourceIngest::NextScanId() const {
  const std::size_t rank = progress_.scans.size();
  return rank < plan_.size() ? plan_[rank].id : next_scan_id_;
}

std::string SourceIngest::Stem() const {
  if (input_.file == "-") return "stdin";
  return std::filesystem::path(input_.file).stem().string();
}

Status SourceIngest::Renamed(const Status& status) const {
  const std::string& from = input_.spill_path;
  if (status.ok() || from.empty()) return status;
  std::string message = status.message();
  for (std::size_t at = message.find(from); at != std::string::npos;
       at = message.find(from, at + 1))
    message.replace(at, from.size(), "-");
  return {status.code(), message};
}

ScanIngestSettings SourceIngest::SettingsFor(std::uint32_t index) const {
  ScanIngestSettings settings;
  settings.quantum = quantum_;
  settings.tile_size = options_.tile_size;
  settings.zstd_level = options_.zstd_level;
  settings.threads = options_.threads;
  settings.memory_bytes = options_.memory_bytes;
  settings.name = input_.file;
  const std::size_t rank = progress_.scans.size();
  settings.scan_name = rank < plan_.size() && !plan_[rank].name.empty()
                           ? plan_[rank].name
                           : Stem() + "-" + std::to_string(input_.name_base + index);
  settings.spill_dir = options_.archive + "/ingest-spill";
  settings.origin = options_.origin;
  settings.resolution = options_.resolution_degrees * std::numbers::pi / 180.0;
  settings.index_in_file = index;
  return settings;
}

Result<ScanIngestResult> SourceIngest::IngestOne(PointReader& reader,
                                                 const ScanIngestSettings& settings,
                                                 std::uint32_t scan_id, bool reserve,
                                                 TileWriter& writer, ProgressReporter* reporter) {
  // Image chunks an ingest that never published this id may have left (StoreImages wrote this
  // scan's own before): no query finds a scan's data before it is published.
  if (settings.images.empty() && !settings.resume)
    ASBUILT_RETURN_IF_ERROR(DeleteImageChunks(store_, scan_id));
  auto result =
      IngestScan(reader, settings, progress_, scan_id, reserve, writer, reporter, cancel_);
  next_scan_id_ = std::max(next_scan_id_, scan_id + 1);
  if (!result.ok() && result.status().code() == StatusCode::kBadInput)
    (void)CleanUpBadInput(writer);
  return result;
}

Status SourceIngest::CleanUpBadInput(TileWriter& writer) {
  // Never visible: remove the tiles of the scan the ledger says is in progress, and the record
  // when no scan of the file was published.
  (void)writer.Flush();
  ASBUILT_ASSIGN_OR_RETURN(const auto record, ReadSourceProgress(store_, progress_.path));
  if (record && record->in_scan)
    ASBUILT_RETURN_IF_ERROR(DeleteScanData(store_, record->scan_id, false));
  // A --replace keeps its plan, so that fixing the file and replacing again keeps the ids.
  if (!record || (record->scans.empty() && record->replacing.empty()))
    return ForgetSource(store_, progress_.path);
  return Status::Ok();
}

Status SourceIngest::RunPtx(IngestedFile& ingested) {
  std::optional<TextSource> opened;
  TextSource* source = input_.stream;
  if (!source) {
    ASBUILT_ASSIGN_OR_RETURN(TextSource text, TextSource::Open(input_.input));
    source = &opened.emplace(std::move(text));
  }
  if (input_.resumed) ASBUILT_RETURN_IF_ERROR(source->Seek(progress_.offset, progress_.line));
  ProgressReporter reporter("ingest " + Stem(), source->size_bytes(), "bytes", options_.progress,
                            stderr, "points");
  TileWriter writer(store_, writer_options_);
  const Status status = StreamPtx(*source, writer, reporter, ingested);
  reporter.Finish();
  if (status.code() != StatusCode::kCancelled) return status;
  return Status::Cancelled(source->path() + ": interrupted at line " +
                           std::to_string(progress_.line) +
                           "; finished bands are committed, rerun the same command to resume");
}

Status SourceIngest::StreamPtx(TextSource& source, TileWriter& writer, ProgressReporter& reporter,
                               IngestedFile& ingested) {
  PtxFile file(source, options_.tile_size);
  bool resume = input_.resumed && progress_.in_scan;
  for (std::uint32_t index = progress_.next_scan_index;; ++index) {
    if (CancelRequested(cancel_)) return ScanInterrupted(source.path());
    ScanIngestSettings settings = SettingsFor(index);
    settings.name = source.path();
    settings.last_in_file = false;  // a stream's scans are not known in advance
    std::unique_ptr<PointReader> reader;
    std::uint32_t scan_id = NextScanId();
    if (resume) {
      resume = false;
      reader = file.ResumeScan(progress_.header, progress_.next_column, progress_.scan_has_colour);
      settings.resume = ScanResume{progress_.next_column, progress_.stats, progress_.angles};
      scan_id = progress_.scan_id;
    } else {
      auto next = file.NextScan();
      if (!next.ok() && next.status().code() == StatusCode::kBadInput)
        (void)CleanUpBadInput(writer);
      ASBUILT_RETURN_IF_ERROR(next.status());
      if (!*next) break;
      reader = std::move(next).value();
    }
    settings.resumable = file.header();
    ASBUILT_ASSIGN_OR_RETURN(
        const ScanIngestResult result,
        IngestOne(*reader, settings, scan_id, !settings.resume && scan_id >= next_scan_id_, writer,
                  &reporter));
    ingested.scans.push_back(result.scan);
    ingested.points += result.points;
    ingested.clamped_intensity += result.clamped_intensity;
  }
  if (progress_.scans.empty()) {
    (void)CleanUpBadInput(writer);
    return Status::BadInput(source.path() + ": holds no PTX scan");
  }
  if (CancelRequested(cancel_)) return ScanInterrupted(source.path());
  ASBUILT_RETURN_IF_ERROR(
      CommitFileEnd(progress_, source.offset(), source.line_number() - 1, writer));
  return writer.Flush();
}

Status SourceIngest::ListCloudScans(std::vector<std::uint32_t>& scans, IngestedFile& ingested) {
  scans = {0};
  if (input_.format != InputFormat::kE57) return Status::Ok();
  auto opened = E57File::Open(input_.input, input_.file,
                              std::max<std::uint64_t>(options_.memory_bytes / 4, 1u << 20));
  if (!opened.ok()) return Renamed(opened.status());
  e57_ = std::move(opened).value();
  scans.clear();
  const auto& document = e57_->document();
  for (std::uint32_t i = 0; i < document.scans.size(); ++i) {
    if (document.scans[i].record_count > 0) {
      scans.push_back(i);
      continue;
    }
    ingested.notes.push_back("E57 scan " + std::to_string(i) + " " +
                             Quoted(document.scans[i].name) + " holds no points: skipped");
  }
  if (scans.empty()) return Status::BadInput(input_.file + ": holds no E57 scan with points");
  return Status::Ok();
}

Result<std::unique_ptr<PointReader>> SourceIngest::OpenCloudScan(std::uint32_t index) const {
  const std::string& path = input_.input;
  auto opened = input_.format == InputFormat::kE57 ? E57File::OpenScan(e57_, index)
                : input_.format == InputFormat::kLas
                    ? OpenLasReader(path, input_.file, options_.origin.has_value())
                : input_.format == InputFormat::kPly ? OpenPlyReader(path, input_.file)
                : input_.format == InputFormat::kPcd
                    ? OpenPcdReader(path, input_.file, options_.memory_bytes / 2)
                : input_.format == InputFormat::kPts ? OpenPtsReader(path, input_.file)
                                                     : OpenXyzReader(path, input_.file);
  if (!opened.ok()) return Renamed(opened.status());
  return opened;
}

Status SourceIngest::StoreImages(std::uint32_t scan_id, const std::vector<std::size_t>& images) {
  // Left by an ingest of this id that never published its scan.
  ASBUILT_RETURN_IF_ERROR(DeleteImageChunks(store_, scan_id));
  for (std::size_t k = 0; k < images.size(); ++k) {
    const E57Image& image = e57_->document().images[images[k]];
    if (image.encoding.empty()) continue;
    std::uint32_t chunk = 0;
    const Status read =
        e57_->ReadImage(image, kImageChunkBytes, [&](std::span<const std::uint8_t> bytes) {
          if (CancelRequested(cancel_)) return ScanInterrupted(input_.file);
          WriteBatch batch;
          PutImageChunk(batch, scan_id, static_cast<std::uint16_t>(k), chunk++, bytes);
          return store_.Apply(batch).status();
        });
    if (!read.ok()) {
      (void)DeleteImageChunks(store_, scan_id);
      return Renamed(read);
    }
  }
  return Status::Ok();
}

Status SourceIngest::RunCloud(IngestedFile& ingested) {
  std::vector<std::uint32_t> scans;  // the scans of the file, by index in the file
  ASBUILT_RETURN_IF_ERROR(ListCloudScans(scans, ingested));
  // Resumed: scans are published in file order, so the run goes on after the last one
  // published; the one in progress starts over under its id.
  std::size_t first = 0;
  std::optional<std::uint32_t> resumed_id;
  if (const auto& recorded = input_.resumed) {
    if (recorded->in_scan) {
      ASBUILT_RETURN_IF_ERROR(DeleteScanData(store_, recorded->scan_id, false));
      resumed_id = recorded->scan_id;
    }
    first = std::min(recorded->scans.size(), scans.size());
    SourceProgress fresh;
    fresh.path = progress_.path;
    fresh.size = progress_.size;
    fresh.mtime_ns = progress_.mtime_ns;
    fresh.scans = recorded->scans;  // published before the interruption
    fresh.replacing = recorded->replacing;
    fresh.replace_cleared = recorded->replace_cleared;
    progress_ = std::move(fresh);
  }
  bool any_indexed = false;
  for (std::size_t k = first; k < scans.size(); ++k) {
    const std::uint32_t index = scans[k];
    ASBUILT_ASSIGN_OR_RETURN(const std::unique_ptr<PointReader> reader, OpenCloudScan(index));
    const std::uint32_t scan_id = k == first && resumed_id ? *resumed_id : NextScanId();
    ScanIngestSettings settings = SettingsFor(index);
    settings.last_in_file = k + 1 == scans.size();
    if (e57_) {
      settings.source_name = e57_->document().scans[index].name;
      const std::vector<std::size_t> images = ImagesOf(e57_->document(), index, scans.front());
      for (const std::size_t i : images)
        settings.images.push_back(Described(e57_->document().images[i]));
      ASBUILT_RETURN_IF_ERROR(StoreImages(scan_id, images));
    }
    const CloudHeader& header = reader->header();
    const std::uint64_t passes = header.lattice == Lattice::kRowMajor ? 1 : 2;
    ProgressReporter reporter("ingest " + settings.scan_name, passes * reader->data_bytes(),
                              "bytes", options_.progress, stderr, "points");
    TileWriter writer(store_, writer_options_);
    auto result =
        IngestOne(*reader, settings, scan_id, scan_id >= next_scan_id_, writer, &reporter);
    reporter.Finish();
    if (!result.ok()) return Renamed(result.status());
    any_indexed = any_indexed || header.lattice == Lattice::kIndexed;
    NoteCloudScan(*result, header, ingested);
    for (std::string& note : reader->notes())
      ingested.notes.push_back("scan " + std::to_string(result->scan.id) + " " + result->scan.name +
                               ": " + std::move(note));
  }
  if (any_indexed && options_.origin)
    ingested.notes.push_back(
        "--origin applies to unstructured scans only; structured scans keep their pose");
  return Status::Ok();
}

void SourceIngest::NoteCloudScan(const ScanIngestResult& result, const CloudHeader& header,
                                 IngestedFile& ingested) const {
  if (e57_) NoteE57Scan(result, header.lattice == Lattice::kIndexed, ingested);
  if (input_.format == InputFormat::kLas)
    NoteLasOrigin(result.scan, options_.origin.has_value(), ingested);
  if (result.recentred) {
    char where[96];
    const auto& c = *result.recentred;
    std::snprintf(where, sizeof where, "(%.4f, %.4f, %.4f)", c[0], c[1], c[2]);
    ingested.notes.push_back("scan " + std::to_string(result.scan.id) + " " + result.scan.name +
                             ": its points lie far from 0,0,0 and no scanner position is known: "
                             "binned around the centre of their bounding box " +
                             where + "; --origin x,y,z chooses another");
  }
  if (!result.camera_note.empty())
    ingested.notes.push_back("scan " + std::to_string(result.scan.id) + " " + result.scan.name +
                             ": " + result.camera_note);
  if (result.dropped)
    ingested.notes.push_back("scan " + std::to_string(result.scan.id) + " " + result.scan.name +
                             ": " + std::to_string(result.dropped) + " point" +
                             (result.dropped == 1 ? "" : "s") +
                             " at the scanner's origin (no direction) dropped");
  for (const std::string& field : header.not_kept)
    ingested.notes.push_back("scan " + std::to_string(result.scan.id) + " " + result.scan.name +
                             ": not kept: " + field);
  ingested.scans.push_back(result.scan);
  ingested.points += result.points;
  ingested.clamped_intensity += result.clamped_intensity;
}

}  // namespace asbuilt
