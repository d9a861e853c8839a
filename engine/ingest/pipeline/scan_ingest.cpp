#include "engine/ingest/pipeline/scan_ingest.hpp"

#include "engine/ingest/pipeline/binned_ingest.hpp"
#include "engine/ingest/pipeline/cloud_frame.hpp"
#include "engine/ingest/pipeline/lattice_ingest.hpp"

namespace asbuilt {

Result<ScanIngestResult> IngestScan(PointReader& reader, const ScanIngestSettings& settings,
                                    SourceProgress& progress, std::uint32_t scan_id,
                                    bool reserve_scan_id, TileWriter& writer,
                                    ProgressReporter* reporter, const std::atomic<bool>* cancel) {
  const CloudHeader& header = reader.header();
  // Structured scans keep their pose (an --origin would move the lattice's centre away from the
  // scanner that recorded it).
  const CloudFrame frame =
      CloudFrame::For(header, header.structured() ? std::nullopt : settings.origin);
  ScanInfo scan;
  scan.id = scan_id;
  scan.name = settings.scan_name;
  scan.source = progress.path;
  scan.tile_size = settings.tile_size;
  scan.has_colour = header.has_colour;
  scan.pose = frame.pose;
  scan.source_name = settings.source_name;
  scan.images = settings.images;
  scan.attributes = header.attributes.Describe();
  ScanWriterSettings writer_settings;
  writer_settings.scan_id = scan_id;
  writer_settings.reserve_scan_id = reserve_scan_id;
  writer_settings.index_in_file = settings.index_in_file;
  writer_settings.last_in_file = settings.last_in_file;
  writer_settings.resumable = settings.resumable;
  ScanWriter scan_writer(writer_settings, progress, writer);
  ScanJob job{reader, settings, frame, std::move(scan), scan_writer, reporter, cancel};
  Result<ScanIngestResult> result = header.structured() ? LatticeIngest(std::move(job)).Run()
                                                        : BinnedIngest(std::move(job)).Run();
  if (Status flushed = writer.Flush(); !flushed.ok()) return flushed;
  return result;
}

}  // namespace asbuilt
