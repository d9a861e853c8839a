// An archive holding one synthetic PTX scan (tests/support/ptx_fixture.hpp), ingested at a given
// tile size, for tests and benchmarks that need a real archive of known content.
// Thread-safety: one owner.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "storage/archive_meta.hpp"
#include "storage/tile_store.hpp"
#include "tests/support/ptx_fixture.hpp"

namespace asbuilt::testing {

struct ScanArchive {
  std::string path;
  std::unique_ptr<TileStore> store;
  ScanInfo scan;
};

// Writes `spec` as `directory`/scan.ptx and ingests it into `directory`/archive at `tile_size`;
// the ingest's error otherwise.
Result<ScanArchive> MakeScanArchive(const std::string& directory, const PtxScanSpec& spec,
                                    std::uint32_t tile_size);

}  // namespace asbuilt::testing
