// PLY (Stanford polygon file) point input: ascii, binary_little_endian and binary_big_endian.
//
// Reads the `vertex` element: x, y, z (any scalar type, float or double in practice), one of
// intensity / scalar_intensity / reflectance, red / green / blue; other vertex properties (nx ny
// nz normals, confidence, ...) are read past and ignored. A Stanford range image (`obj_info
// num_cols` / `num_rows` and an `element range_grid`) is a structured scan: the grid is read when
// the file is opened and gives every vertex its cell (ply_range_grid.hpp; Lattice::kIndexed).
// Other elements (faces, ...) are skipped by their declared sizes, before the vertices by reading
// past them, after them by checking that the file holds exactly what the header declares. ASCII
// bodies are read one element per line. PLY has no pose: the points are stored in the file's
// frame (the Stanford scans' registration transforms live in a separate .conf file, not read).
// Before anything is allocated, the declared element sizes are checked against the bytes that
// follow the header, so a header that declares 10^10 vertices over a tiny body fails at once.
// Intensity of an integer type is divided by the type's maximum (uchar 255, ushort 65535, ...);
// a float intensity is handed on as stored (CloudHeader::intensity_is_float). Colour of type
// uchar is taken as is; other integer types are scaled from their maximum to 255, float colour
// from 0..1. Errors are kBadInput naming the file and the line (ascii) or byte (binary).
// Thread-safety: see PointReader.
#pragma once

#include <memory>
#include <string>

#include "engine/ingest/formats/point_reader.hpp"

namespace asbuilt {

Result<std::unique_ptr<PointReader>> OpenPlyReader(const std::string& path,
                                                   const std::string& name);

}  // namespace asbuilt
