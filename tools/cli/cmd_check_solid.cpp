// `asbuilt check-solid FILE.off|.obj|.ply|.stl|.step [--json] [--examples N] [--chordal M]`:
// whether a mesh may become a solid (seed 001 §3.2.2.2, algorithms/update/mesh_validity.hpp) —
// each of Fig 3.3's pathologies by name with its count and example elements. A STEP model is
// checked through its tessellation. Exit 0 when valid, 2 when not (the failed names on stderr).
#include <CLI/CLI.hpp>
#include <cstdio>

#include "algorithms/update/mesh_input.hpp"
#include "algorithms/update/mesh_validity_json.hpp"
#include "tools/cli/commands.hpp"

namespace asbuilt::cli {
namespace {

struct CheckSolidOptions {
  std::string input;
  double chordal = 1e-3;
  int examples = 5;
  bool json = false;
};

void PrintExample(const MeshExample& e) {
  std::string text;
  if (!e.vertices.empty()) {
    text += e.vertices.size() == 1 ? "vertex" : "edge";
    for (std::uint32_t v : e.vertices)
      text += " " + std::to_string(v);
  }
  if (!e.triangles.empty()) {
    text += text.empty() ? "" : ", ";
    text += e.triangles.size() == 1 ? "triangle" : "triangles";
    for (std::uint32_t t : e.triangles)
      text += " " + std::to_string(t);
  }
  std::printf("    %s at (%.6f, %.6f, %.6f)\n", text.c_str(), e.position[0], e.position[1],
              e.position[2]);
}

void PrintReport(const std::string& path, const SolidMesh& input, const MeshValidityReport& r) {
  std::printf("%s: %llu vertices, %llu triangles, %llu edges, %llu shells, signed volume %.9g\n",
              path.c_str(), static_cast<unsigned long long>(r.vertices),
              static_cast<unsigned long long>(r.triangles),
              static_cast<unsigned long long>(r.edges), static_cast<unsigned long long>(r.shells),
              r.signed_volume);
  if (input.degenerate_dropped > 0)
    std::printf("  the reader dropped %llu triangles repeating a vertex (counted as degenerate)\n",
                static_cast<unsigned long long>(input.degenerate_dropped));
  if (input.elements_skipped > 0)
    std::printf("  the reader skipped %llu elements that are not faces (lines, points)\n",
                static_cast<unsigned long long>(input.elements_skipped));
  for (const PathologyFinding& f : r.findings) {
    std::printf("  %-26s %llu", std::string(MeshPathologyName(f.pathology)).c_str(),
                static_cast<unsigned long long>(f.count));
    if (f.pathology == MeshPathology::kGaps && f.count > 0)
      std::printf(" (%llu loops)", static_cast<unsigned long long>(f.loops));
    std::printf("\n");
    for (const MeshExample& e : f.examples)
      PrintExample(e);
  }
  std::printf("%s\n", r.Valid() ? "valid: a closed, oriented, manifold mesh (seed 001 M1)"
                                : ("invalid: " + r.Summary()).c_str());
}

Status RunCheckSolid(const CheckSolidOptions& o, const CommonOptions& common) {
  ASBUILT_ASSIGN_OR_RETURN(const SolidMesh input, ReadSolidMesh(o.input, o.chordal));
  ASBUILT_ASSIGN_OR_RETURN(const MeshValidityReport report,
                           CheckSolidMesh(input, {.max_examples = o.examples}));
  if (o.json) {
    nlohmann::json document = MeshValidityJson(report);
    document["file"] = o.input;
    document["format"] = input.format;
    document["reader"] = {{"degenerate_dropped", input.degenerate_dropped},
                          {"elements_skipped", input.elements_skipped}};
    if (input.format == "step") document["step_solids"] = input.step_solids;
    std::printf("%s\n", document.dump(1).c_str());
  } else if (!common.quiet) {
    PrintReport(o.input, input, report);
  }
  if (!report.Valid())
    return Status::BadInput(o.input + ": not a valid solid mesh: " + report.Summary());
  return Status::Ok();
}

}  // namespace

void AddCheckSolidCommand(CLI::App& app, Invocation& invocation) {
  auto options = std::make_shared<CheckSolidOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "check-solid",
      "Whether a mesh (or a STEP model's tessellation) bounds a solid: seed 001 3.2.2.2's "
      "conditions and Fig 3.3's pathologies by name (exit 2 when invalid)",
      [options, &invocation]() -> Status { return RunCheckSolid(*options, invocation.common); });
  command->add_option("FILE", options->input, ".off .obj .ply .stl, or .step/.stp")->required();
  command->add_option("--chordal", options->chordal, "STEP tessellation tolerance, metres")
      ->check(CLI::PositiveNumber);
  command->add_option("--examples", options->examples, "Example elements per pathology")
      ->check(CLI::NonNegativeNumber);
  command->add_flag("--json", options->json, "Print the report as JSON");
}

}  // namespace asbuilt::cli
