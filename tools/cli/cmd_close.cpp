// `asbuilt close PATCH.off --side removed|added -o G.off [--model S] [--epsilon M] [--offset M]
// [--boundary K] [--json]`: seed 001 §4.6's feature formation — an open patch of the sector's
// mesh (a region of material removed or added) closed into a valid closed mesh G*
// (algorithms/update/region_closing.hpp), with what was repaired in the patch counted.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "algorithms/update/distance_field.hpp"
#include "algorithms/update/mesh_input.hpp"
#include "algorithms/update/mesh_output.hpp"
#include "algorithms/update/region_closing.hpp"
#include "tools/cli/commands.hpp"

namespace asbuilt::cli {
namespace {

struct CloseCliOptions {
  std::string input, output, side, model;
  CloseParams params;
  std::vector<double> station;
  bool json = false;
};

nlohmann::json ReportJson(const CloseCliOptions& o, const CloseReport& r) {
  nlohmann::json loops = nlohmann::json::array();
  for (const PatchLoop& loop : r.loops)
    loops.push_back({{"edges", loop.edges}, {"length", loop.length}, {"centroid", loop.centroid}});
  return {
      {"input", o.input},
      {"output", o.output},
      {"side", o.side},
      {"patch",
       {{"triangles", r.patch_triangles}, {"vertices", r.patch_vertices}, {"area", r.patch_area}}},
      {"repaired",
       {{"degenerate_triangles_dropped", r.degenerate_dropped},
        {"vertices_merged_or_unused", r.vertices_merged},
        {"vertices_split", r.vertices_split},
        {"pinches_separated", r.pinches_separated},
        {"components_dropped", r.components_dropped},
        {"triangles_dropped", r.triangles_dropped},
        {"gaps_filled", r.gaps_filled},
        {"gap_triangles", r.gap_triangles},
        {"gaps_not_faired", r.gaps_not_faired}}},
      {"loops", loops},
      {"boundary",
       {{"vertices", r.boundary_vertices},
        {"perimeter", r.perimeter},
        {"plane_rms", r.plane_rms},
        {"plane_point", r.plane_point},
        {"cover_normal", r.plane_normal}}},
      {"criterion", r.criterion},
      {"epsilon", o.params.epsilon},
      {"offset", r.offset},
      {"cover_distance", r.cover_distance},
      {"cover_area", r.cover_area},
      {"triangles", r.triangles},
      {"vertices", r.vertices},
      {"volume", r.volume},
      {"extrusion",
       {{"direction", r.extrusion_direction},
        {"tilt_deg", r.extrusion_tilt_deg},
        {"tries", r.extrusion_tries},
        {"triangles_peeled", r.triangles_peeled},
        {"shortest", r.extrusion_min_length}}},
      {"plane_error", r.plane_error}};
}

Status RunClose(CloseCliOptions o, const CommonOptions& common) {
  ASBUILT_ASSIGN_OR_RETURN(const RegionSide side, ParseRegionSide(o.side));
  ASBUILT_ASSIGN_OR_RETURN(const SolidMesh input, ReadSolidMesh(o.input));
  std::unique_ptr<DistanceModel> model;
  if (!o.model.empty()) {
    ASBUILT_ASSIGN_OR_RETURN(const SolidMesh s, ReadSolidMesh(o.model));
    ASBUILT_ASSIGN_OR_RETURN(model, DistanceModel::Build(s.mesh));
    if (!model->is_signed())
      return Status::BadInput(o.model + ": the model is not closed (" +
                              std::to_string(model->unpaired_edges()) +
                              " unpaired edges): the extruded cover needs its inside");
  }
  if (!o.station.empty()) o.params.station = Vec3{o.station[0], o.station[1], o.station[2]};
  Result<ClosedRegion> closed = CloseRegion(input.mesh, side, o.params, model.get());
  if (!closed.ok())
    return Status(closed.status().code(), o.input + ": " + closed.status().message());
  const CloseReport& r = closed->report;
  // Triangles the mesh reader dropped for repeating a vertex are degenerate ones, counted too.
  CloseReport counted = r;
  counted.degenerate_dropped += input.degenerate_dropped;
  ASBUILT_RETURN_IF_ERROR(WriteSolidMesh(
      closed->mesh, o.output,
      std::string("G* of ") + o.input + " (material " + o.side + ") closed by asbuilt close"));
  if (o.json) {
    std::printf("%s\n", ReportJson(o, counted).dump(1).c_str());
  } else if (!common.quiet) {
    std::printf(
        "%s: %llu triangles, %zu loop(s); boundary %llu vertices, perimeter %.6g m, "
        "%.3g m RMS from its plane -> criterion %d, d = %.6g m\n",
        o.input.c_str(), static_cast<unsigned long long>(r.patch_triangles), r.loops.size(),
        static_cast<unsigned long long>(r.boundary_vertices), r.perimeter, r.plane_rms, r.criterion,
        r.offset);
    std::printf(
        "repaired: %llu degenerate triangles dropped, %llu vertices merged or unused, "
        "%llu split (%llu pinches moved apart), %llu pieces (%llu triangles) dropped, %llu gaps "
        "filled "
        "(%llu triangles, %llu not faired)\n",
        static_cast<unsigned long long>(counted.degenerate_dropped),
        static_cast<unsigned long long>(r.vertices_merged),
        static_cast<unsigned long long>(r.vertices_split),
        static_cast<unsigned long long>(r.pinches_separated),
        static_cast<unsigned long long>(r.components_dropped),
        static_cast<unsigned long long>(r.triangles_dropped),
        static_cast<unsigned long long>(r.gaps_filled),
        static_cast<unsigned long long>(r.gap_triangles),
        static_cast<unsigned long long>(r.gaps_not_faired));
    std::printf("G*: %llu triangles, closed and valid, volume %.9g m^3 -> %s\n",
                static_cast<unsigned long long>(r.triangles), r.volume, o.output.c_str());
  }
  return Status::Ok();
}

}  // namespace

void AddCloseCommand(CLI::App& app, Invocation& invocation) {
  auto o = std::make_shared<CloseCliOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "close",
      "An open patch of removed or added material closed into a valid closed mesh G* (seed 001 "
      "4.6: border, covering surface by criterion 1 or 2, or extruded with --model; "
      "encapsulation)",
      [o, &invocation]() -> Status { return RunClose(*o, invocation.common); });
  command
      ->add_option("PATCH", o->input,
                   ".off .obj .ply .stl: the region's open patch, wound "
                   "counter-clockwise seen from the air")
      ->required();
  command
      ->add_option("--side", o->side,
                   "removed (the patch inside the model; the cover outside it) or added "
                   "(outside; the cover inside)")
      ->required();
  command->add_option("-o,--output", o->output, "G*.off .obj .ply .stl")->required();
  command->add_option("--model", o->model,
                      "The model S (closed mesh or STEP): a border off its plane is then closed "
                      "by the extruded cover (criterion 3), pushed through S's surface");
  command->add_option("--epsilon", o->params.epsilon,
                      "Border RMS distance to its plane below which criterion 1 applies, metres "
                      "(default 0.2)");
  command->add_option("--offset", o->params.offset,
                      "d, metres (default 2 % of the border's perimeter)");
  command->add_option("--boundary", o->params.boundary_loop,
                      "Which loop is the boundary, by rank longest first (default 0); the others "
                      "are gaps and are filled");
  command
      ->add_option("--station", o->station,
                   "x,y,z: where the scanner that saw the patch stood (world); with --model a "
                   "removed region is extruded towards it first (update-solid takes it from the "
                   "scan's pose)")
      ->expected(3)
      ->delimiter(',');
  command->add_flag("--json", o->json, "Print the report as JSON");
}

}  // namespace asbuilt::cli
