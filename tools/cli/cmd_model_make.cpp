// The subcommands of `asbuilt model` that make features from data (seed 000 §5.3.2):
//   auto      the model_auto job (algorithms/jobs/model_auto_job.hpp): detect, model the piping;
//             over shards or with --cluster, tools/cli/model_auto_cluster.hpp
//   from-fit  a pipe from a detected cylinder, a flange from a plane and 3 rim points, a prism
//             from a plane and a traced polygon (algorithms/model/construct/construct.hpp), a
//             steel member from the plane of a face and its two ends (construct/steel_member.hpp)
//   connect   an elbow, tee or reducer between two pipes, the pipes trimmed to its ports
//   resize    pipes, elbows and flanges to the next standard size up or down
// Each edit is one model version (tools/cli/model_subcommands.hpp ApplyModelEditFromCli).
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>

#include "algorithms/jobs/model_auto_job.hpp"
#include "algorithms/jobs/primitive_json.hpp"
#include "algorithms/model/construct/auto_model.hpp"
#include "algorithms/model/construct/construct.hpp"
#include "algorithms/model/construct/ports.hpp"
#include "algorithms/model/construct/world_primitives.hpp"
#include "storage/archive_meta.hpp"
#include "tools/cli/cluster_command.hpp"
#include "tools/cli/interrupt.hpp"
#include "tools/cli/model_auto_cluster.hpp"
#include "tools/cli/model_make.hpp"
#include "tools/cli/model_subcommands.hpp"
#include "tools/cli/parameter_options.hpp"

