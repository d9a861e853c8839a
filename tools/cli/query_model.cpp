#include "tools/cli/query_model.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "engine/api/access.hpp"
#include "engine/formats/mesh_file_writer.hpp"
#include "engine/formats/output_file.hpp"

namespace asbuilt::cli {
namespace {

struct ModelCliOptions {
  std::uint64_t version = 0;
  CLI::Option* version_option = nullptr;  // of `model`
  CLI::Option* mesh_version = nullptr;    // of `model-mesh`
  std::string json_file, token_file, output;
  std::vector<std::uint64_t> features;
  double chordal = 0.001;
  bool json = false;
};

// The server's JSON answer as `asbuilt model ... --json` prints it.
Status PrintJson(const std::string& text) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) return Status::BadInput("the server's answer is not JSON");
  std::printf("%s\n", j.dump(2).c_str());
  return Status::Ok();
}

Result<std::string> Token(const ModelCliOptions& o) {
  if (o.token_file.empty()) return std::string();
  return api::ReadTokenFile(o.token_file);
}

Result<std::string> ReadText(const std::string& path) {
  if (path == "-") return std::string(std::istreambuf_iterator<char>(std::cin), {});
  std::ifstream in(path);
  if (!in) return Status::NotFound(path + ": cannot open");
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Σ a · (b × c) / 6 over the triangles: the volume a closed mesh encloses.
double MeshVolume(const client::FeatureMesh& m) {
  double volume = 0;
  const auto at = [&m](std::uint32_t i, int c) {
    return static_cast<double>(m.vertices[3 * i + c]);
  };
  for (std::size_t t = 0; t + 2 < m.triangles.size(); t += 3) {
    const std::uint32_t a = m.triangles[t], b = m.triangles[t + 1], c = m.triangles[t + 2];
    const double bx = at(b, 0), by = at(b, 1), bz = at(b, 2);
    const double cx = at(c, 0), cy = at(c, 1), cz = at(c, 2);
    volume += at(a, 0) * (by * cz - bz * cy) + at(a, 1) * (bz * cx - bx * cz) +
              at(a, 2) * (bx * cy - by * cx);
  }
  return volume / 6;
}

Status RunModelMesh(const ModelCliOptions& o, client::Client& server) {
  if (o.json && o.output == "-")
    return Status::InvalidArgument("model-mesh: --json and -o - would both write standard output");
  ASBUILT_ASSIGN_OR_RETURN(const MeshFileFormat format,
                           ParseMeshFileFormat(o.output == "-" ? "ply" : o.output));
  client::ModelMeshQuery query;
  if (o.mesh_version->count()) query.version = o.version;
  query.features = o.features;
  query.chordal_tolerance = o.chordal;
  const client::ModelMeshes answer = server.ModelMesh(query);
  std::uint64_t vertices = 0, triangles = 0;
  for (const client::FeatureMesh& m : answer.meshes) {
    vertices += m.vertices.size() / 3;
    triangles += m.triangles.size() / 3;
  }
  ASBUILT_ASSIGN_OR_RETURN(const std::unique_ptr<OutputFile> out, OutputFile::Open(o.output));
  MeshFileWriter writer(*out, format, "feature model written by asbuilt query", 6);
  ASBUILT_RETURN_IF_ERROR(writer.Begin(vertices, triangles));
  for (const client::FeatureMesh& m : answer.meshes)
    for (std::size_t v = 0; v + 2 < m.vertices.size(); v += 3)
      ASBUILT_RETURN_IF_ERROR(writer.Vertex({m.vertices[v], m.vertices[v + 1], m.vertices[v + 2]},
                                            static_cast<float>(m.id)));
  std::uint64_t base = 0;
  for (const client::FeatureMesh& m : answer.meshes) {
    for (std::size_t t = 0; t + 2 < m.triangles.size(); t += 3)
      ASBUILT_RETURN_IF_ERROR(
          writer.Face(base + m.triangles[t], base + m.triangles[t + 1], base + m.triangles[t + 2]));
    base += m.vertices.size() / 3;
  }
  ASBUILT_RETURN_IF_ERROR(out->Commit());
  if (o.json) {
    nlohmann::json list = nlohmann::json::array();
    for (const client::FeatureMesh& m : answer.meshes)
      list.push_back({{"id", m.id},
                      {"vertices", m.vertices.size() / 3},
                      {"triangles", m.triangles.size() / 3},
                      {"mesh_volume", MeshVolume(m)},
                      {"solid_volume", m.solid_volume}});
    std::printf("%s\n",
                nlohmann::json{{"version", answer.version}, {"features", list}}.dump(2).c_str());
  }
  if (o.output != "-")
    std::fprintf(stderr, "%s: %zu features, %llu vertices, %llu triangles (model version %llu)\n",
                 o.output.c_str(), answer.meshes.size(), static_cast<unsigned long long>(vertices),
                 static_cast<unsigned long long>(triangles),
                 static_cast<unsigned long long>(answer.version));
  return Status::Ok();
}

CLI::App* Call(CLI::App& query, const char* name, const char* summary,
               const std::shared_ptr<QueryCall>& action, QueryCall call) {
  CLI::App* sub = query.add_subcommand(name, summary);
  sub->fallthrough();  // the common options may follow the call
  sub->parse_complete_callback([action, call = std::move(call)] { *action = call; });
  return sub;
}

}  // namespace

