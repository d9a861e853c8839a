// PCD (Point Cloud Library) v0.7 point input: DATA ascii, binary and binary_compressed.
//
// Header: FIELDS / SIZE / TYPE / COUNT describe each point's fields (sizes 1, 2, 4, 8; types
// I, U, F; COUNT defaults to 1), WIDTH × HEIGHT the lattice (HEIGHT > 1: an organized cloud,
// row-major), VIEWPOINT "tx ty tz qw qx qy qz" the sensor pose, POINTS the count (= WIDTH ×
// HEIGHT), DATA the encoding, last. Used fields: x y z, intensity, rgb or rgba (a packed 32-bit
// 0x00RRGGBB, stored as F or U); others are read past. A point whose x, y or z is NaN is PCL's
// invalid point: a no-return cell of an organized cloud, dropped from an unorganized one. Inf is
// bad input. binary_compressed is "u32 compressed size, u32 uncompressed size, LZF data" holding
// the fields one after another (all x, then all y, ...); it is decompressed whole, so it needs
// compressed + uncompressed bytes of memory, which must fit `memory_bytes`. Sizes are checked
// against the file before anything is allocated. Integer intensities are divided by their type's
// maximum; float intensities are handed on as stored.
// Errors are kBadInput naming the file and the line (header, ascii data) or byte (binary data).
// Thread-safety: see PointReader.
#pragma once

#include <memory>
#include <string>

#include "engine/ingest/formats/point_reader.hpp"

namespace asbuilt {

Result<std::unique_ptr<PointReader>> OpenPcdReader(const std::string& path, const std::string& name,
                                                   std::uint64_t memory_bytes);

}  // namespace asbuilt
