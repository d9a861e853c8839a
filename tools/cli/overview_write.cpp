#include "tools/cli/overview_write.hpp"

#include <cstdio>

#include "engine/imaging/stored_overview.hpp"
#include "engine/run/archive_lock.hpp"
#include "storage/archive_meta.hpp"

namespace asbuilt::cli {

Status WriteScanOverviews(const std::string& archive, const std::vector<std::uint32_t>& scans,
                          const std::vector<ImageKind>& kinds, unsigned threads,
                          std::uint64_t memory_bytes, bool quiet, bool missing_only) {
  if (scans.empty() || kinds.empty()) return Status::Ok();
  ASBUILT_ASSIGN_OR_RETURN(const ArchiveLock lock, ArchiveLock::Acquire(archive, "overview"));
  ASBUILT_ASSIGN_OR_RETURN(auto store, OpenArchive(archive, StoreOptions{}));
  ASBUILT_ASSIGN_OR_RETURN(const auto all, ReadScans(*store));
  // (ReadScans(store) closes its snapshot: the writes below may grow the map.)
  OverviewOptions options;
  options.threads = threads;
  options.memory_bytes = memory_bytes;
  for (const std::uint32_t id : scans) {
    const ScanInfo* scan = nullptr;
    for (const ScanInfo& s : all)
      if (s.id == id) scan = &s;
    if (scan == nullptr) return Status::NotFound("scan " + std::to_string(id) + " is gone");
    for (const ImageKind kind : kinds) {
      if (missing_only) {
        ASBUILT_ASSIGN_OR_RETURN(const auto current, StoredOverviewShading(*store, *scan, kind));
        if (current) continue;
      }
      auto written = WriteStoredOverview(*store, *scan, kind, options);
      if (!written.ok() && written.status().code() == StatusCode::kUnsupported) {
        // A camera's picture or a scan without angles: no web map, so no overview.
        if (!quiet)
          std::fprintf(stderr, "overview: scan %u %s: none (%s)\n", scan->id, scan->name.c_str(),
                       written.status().message().c_str());
        break;
      }
      if (!written.ok())
        return written.status().WithContext("the " + std::string(ImageKindName(kind)) +
                                            " overview of scan " + std::to_string(scan->id));
      if (!quiet)
        std::fprintf(stderr, "overview: scan %u %s %s: zoom 0..%d, %llu tiles, %.1f KiB\n",
                     scan->id, scan->name.c_str(), std::string(ImageKindName(kind)).c_str(),
                     written->max_zoom, static_cast<unsigned long long>(written->tiles),
                     static_cast<double>(written->bytes) / 1024);
    }
  }
  return Status::Ok();
}

}  // namespace asbuilt::cli
