// ExportModel: a feature model out as a STEP assembly or a triangle mesh; ReadStepSolids: a STEP
// file's solids back, with their names, attributes and volumes (what tests and `export-model`
// check an export with).
//
// Owns: the STEP layout of a model (AP214, metres, via OCCT's XCAF writer): an assembly named
// `model_name` with one component per feature that is a part of its own (features consumed by a
// Boolean are inside that Boolean's solid). Each component's product and instance are named after
// the feature (its name, or "<type> <id>" when it has none); the product's description reads
// "pipe; ASME B36.10M; NPS 8; STD" and its user defined attributes (a property_definition
// 'user defined attributes' on its product_definition, represented by descriptive_representation_
// items, the CAx-IF practice) are: id, type, standard, size, schedule (empty ones left out). Mesh
// formats (PLY, OBJ, OFF, STL) hold every exported solid's tessellation in one mesh
// (engine/formats/mesh_file_writer.hpp), PLY's per-vertex intensity carrying the feature id.
// Thread-safety: one STEP export or read at a time in the process (OCCT's translation parameters
// are global; a mutex serialises them); mesh exports may run concurrently.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "algorithms/model/solids/solid.hpp"
#include "storage/feature.hpp"
#include "storage/status.hpp"

namespace asbuilt {

enum class ModelFileFormat { kStep, kStl, kObj, kOff, kPly };

// From a name or an output path's extension: step|stp, stl, obj, off, ply; kInvalidArgument
// otherwise.
Result<ModelFileFormat> ParseModelFileFormat(std::string_view name);

struct ModelExportOptions {
  std::string model_name = "asbuilt model";  // the STEP assembly's product name
  double chordal_tolerance = 0.001;          // metres, mesh formats
  double angular_tolerance = 0.5;            // radians, mesh formats
};

struct ModelExportReport {
  std::uint64_t features = 0;                 // in the model
  std::uint64_t exported = 0;                 // components (STEP) or tessellated solids (meshes)
  std::uint64_t consumed = 0;                 // inside a Boolean's solid, not exported on their own
  std::uint64_t triangles = 0, vertices = 0;  // mesh formats
  double volume = 0;                          // Σ of the exported solids' B-rep volumes
  std::uint64_t bytes = 0;
};

// Writes `model` to `path` in `format`. Every exported feature's solid must be made: the first
// that cannot fails the export with its error (nothing is left out silently); an empty model (no
// feature of its own) is kInvalidArgument. The file is only left when complete. Mesh formats may
// go to standard output ("-"); STEP may not (kInvalidArgument).
Result<ModelExportReport> ExportModel(std::span<const Feature> model, const std::string& path,
                                      ModelFileFormat format,
                                      const ModelExportOptions& options = {});

// One solid of a STEP file as read back: the component's (instance's) name, else its product's;
// the user defined attributes of its product; its B-rep.
struct StepSolid {
  std::string name;
  std::string description;  // the product's
  std::vector<std::pair<std::string, std::string>> attributes;
  Solid solid;
};

// The leaves of the file's assembly tree (or its free shapes), in file order, in metres.
// kNotFound / kBadInput naming the path when it is missing or not STEP; kUnsupported when OCCT
// cannot transfer it.
Result<std::vector<StepSolid>> ReadStepSolids(const std::string& path);

// One solid as a STEP file (AP214, metres) of one product named `name`, written beside `path` and
// renamed (what `asbuilt mesh-to-solid` writes). kIoError when the file cannot be written,
// kUnsupported when OCCT fails.
Status WriteStepSolid(const Solid& solid, const std::string& name, const std::string& path);

// Several solids as one STEP file, one product each named as given, in order (a layered model's
// layers). Errors as WriteStepSolid.
Status WriteStepSolids(std::span<const std::pair<std::string, Solid>> solids,
                       const std::string& path);

// One triangle mesh of every solid of a STEP file (ReadStepSolids, each solid tessellated at
// `chordal_tolerance` metres and `angular_tolerance` radians, appended in file order): the model
// M^S that a scan is compared to (seed 001 §4.4). The errors of ReadStepSolids and Tessellate,
// naming the file and the solid; kBadInput when the file holds no solid. `solids`, when given, gets
// how many solids were tessellated.
Result<TriangleMesh> ReadStepMesh(const std::string& path, double chordal_tolerance,
                                  double angular_tolerance = 0.5, std::size_t* solids = nullptr);

}  // namespace asbuilt
