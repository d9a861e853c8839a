// LAS (ASPRS LiDAR exchange format) 1.0–1.4 point input, point data formats 0–10, uncompressed.
//
// Header: signature "LASF", version, header size (at least 227 / 235 / 375 bytes for 1.0–1.2 /
// 1.3 / 1.4), offset to the point data, point data format and record length (at least the
// format's own fields; extra bytes are read past), point count (1.4: the 64-bit count, which must
// agree with the legacy 32-bit one when that is set), scale and offset per axis, bounds.
// The header must agree with the file: the point records (count × length from the data offset)
// lie inside it, the data offset is past the header; otherwise kBadInput naming the byte.
// A compressed file (LAZ: bit 7 or 6 of the format id, or a LASzip VLR) is refused with
// "LAZ must be decompressed first".
// Points: X Y Z = raw · scale + offset (a world frame; LAS has no scanner position, so the
// reader's viewpoint is the bounding-box centre of the header, CloudHeader::viewpoint_from_bounds,
// unless --origin is given); intensity u16 / 65535; colour (formats 2, 3, 5, 7, 8, 10) as 8 bits:
// the high byte of 16-bit values, or the values themselves when the first 65536 points all fit
// 0..255 (writers that store 8-bit colour); withheld points (the classification flag) are
// dropped. GPS time, returns, classification, scan angle, NIR and waveforms are read past: tiles
// have no place for them.
// Thread-safety: see PointReader.
#pragma once

#include <memory>
#include <string>

#include "engine/ingest/formats/point_reader.hpp"

namespace asbuilt {

// `origin_given`: the caller bins around --origin, so header bounds that are not a box (which
// would otherwise leave no origin) are accepted.
Result<std::unique_ptr<PointReader>> OpenLasReader(const std::string& path, const std::string& name,
                                                   bool origin_given = false);

}  // namespace asbuilt
