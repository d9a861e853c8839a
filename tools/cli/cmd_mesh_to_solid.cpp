// `asbuilt mesh-to-solid IN.off|.obj|.ply|.stl -o OUT.step [--name NAME] [--json]`: seed 001
// §4.7's mesh-to-solid operator — the mesh checked (check-solid's report; refused, exit 2, naming
// the pathologies, unless valid), built into an OCCT solid of the mesh's volume on the mesh's own
// topology (coplanar triangles merged into planar faces), written as STEP.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "algorithms/update/mesh_input.hpp"
#include "algorithms/update/mesh_solid.hpp"
#include "tools/cli/commands.hpp"

namespace asbuilt::cli {
namespace {

struct MeshToSolidOptions {
  std::string input, output, name;
  bool json = false;
};

Status RunMeshToSolid(const MeshToSolidOptions& o, const CommonOptions& common) {
  ASBUILT_ASSIGN_OR_RETURN(const SolidMesh input, ReadSolidMesh(o.input));
  ASBUILT_ASSIGN_OR_RETURN(const MeshValidityReport report, CheckSolidMesh(input));
  if (!report.Valid())
    return Status::BadInput(
        o.input + ": mesh is not in M1 (seed 001 3.2.2.2), no solid made: " + report.Summary());
  const std::string name = o.name.empty() ? std::filesystem::path(o.input).stem().string() : o.name;
  Result<MeshSolid> made = MeshToStep(input.mesh, name, o.output);
  if (!made.ok()) return Status(made.status().code(), o.input + ": " + made.status().message());
  const Solid& solid = made.value().solid;
  const nlohmann::json document = {{"input", o.input},
                                   {"output", o.output},
                                   {"name", name},
                                   {"triangles", report.triangles},
                                   {"solids", solid.SolidCount()},
                                   {"faces", made.value().faces},
                                   {"merged_faces", made.value().merged_faces},
                                   {"mesh_signed_volume", report.signed_volume},
                                   {"solid_volume", solid.Volume()},
                                   {"surface_area", solid.SurfaceArea()}};
  if (o.json) {
    std::printf("%s\n", document.dump(1).c_str());
  } else if (!common.quiet) {
    std::printf("%s: %llu triangles -> %d solid(s), volume %.9g (mesh %.9g), area %.9g -> %s\n",
                o.input.c_str(), static_cast<unsigned long long>(report.triangles),
                solid.SolidCount(), solid.Volume(), report.signed_volume, solid.SurfaceArea(),
                o.output.c_str());
  }
  return Status::Ok();
}

}  // namespace

void AddMeshToSolidCommand(CLI::App& app, Invocation& invocation) {
  auto options = std::make_shared<MeshToSolidOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "mesh-to-solid",
      "A valid closed mesh as an OCCT solid written to STEP (seed 001 4.7); an invalid one is "
      "refused naming its pathologies (exit 2)",
      [options, &invocation]() -> Status { return RunMeshToSolid(*options, invocation.common); });
  command->add_option("IN", options->input, ".off .obj .ply .stl")->required();
  command->add_option("-o,--output", options->output, "OUT.step")->required();
  command->add_option("--name", options->name, "The STEP product's name (default: IN's stem)");
  command->add_flag("--json", options->json, "Print the result as JSON");
}

}  // namespace asbuilt::cli