namespace asbuilt::cli {
namespace {

// ---- auto -----------------------------------------------------------------------------------

struct AutoOptions {
  std::string scan, cluster;
  bool json = false;
  std::shared_ptr<ParameterOptions> parameters;
};

ModelAction AddAuto(CLI::App& sub, const ModelCliPtr& cli) {
  auto o = std::make_shared<AutoOptions>();
  sub.add_option("--scan", o->scan, "Scan id or name (default: every scan)");
  sub.add_flag("--json", o->json, "Print the result (counts, unexplained, features) as JSON");
  sub.add_option("--cluster", o->cluster,
                 "Detect across workers (tools/cluster/README.md): local:N starts N MPI workers "
                 "on this machine; mpi is one rank of a job started with mpirun. Each scan is "
                 "detected in the store that holds it; rank 0 joins the model and writes it");
  o->parameters = ParameterOptions::Add(sub, ModelAutoJobEntry().parameters);
  return [o, cli]() -> Status {
    JobOptions options;
    options.scan = o->scan;
    options.threads = cli->common->EffectiveThreads();
    options.memory_bytes = cli->common->memory_bytes;
    options.progress = cli->common->progress;
    ASBUILT_ASSIGN_OR_RETURN(const bool sharded, HasShards(cli->archive));
    if (!o->cluster.empty() || sharded)
      return RunModelAutoAcrossStores({cli->archive, o->scan, o->cluster, o->parameters->Texts(),
                                       options, o->json, cli->common->quiet},
                                      *cli->invocation);
    Result<JobResult> result = Status::Internal("not run");
    {
      const InterruptFlag interrupt;
      result = RunJob(cli->archive, ModelAutoJobEntry(), o->parameters->Texts(), options,
                      interrupt.flag(), nullptr);
    }
    if (!result.ok()) return result.status();
    if (o->json) std::printf("%s\n", nlohmann::json::parse(result->json).dump(2).c_str());
    if (!cli->common->quiet) std::fputs(result->summary.c_str(), stderr);
    return Status::Ok();
  };
}

// ---- connect --------------------------------------------------------------------------------

struct ConnectOptions {
  std::vector<std::uint64_t> ids;
  bool short_radius = false, json = false;
};

ModelAction AddConnect(CLI::App& sub, const ModelCliPtr& cli) {
  auto o = std::make_shared<ConnectOptions>();
  sub.add_option("ids", o->ids, "The two pipes to join")->required()->expected(2);
  sub.add_flag("--short-radius", o->short_radius, "An elbow of short radius (1.0 D)");
  sub.add_flag("--json", o->json, "Print the version and the features made as JSON");
  return [o, cli]() -> Status {
    return ApplyModelEditFromCli(
        *cli, o->json, [o](const FeatureModel& model, const ModelHead& head) -> Result<ModelEdit> {
          return ConnectEdit(model, head, o->ids[0], o->ids[1], o->short_radius);
        });
  };
}

// ---- resize ---------------------------------------------------------------------------------

struct ResizeOptions {
  std::vector<std::uint64_t> ids;
  int step = 1;
  bool json = false;
};

ModelAction AddResize(CLI::App& sub, const ModelCliPtr& cli) {
  auto o = std::make_shared<ResizeOptions>();
  sub.add_option("ids", o->ids, "Pipes, elbows or flanges to resize")->required();
  sub.add_option("--step", o->step, "Standard sizes up (+1, +2) or down (-1)")
      ->check(CLI::Range(-10, 10));
  sub.add_flag("--json", o->json, "Print the version and the features changed as JSON");
  return [o, cli]() -> Status {
    if (o->step == 0) return Status::InvalidArgument("resize: --step 0 changes nothing");
    return ApplyModelEditFromCli(
        *cli, o->json, [o](const FeatureModel& model, const ModelHead&) -> Result<ModelEdit> {
          return ResizeEdit(model, o->ids, o->step);
        });
  };
}

// ---- from-fit -------------------------------------------------------------------------------

struct FromFitOptions {
  std::string file;
  FromFitRequest request;
  bool json = false;
};

ModelAction AddFromFit(CLI::App& sub, const ModelCliPtr& cli) {
  auto o = std::make_shared<FromFitOptions>();
  sub.add_option("--surface", o->file, "detect -o FILE or fit --json FILE")->required();
  sub.add_option("--primitive", o->request.primitive, "The primitive's id in a detection");
  sub.add_option("--scan", o->request.scan, "The scan it was fitted on (default: the file's)");
  sub.add_option("--as", o->request.as,
                 "pipe (a cylinder), flange (a plane + 3 --rim), prism (a plane + --trace), steel "
                 "(a plane of a member's face + 2 --trace, its ends, + --section)");
  sub.add_option("--rim", o->request.rim, "x,y,z (world) on the flange's rim; three of them");
  sub.add_option("--trace", o->request.trace,
                 "x,y,z (world): the prism's polygon, in order; steel: its two ends on the face");
  sub.add_option("--section", o->request.section,
                 "Steel: the catalogue section (\"H 300x300x10x15\", \"W12x65\", \"SQ 80\")");
  sub.add_option("--face", o->request.face,
                 "Steel: the face fitted, flange (its outer face) or web (default flange)");
  sub.add_option("--thickness", o->request.thickness, "The prism's thickness, metres");
  sub.add_option("--snap-degrees", o->request.snap_degrees,
                 "Edges this near a right angle become one");
  sub.add_option("--kind", o->request.kind, "Flange: slip-on, weld-neck (with --hub-*), blind");
  sub.add_option("--hub-diameter", o->request.hub_diameter, "Weld-neck hub diameter, metres");
  sub.add_option("--hub-length", o->request.hub_length, "Weld-neck hub length, metres");
  sub.add_option("--name", o->request.name, "The feature's name");
  sub.add_flag("--json", o->json, "Print the version and the feature as JSON");
  return [o, cli]() -> Status {
    std::ifstream in(o->file);
    if (!in) return Status::NotFound(o->file + ": cannot open");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASBUILT_ASSIGN_OR_RETURN(const FitSurface fs, ReadFitSurface(text, o->file, o->request));
    return ApplyModelEditFromCli(
        *cli, o->json,
        [o, fs, cli](const FeatureModel& model, const ModelHead& head) -> Result<ModelEdit> {
          StoreOptions read;
          read.read_only = true;
          ASBUILT_ASSIGN_OR_RETURN(const auto store, OpenArchive(cli->archive, read));
          ASBUILT_ASSIGN_OR_RETURN(const std::vector<ScanInfo> scans, ReadScans(*store));
          return FromFitEdit(model, head, scans, fs, o->request, o->file);
        });
  };
}

constexpr ModelSubcommand kMakeSubcommands[] = {
    {"auto", "Detect primitives and model the piping: pipes, flanges, elbows, tees, reducers",
     AddAuto},
    {"from-fit",
     "A pipe, flange, prism or steel member from a detected or fitted surface (--surface FILE)",
     AddFromFit},
    {"connect", "Join two pipes by an elbow, tee or reducer, trimming them to its ports",
     AddConnect},
    {"resize", "Pipes, elbows and flanges to the next standard size (--step -1: smaller)",
     AddResize},
};

}  // namespace

std::span<const ModelSubcommand> ModelMakeSubcommands() {
  return kMakeSubcommands;
}

}  // namespace asbuilt::cli
