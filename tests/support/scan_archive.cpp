#include "tests/support/scan_archive.hpp"

#include "engine/ingest/ingest.hpp"

namespace asbuilt::testing {

Result<ScanArchive> MakeScanArchive(const std::string& directory, const PtxScanSpec& spec,
                                    std::uint32_t tile_size) {
  const std::string ptx = directory + "/scan.ptx";
  WritePtxFile(ptx, {spec});
  IngestOptions options;
  options.archive = directory + "/archive";
  options.files = {ptx};
  options.tile_size = tile_size;
  options.progress = ProgressMode::kNone;
  options.memory_bytes = 64u << 20;
  ScanArchive archive;
  archive.path = options.archive;
  ASBUILT_RETURN_IF_ERROR(Ingest(options, nullptr).status());
  ASBUILT_ASSIGN_OR_RETURN(archive.store, OpenArchive(options.archive, {}));
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<ScanInfo> scans, ReadScans(*archive.store));
  if (scans.empty()) return Status::Internal(options.archive + ": the ingest made no scan");
  archive.scan = scans[0];
  return archive;
}

}  // namespace asbuilt::testing
