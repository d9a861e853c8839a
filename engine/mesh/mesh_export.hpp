// Mesh export: one stitched mesh out of a scan's mesh layer, with exactly shared vertices.
//
// Owns: selecting a region's triangles (a cell rectangle: all three corners inside it; a box: all
// three corners inside it in the output frame; a vertex set such as a grown region: all three
// corners in it; or the whole scan), numbering the vertices they
// use, and writing them through the format's one writer (engine/formats/mesh_file_writer.hpp:
// binary PLY, Wavefront OBJ or OFF text), or collecting them in memory.
// Streaming, in three passes over the owner tiles through a MeshView (mark the vertices used and
// count, write the vertices tile by tile, write the faces), so memory is the view's cache plus one
// bit per cell of the tiles touched (a rank table makes vertex numbers without a map). A box
// visits only the tiles that can hold a point inside it (engine/points/point_query.hpp's
// TilesNearBox), so a small box of a large scan decodes a few tiles, not the scan. Vertices
// come in tile order (row-major tiles, point order inside a tile), faces in owner-tile order.
// Thread-safety: one call at a time per MeshView.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/formats/mesh_file_writer.hpp"
#include "engine/mesh/mesh_view.hpp"
#include "engine/points/point_export.hpp"
#include "engine/run/progress.hpp"

namespace asbuilt {

struct MeshRegion {
  std::optional<CellRect> rect;              // cells
  std::optional<std::array<double, 6>> box;  // xmin ymin zmin xmax ymax zmax, output frame
  // A vertex set (a grown region): triangles with all three corners in it.
  std::optional<std::vector<VertexHandle>> vertices;
};

struct StitchedMesh {
  std::vector<std::array<double, 3>> vertices;  // output frame
  std::vector<float> intensity;                 // 0..1, per vertex
  std::vector<VertexHandle> handles;            // per vertex, the (tile, point) it is
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

struct MeshExportReport {
  std::uint64_t vertices = 0, triangles = 0, bytes = 0;
};

// The region's mesh in memory; kInvalidArgument when it holds more than `max_triangles`
// (nothing is returned then).
Result<StitchedMesh> CollectMesh(MeshView& view, const MeshRegion& region, CoordinateFrame frame,
                                 std::uint64_t max_triangles);

// Writes the region's mesh to `output` (a path, or "-" for standard output). A file left
// incomplete by an error is removed. kIoError when writing fails.
Result<MeshExportReport> ExportMesh(MeshView& view, const MeshRegion& region, CoordinateFrame frame,
                                    MeshFileFormat format, const std::string& output,
                                    ProgressReporter* progress);

}  // namespace asbuilt
