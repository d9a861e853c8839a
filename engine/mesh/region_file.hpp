// Region files: the vertex set of a grown region (`asbuilt fit --save-region`), read back by
// `asbuilt export-mesh --region` to write the region's mesh.
//
// Owns: the file format — "ASBREG01", the scan id (u32), the vertex count (u64), then per vertex
// tile row (u16), tile column (u16) and id (u32), little-endian — and its reader, which treats the
// file as untrusted (size checked against the count before anything is allocated).
// Thread-safety: pure functions.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/mesh/mesh_view.hpp"

namespace asbuilt {

struct RegionFile {
  std::uint32_t scan = 0;
  std::vector<VertexHandle> vertices;
};

// kIoError naming the file when it cannot be written.
Status WriteRegionFile(const std::string& path, const RegionFile& region);
// kNotFound for a missing file; kBadInput naming the file and byte offset for a wrong magic, a
// count that disagrees with the size, or a truncated file.
Result<RegionFile> ReadRegionFile(const std::string& path);

}  // namespace asbuilt