void AddQueryModelCalls(CLI::App& query, const std::shared_ptr<QueryCall>& action) {
  auto o = std::make_shared<ModelCliOptions>();
  CLI::App* model =
      Call(query, "model", "The feature model as JSON (as model A list --json)", action,
           [o](client::Client& server) -> Status {
             return PrintJson(server.Model(o->version_option->count() ? std::optional(o->version)
                                                                      : std::nullopt));
           });
  o->version_option =
      model->add_option("--version", o->version, "A past version (default: the head)");
  Call(query, "model-history", "The model's versions as JSON (as model A history --json)", action,
       [](client::Client& server) { return PrintJson(server.ModelHistory()); });
  CLI::App* edit = Call(query, "model-edit",
                        "Edit the model: {\"description\", \"added\", \"replaced\", \"removed\"}",
                        action, [o](client::Client& server) -> Status {
                          ASBUILT_ASSIGN_OR_RETURN(const std::string json, ReadText(o->json_file));
                          ASBUILT_ASSIGN_OR_RETURN(const std::string token, Token(*o));
                          return PrintJson(server.EditModel(json, token));
                        });
  edit->add_option("--json", o->json_file, "The edit document, a file or -")->required();
  edit->add_option("--token-file", o->token_file, "The server's token");
  for (const bool undo : {true, false}) {
    CLI::App* sub =
        Call(query, undo ? "model-undo" : "model-redo",
             undo ? "Move the model's head back one version"
                  : "Move the model's head forward to the version undone last",
             action, [o, undo](client::Client& server) -> Status {
               ASBUILT_ASSIGN_OR_RETURN(const std::string token, Token(*o));
               return PrintJson(undo ? server.UndoModel(token) : server.RedoModel(token));
             });
    sub->add_option("--token-file", o->token_file, "The server's token");
  }
  CLI::App* mesh = Call(query, "model-mesh", "The features' solids as one triangle mesh", action,
                        [o](client::Client& server) { return RunModelMesh(*o, server); });
  mesh->add_option("--feature", o->features, "A feature id (repeat; default: every feature)");
  mesh->add_option("--chordal", o->chordal, "Chordal tolerance, metres")->capture_default_str();
  o->mesh_version = mesh->add_option("--version", o->version, "A past version (default: the head)");
  mesh->add_option("-o,--output", o->output, "PLY, OBJ, OFF or STL file, or - (PLY)")->required();
  mesh->add_flag("--json", o->json, "Print per feature its triangles and volumes (JSON)");
}

}  // namespace asbuilt::cli
