// OpenFederatedScan: the read-only open every reading command does — the archive through its
// federation (engine/archive/archive_federation.hpp: the base and the shards of an unmerged
// --cluster job) and the store holding the scan asked for; and the refusal of a command that
// works on the base store alone while shards are unmerged.
//
// Owns: nothing but the pairing; the archive and the scan found in it travel together so the
// store pointer cannot outlive the stores it points into.
// Thread-safety: as FederatedArchive (immutable once opened).
#pragma once

#include <string>

#include "engine/archive/archive_federation.hpp"

namespace asbuilt::cli {

struct FederatedScan {
  FederatedArchive archive;
  // located.store is one of archive.stores(); they are held by unique_ptr, so moving this
  // struct keeps it valid.
  FederatedArchive::Located located;

  const TileStore& store() const { return *located.store; }
  const ScanInfo& scan() const { return located.scan; }
};

// The archive opened read-only through its federation.
Result<FederatedArchive> OpenFederatedReadOnly(const std::string& archive);

// The archive opened read-only and the scan of that id or name in it (kNotFound listing the
// scans when none matches).
Result<FederatedScan> OpenFederatedScan(const std::string& archive, const std::string& scan);

// For a command that reads and writes the base store alone (poses, layers, registration): Ok for
// an archive without shards; kUnsupported naming `asbuilt merge` and the shard count when
// `archive` holds unmerged shards of a --cluster job, whose scans the base store does not list
// (without it such a command answered "no scan 'X' in the archive (scans: none)" for scans that
// are there, or worked on the base's scans alone). Errors reading the catalogue name the file.
Status RequireMergedArchive(const std::string& archive, const std::string& command);

}  // namespace asbuilt::cli
