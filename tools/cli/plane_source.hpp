// The planes `asbuilt planes` and `asbuilt lines` work on: an archive's scan (its `normals`
// layer), a mesh file (OBJ, OFF, PLY, STL) or a STEP model, with the Gauss-map parameters of seed
// 001 §4.3.1 as options (algorithms/registration/gauss_map_planes.hpp), and the JSON document
// both commands write (algorithms/registration/registration_json.hpp).
// Thread-safety: main thread only.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "algorithms/registration/gauss_map_planes.hpp"
#include "engine/formats/output_file.hpp"
#include "tools/cli/common_options.hpp"

namespace asbuilt::cli {

struct PlaneSourceOptions {
  std::string archive, scan, mesh, model;
  std::optional<double> p_t, o_t, k_t, merge_distance, support_cell;
  std::optional<std::uint64_t> n_r;
};

// Declares ARCHIVE, --scan, --mesh, --model and the clustering parameters on `command`.
void AddPlaneSourceOptions(CLI::App& command, PlaneSourceOptions& o);

struct FoundPlanes {
  GaussMapPlanes planes;
  nlohmann::json source;  // {"archive", "scan", "scan_id"} | {"mesh"} | {"model"}, and "frame"
  GaussMapOptions options;
  double seconds = 0;
};

// Runs the clustering on the source named (exactly one of a scan, --mesh, --model: else
// kInvalidArgument), with progress over a scan's tiles.
Result<FoundPlanes> FindPlanesOf(const PlaneSourceOptions& o, const CommonOptions& common);

// {"source", "parameters", "planes", "stats"} of `found`.
nlohmann::json PlanesDocument(const FoundPlanes& found);

// `output` opened before the work, so that a path that cannot be written fails first (none when
// empty).
Result<std::unique_ptr<OutputFile>> OpenDocumentOutput(const std::string& output);
// Writes `document` to `out` (when open; `output` its name, "-" for stdout), then prints it with
// `json` or, unless quiet, `summary` (neither when it already went to stdout).
Status EmitDocument(const nlohmann::json& document, std::unique_ptr<OutputFile> out,
                    const std::string& output, bool json, const CommonOptions& common,
                    const std::function<void()>& summary);

}  // namespace asbuilt::cli
