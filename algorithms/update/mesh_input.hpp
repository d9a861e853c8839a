// ReadSolidMesh: the triangle mesh a validity check or a mesh-to-solid conversion starts from — a
// mesh file (OFF, OBJ, PLY, STL through engine/formats/mesh_file_reader.hpp) or a STEP model's
// solids tessellated (model/solids: ReadStepSolids, Solid::Tessellate) — with what the reader
// dropped or skipped, so that nothing the file held is lost without a count.
//
// Owns: choosing the reader by extension and carrying its counts into the validity report
// (triangles the mesh reader drops for repeating a vertex are degenerate triangles).
// Thread-safety: pure functions.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "algorithms/model/solids/triangle_mesh.hpp"
#include "algorithms/update/mesh_validity.hpp"
#include "storage/status.hpp"

namespace asbuilt {

struct SolidMesh {
  TriangleMesh mesh;
  std::string format;                    // "off", "obj", "ply", "stl", "step"
  std::uint64_t degenerate_dropped = 0;  // by the mesh reader: triangles repeating a vertex index
  std::uint64_t elements_skipped = 0;    // by the mesh reader: OBJ lines and points, other PLY
                                         // elements
  std::uint64_t step_solids = 0;         // STEP: the solids tessellated
};

// Whether `path` names a STEP file (.step / .stp, any case).
bool IsStepPath(const std::string& path);

// A layered model's layer files (seed 001 §5.2): the files as given, or, for one folder, its
// .off .obj .ply .stl .step .stp files in name order (kBadInput naming the folder when it has none).
Result<std::vector<std::string>> LayerFiles(const std::vector<std::string>& given);

// The mesh in `path` (.off .obj .ply .stl, or .step .stp tessellated at `chordal` metres).
// kNotFound / kBadInput / kInvalidArgument as the readers say, naming the file.
Result<SolidMesh> ReadSolidMesh(const std::string& path, double chordal = 1e-3);

// The report of `input`, the mesh reader's dropped degenerate triangles counted in it.
Result<MeshValidityReport> CheckSolidMesh(const SolidMesh& input,
                                          const MeshValidityOptions& options = {});

}  // namespace asbuilt
