// `asbuilt remesh MODEL -o OUT [--edge M | --sector S] [--box x0,y0,z0,x1,y1,z1 | --box sector
// [--margin M]] [--iterations N] [--feature-angle DEG] [--json]`: seed 001 §4.4's re-meshing of
// the model M^S to the sector's resolution (algorithms/update/model_remesh.hpp), sharp edges kept.
#include <CLI/CLI.hpp>
#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "algorithms/update/mesh_input.hpp"
#include "algorithms/update/mesh_measures.hpp"
#include "algorithms/update/mesh_output.hpp"
#include "algorithms/update/model_remesh.hpp"
#include "tools/cli/commands.hpp"

namespace asbuilt::cli {
namespace {

struct RemeshCliOptions {
  std::string input, output, sector, box;
  double edge = 0, margin = 1.0, chordal = 1e-3;
  RemeshParams params;
  bool json = false;
};

Result<MeshBox> ParseBox(const RemeshCliOptions& o, const SolidMesh* sector) {
  if (o.box == "sector") {
    if (sector == nullptr) return Status::InvalidArgument("--box sector needs --sector");
    MeshBox box = BoundingBox(sector->mesh);
    for (int a = 0; a < 3; ++a) {
      box.min[a] -= o.margin;
      box.max[a] += o.margin;
    }
    return box;
  }
  std::array<double, 6> b{};
  char tail = 0;
  if (std::sscanf(o.box.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf%c", &b[0], &b[1], &b[2], &b[3], &b[4],
                  &b[5], &tail) != 6 ||
      !(b[0] <= b[3] && b[1] <= b[4] && b[2] <= b[5]))
    return Status::InvalidArgument("--box '" + o.box +
                                   "' is neither xmin,ymin,zmin,xmax,ymax,zmax nor 'sector'");
  return MeshBox{{b[0], b[1], b[2]}, {b[3], b[4], b[5]}};
}

Status RunRemesh(RemeshCliOptions o, const CommonOptions& common) {
  ASBUILT_ASSIGN_OR_RETURN(const SolidMesh model, ReadSolidMesh(o.input, o.chordal));
  SolidMesh sector;
  if (!o.sector.empty()) {
    ASBUILT_ASSIGN_OR_RETURN(sector, ReadSolidMesh(o.sector));
  }
  o.params.target_edge = o.edge > 0 ? o.edge : MeanEdgeLength(sector.mesh);
  if (!(o.params.target_edge > 0))
    return Status::InvalidArgument(
        o.sector.empty() ? "give --edge M or --sector S (its mean edge length is the default)"
                         : o.sector + ": the sector has no edges to take the edge length from");
  if (!o.box.empty()) {
    ASBUILT_ASSIGN_OR_RETURN(o.params.box, ParseBox(o, o.sector.empty() ? nullptr : &sector));
  }
  Result<RemeshResult> remeshed = RemeshModel(model.mesh, o.params);
  if (!remeshed.ok())
    return Status(remeshed.status().code(), o.input + ": " + remeshed.status().message());
  const RemeshReport& r = remeshed->report;
  ASBUILT_RETURN_IF_ERROR(
      WriteSolidMesh(remeshed->mesh, o.output, "remeshed by asbuilt remesh from " + o.input));
  const double relative = (r.volume_out - r.volume_in) / r.volume_in;
  if (o.json) {
    const nlohmann::json document = {{"input", o.input},
                                     {"output", o.output},
                                     {"target_edge", o.params.target_edge},
                                     {"iterations", o.params.iterations},
                                     {"feature_angle_deg", o.params.feature_angle_deg},
                                     {"triangles_in", r.triangles_in},
                                     {"triangles_selected", r.triangles_selected},
                                     {"coarse_edge", r.coarse_edge},
                                     {"triangles_out", r.triangles_out},
                                     {"feature_edges", r.feature_edges},
                                     {"fixed_corners", r.fixed_corners},
                                     {"mean_edge_in", r.mean_edge_in},
                                     {"mean_edge_out", r.mean_edge_out},
                                     {"volume_in", r.volume_in},
                                     {"volume_out", r.volume_out},
                                     {"volume_relative_change", relative},
                                     {"remesh_seconds", r.seconds},
                                     {"valid", true}};
    std::printf("%s\n", document.dump(1).c_str());
  } else if (!common.quiet) {
    std::printf(
        "%s: %llu triangles (%llu remeshed, %llu sharp edges kept) -> %llu at %.4g m "
        "(mean edge %.4g m), volume %.12g -> %.12g (%.2g relative), valid, %.2f s -> %s\n",
        o.input.c_str(), static_cast<unsigned long long>(r.triangles_in),
        static_cast<unsigned long long>(r.triangles_selected),
        static_cast<unsigned long long>(r.feature_edges),
        static_cast<unsigned long long>(r.triangles_out), o.params.target_edge, r.mean_edge_out,
        r.volume_in, r.volume_out, relative, r.seconds, o.output.c_str());
  }
  return Status::Ok();
}

}  // namespace

void AddRemeshCommand(CLI::App& app, Invocation& invocation) {
  auto o = std::make_shared<RemeshCliOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "remesh",
      "A closed model mesh remeshed to a sector's resolution, sharp edges kept (seed 001 4.4, "
      "CGAL isotropic remeshing); the result checked valid",
      [o, &invocation]() -> Status { return RunRemesh(*o, invocation.common); });
  command->add_option("MODEL", o->input, ".off .obj .ply .stl .step")->required();
  command->add_option("-o,--output", o->output, "OUT.off .obj .ply .stl")->required();
  command->add_option("--edge", o->edge, "Target edge length, metres");
  command->add_option("--sector", o->sector,
                      "The sector's mesh: its mean edge length is the default target");
  command->add_option("--box", o->box,
                      "Remesh only the triangles meeting xmin,ymin,zmin,xmax,ymax,zmax, or "
                      "'sector' (the sector's box grown by --margin); the rest kept");
  command->add_option("--margin", o->margin, "Metres around the sector's box (default 1)");
  command->add_option("--iterations", o->params.iterations, "Remeshing rounds (default 3)");
  command->add_option("--feature-angle", o->params.feature_angle_deg,
                      "Dihedral angle of the sharp edges kept, degrees (default 30)");
  command->add_option("--chordal", o->chordal, "STEP tessellation tolerance, metres (1e-3)");
  command->add_flag("--json", o->json, "Print the report as JSON");
}

}  // namespace asbuilt::cli
