// LAS (ASPRS LiDAR exchange format) 1.0–1.4 point input, point data formats 0–10, uncompressed.
//
// Header: signature "LASF", version, header size (at least 227 / 235 / 375 bytes for 1.0–1.2 /
// 1.3 / 1.4), offset to the point data, point data format and record length (at least the
// format's own fields; extra bytes are read past), point count (1.4: the 64-bit count, which must
// agree with the legacy 32-bit one when that is set), scale and offset per axis, bounds.
// The header must agree with the file: the point records (count × length from the data offset)
// lie inside it, the data offset is past the header; otherwise kBadInput naming the byte.
// A compressed file (LAZ: bit 7 or 6 of the format id) is refused with "LAZ must be
// decompressed first"; the format byte decides, so a LASzip VLR in a file whose format byte says
// uncompressed is a stray record: the file is read and notes() says so.
// Points: X Y Z = raw · scale + offset (a world frame; LAS has no scanner position, so the
// reader's viewpoint is the bounding-box centre of the header, CloudHeader::viewpoint_from_bounds,
// unless --origin is given); intensity u16 / 65535; colour (formats 2, 3, 5, 7, 8, 10) as 8 bits:
// the high byte of 16-bit values, or the values themselves when the first 65536 points all fit
// 0..255 (writers that store 8-bit colour). Every other field of the format is an attribute
// (point_attributes.hpp; names as LAS 1.4 §2.6 calls them): return_number, number_of_returns,
// classification, classification_flags (synthetic 1, key-point 2, withheld 4, overlap 8 — formats
// 0-5's three bits renumbered so), scan_direction, edge_of_flight_line, scanner_channel (6-10),
// user_data, scan_angle_rank (int8 degrees, 0-5) or scan_angle (int16, 0.006°, 6-10),
// point_source_id, gps_time, nir, the wave packet fields (4, 5, 9, 10), and the extra bytes by
// the names and types of their VLR (LASF_Spec 4; raw values, scale and offset not applied), the
// bytes no descriptor covers as `extra_bytes` uint8 channels. Withheld points are stored (their
// flag is kept), not counted invalid.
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
