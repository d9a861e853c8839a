// `asbuilt export-model ARCHIVE -o plant.step|.stl|.obj|.off|.ply [--version V]`: the archive's
// feature model (storage/model_store.hpp) out as a STEP assembly — one component per feature
// with its name, type and standard size — or as one triangle mesh of every part
// (algorithms/model/solids/model_export.hpp). With --check the STEP is read back and every
// solid's validity and volume compared with the model's, so a user knows the file is good.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "algorithms/model/solids/model_export.hpp"
#include "algorithms/model/solids/solid.hpp"
#include "storage/archive_meta.hpp"
#include "storage/model_store.hpp"
#include "tools/cli/commands.hpp"

namespace asbuilt::cli {
namespace {

struct ExportModelOptions {
  std::string archive, output, format;
  std::optional<std::uint64_t> version;
  double chordal = 0.001;
  bool check = false, json = false;
};

Result<FeatureModel> ReadArchiveModel(const ExportModelOptions& o) {
  StoreOptions read;
  read.read_only = true;
  ASBUILT_ASSIGN_OR_RETURN(const auto store, OpenArchive(o.archive, read));
  ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, store->Snapshot());
  return ReadModel(snapshot, o.version);
}

// Reads the STEP back: as many solids as were exported, each valid, the total volume the same.
Result<nlohmann::json> CheckStep(const std::string& path, const ModelExportReport& report) {
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<StepSolid> solids, ReadStepSolids(path));
  double volume = 0;
  for (const StepSolid& s : solids) {
    const Status valid = s.solid.Check();
    if (!valid.ok()) return valid.WithContext(path + ": solid '" + s.name + "' reads back invalid");
    volume += s.solid.Volume();
  }
  if (solids.size() != report.exported)
    return Status::Internal(path + ": " + std::to_string(solids.size()) + " solids read back of " +
                            std::to_string(report.exported) + " written");
  const double relative = std::abs(volume - report.volume) / std::max(report.volume, 1e-30);
  if (relative > 1e-6)
    return Status::Internal(path + ": the solids read back hold " + std::to_string(volume) +
                            " m³ against " + std::to_string(report.volume) + " written");
  return nlohmann::json{
      {"solids", solids.size()}, {"volume", volume}, {"relative_error", relative}};
}

Status RunExportModel(const ExportModelOptions& o, const CommonOptions& common) {
  ASBUILT_ASSIGN_OR_RETURN(const ModelFileFormat format,
                           ParseModelFileFormat(o.format.empty() ? o.output : o.format));
  ASBUILT_ASSIGN_OR_RETURN(const FeatureModel model, ReadArchiveModel(o));
  ModelExportOptions options;
  options.model_name = o.archive;
  options.chordal_tolerance = o.chordal;
  ASBUILT_ASSIGN_OR_RETURN(const ModelExportReport report,
                           ExportModel(model.features, o.output, format, options));
  nlohmann::json out{{"output", o.output},          {"model_version", model.version},
                     {"features", report.features}, {"exported", report.exported},
                     {"consumed", report.consumed}, {"volume_m3", report.volume},
                     {"bytes", report.bytes}};
  if (format != ModelFileFormat::kStep) {
    out["triangles"] = report.triangles;
    out["vertices"] = report.vertices;
  }
  if (o.check) {
    if (format != ModelFileFormat::kStep)
      return Status::InvalidArgument("--check reads a STEP export back; this one is a mesh");
    ASBUILT_ASSIGN_OR_RETURN(out["check"], CheckStep(o.output, report));
  }
  if (o.json) {
    std::printf("%s\n", out.dump(2).c_str());
  } else if (!common.quiet) {
    std::fprintf(stderr, "%s: %llu of %llu features as solids (%llu inside Booleans), %.6g m³%s\n",
                 o.output.c_str(), static_cast<unsigned long long>(report.exported),
                 static_cast<unsigned long long>(report.features),
                 static_cast<unsigned long long>(report.consumed), report.volume,
                 o.check ? "; read back valid, volumes equal" : "");
  }
  return Status::Ok();
}

}  // namespace

void AddExportModelCommand(CLI::App& app, Invocation& invocation) {
  auto o = std::make_shared<ExportModelOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "export-model",
      "Write the archive's feature model as a STEP assembly (AP214: each feature a named solid "
      "with its type and standard size) or a triangle mesh (STL, OBJ, OFF, PLY)",
      [o, &invocation]() -> Status { return RunExportModel(*o, invocation.common); });
  command->add_option("archive", o->archive, "Archive directory")->required();
  command
      ->add_option("-o,--output", o->output,
                   "plant.step|.stp|.stl|.obj|.off|.ply (- for a mesh on stdout)")
      ->required();
  command->add_option("--format", o->format, "step|stl|obj|off|ply (default: from the extension)");
  command->add_option("--version", o->version, "A past version of the model (default: the head)");
  command->add_option("--chordal", o->chordal, "Mesh formats: chordal tolerance, metres")
      ->check(CLI::Range(1e-6, 1.0));
  command->add_flag("--check", o->check,
                    "Read the STEP back and compare its solids (validity, volumes) with the model");
  command->add_flag("--json", o->json, "Print what was written as JSON");
}

}  // namespace asbuilt::cli
