// The base surface `pick --surface FILE` intersects the ray with: read from what `fit --json`
// or `detect` wrote, so a fitted surface goes from one command to the next as a file, not as
// numbers copied by hand.
// Thread-safety: pure function (reads the file).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "engine/imaging/pick.hpp"
#include "storage/status.hpp"

namespace asbuilt::cli {

// `path` holds one fit (`asbuilt fit --json`: a surface at the top level) or a detection
// (`asbuilt detect -o`: scans, each with its primitives by id; `primitive` chooses one of the
// scan `scan_id`'s). The surface is in the scanner frame of the scan it was fitted on. kNotFound
// for a missing file; kBadInput naming the file for JSON that holds no such surface, for a
// detection without `primitive`, and for a sphere, cone or torus (pick meets planes and
// cylinders).
Result<BaseSurface> ReadSurfaceFile(const std::string& path, std::optional<std::uint32_t> primitive,
                                    std::uint32_t scan_id);

}  // namespace asbuilt::cli
