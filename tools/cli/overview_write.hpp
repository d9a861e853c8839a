// WriteScanOverviews: the stored overviews (engine/imaging/stored_overview.hpp) of some scans and
// kinds written into an archive — what `asbuilt ingest` does for every scan without a current
// reflectance overview (those it wrote; those of an ingest killed before its overviews, or of an
// older asbuilt) and `asbuilt tiles --overview` for the kinds asked.
//
// Owns: opening the archive writable under its lock (engine/run/archive_lock.hpp, job
// "overview"), one line on stderr per overview written unless quiet.
// Thread-safety: one call at a time per archive (the lock refuses a second writer).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/imaging/image_shading.hpp"
#include "storage/status.hpp"

namespace asbuilt::cli {

// kInvalidArgument when another job holds the archive; errors of WriteStoredOverview naming the
// scan and the kind. A scan without a web map (a camera's cloud: kUnsupported) is skipped
// and said.
// `missing_only`: only the overviews that are not there or not current (stored_overview.hpp), so
// a rerun after an ingest killed before its overviews stores them and nothing else.
Status WriteScanOverviews(const std::string& archive, const std::vector<std::uint32_t>& scans,
                          const std::vector<ImageKind>& kinds, unsigned threads,
                          std::uint64_t memory_bytes, bool quiet, bool missing_only = false);

}  // namespace asbuilt::cli
