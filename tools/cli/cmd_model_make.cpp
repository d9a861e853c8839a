// The subcommands of `asbuilt model` that make features from data (seed 000 §5.3.2):
//   auto      the model_auto job (algorithms/jobs/model_auto_job.hpp): detect, model the piping
//   from-fit  a pipe from a detected cylinder, a flange from a plane and 3 rim points, a prism
//             from a plane and a traced polygon (algorithms/model/construct/construct.hpp)
//   connect   an elbow, tee or reducer between two pipes, the pipes trimmed to its ports
//   resize    pipes, elbows and flanges to the next standard size up or down
// Each edit is one model version (tools/cli/model_subcommands.hpp ApplyModelEditFromCli).
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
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
#include "tools/cli/interrupt.hpp"
#include "tools/cli/model_subcommands.hpp"
#include "tools/cli/parameter_options.hpp"

namespace asbuilt::cli {
namespace {

std::string NameOf(const Feature& f) {
  return std::string(FeatureTypeName(f.geometry)) + (f.standard.size.empty() ? "" : " ") +
         f.standard.size + " #" + std::to_string(f.id);
}

// Connections are where ports meet: `changed` features lose theirs and every reference to them,
// then gain those their ports now make; `features` is the whole model after the edit. Returns the
// ids of the features whose connections changed.
std::set<std::uint64_t> Reconnect(std::vector<Feature>& features,
                                  const std::set<std::uint64_t>& changed) {
  std::set<std::uint64_t> touched = changed;
  for (Feature& f : features) {
    if (changed.count(f.id)) {
      f.connections.clear();
      continue;
    }
    const auto before = f.connections.size();
    std::erase_if(f.connections, [&](const Connection& c) { return changed.count(c.other) > 0; });
    if (f.connections.size() != before) touched.insert(f.id);
  }
  for (Feature& a : features) {
    if (!changed.count(a.id)) continue;
    const auto ports_a = FeaturePorts(a);
    for (Feature& b : features) {
      if (b.id == a.id || (changed.count(b.id) && b.id < a.id)) continue;  // each pair once
      const auto ports_b = FeaturePorts(b);
      for (std::uint32_t i = 0; i < ports_a.size(); ++i)
        for (std::uint32_t k = 0; k < ports_b.size(); ++k)
          if (PortsMeet(ports_a[i], ports_b[k], 1e-5, 0.0175)) {
            a.connections.push_back({i, b.id, k});
            b.connections.push_back({k, a.id, i});
            touched.insert(b.id);
          }
    }
  }
  return touched;
}

// The edit that replaces, adds and removes features of `model` as `after` says, with
// connections recomputed around `changed`.
ModelEdit EditTo(const FeatureModel& model, std::vector<Feature> after,
                 const std::set<std::uint64_t>& changed, std::vector<std::uint64_t> removed,
                 std::string description) {
  const std::set<std::uint64_t> touched = Reconnect(after, changed);
  ModelEdit edit;
  edit.description = std::move(description);
  edit.removed = std::move(removed);
  for (const Feature& f : after) {
    if (!touched.count(f.id)) continue;
    (model.Find(f.id) ? edit.replaced : edit.added).push_back(f);
  }
  return edit;
}

Result<const StandardsCatalogue*> Catalogue() {
  return Standards();
}

// ---- auto -----------------------------------------------------------------------------------

struct AutoOptions {
  std::string scan;
  bool json = false;
  std::shared_ptr<ParameterOptions> parameters;
};

ModelAction AddAuto(CLI::App& sub, const ModelCliPtr& cli) {
  auto o = std::make_shared<AutoOptions>();
  sub.add_option("--scan", o->scan, "Scan id or name (default: every scan)");
  sub.add_flag("--json", o->json, "Print the result (counts, unexplained, features) as JSON");
  o->parameters = ParameterOptions::Add(sub, ModelAutoJobEntry().parameters);
  return [o, cli]() -> Status {
    JobOptions options;
    options.scan = o->scan;
    options.threads = cli->common->EffectiveThreads();
    options.memory_bytes = cli->common->memory_bytes;
    options.progress = cli->common->progress;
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

struct Joined {
  Feature fitting;
  std::vector<std::pair<std::uint64_t, PipeFeature>> trimmed;  // existing pipes, new geometry
  std::optional<PipeFeature> extra;                            // a tee's run after it
  std::optional<std::uint64_t> removed;                        // a run the tee took whole
};

Result<Joined> Join(const Feature& a, const Feature& b, const ConstructOptions& options) {
  ASBUILT_ASSIGN_OR_RETURN(const StandardsCatalogue* catalogue, Catalogue());
  std::string why;
  if (auto elbow = ElbowFromPipes(a, b, *catalogue, options); elbow.ok())
    return Joined{elbow->elbow, {{a.id, elbow->a}, {b.id, elbow->b}}, {}, {}};
  else
    why += "elbow: " + elbow.status().message();
  for (const auto& [run, branch] : {std::pair{&a, &b}, std::pair{&b, &a}}) {
    auto tee = TeeFromPipes(*run, *branch, *catalogue, options);
    if (!tee.ok()) {
      why += "; tee (run " + std::to_string(run->id) + "): " + tee.status().message();
      continue;
    }
    Joined joined{tee->tee, {{branch->id, tee->branch}}, {}, {}};
    if (tee->run_before) {
      joined.trimmed.push_back({run->id, *tee->run_before});
      joined.extra = tee->run_after;
    } else if (tee->run_after) {
      joined.trimmed.push_back({run->id, *tee->run_after});
    } else {
      joined.removed = run->id;
    }
    return joined;
  }
  if (auto reducer = ReducerFromPipes(a, b, *catalogue, options); reducer.ok()) {
    const bool a_large = std::get<PipeFeature>(a.geometry).outer_diameter >
                         std::get<PipeFeature>(b.geometry).outer_diameter;
    return Joined{reducer->reducer,
                  {{a.id, a_large ? reducer->large : reducer->small},
                   {b.id, a_large ? reducer->small : reducer->large}},
                  {},
                  {}};
  } else {
    why += "; reducer: " + reducer.status().message();
  }
  return Status::InvalidArgument("no fitting joins features " + std::to_string(a.id) + " and " +
                                 std::to_string(b.id) + " (" + why + ")");
}

ModelAction AddConnect(CLI::App& sub, const ModelCliPtr& cli) {
  auto o = std::make_shared<ConnectOptions>();
  sub.add_option("ids", o->ids, "The two pipes to join")->required()->expected(2);
  sub.add_flag("--short-radius", o->short_radius, "An elbow of short radius (1.0 D)");
  sub.add_flag("--json", o->json, "Print the version and the features made as JSON");
  return [o, cli]() -> Status {
    return ApplyModelEditFromCli(
        *cli, o->json, [o](const FeatureModel& model, const ModelHead& head) -> Result<ModelEdit> {
          const Feature* a = model.Find(o->ids[0]);
          const Feature* b = model.Find(o->ids[1]);
          for (const auto& [f, id] : {std::pair{a, o->ids[0]}, std::pair{b, o->ids[1]}})
            if (f == nullptr)
              return Status::InvalidArgument("connect: no feature " + std::to_string(id));
          ConstructOptions options;
          options.short_radius = o->short_radius;
          ASBUILT_ASSIGN_OR_RETURN(Joined joined, Join(*a, *b, options));
          std::vector<Feature> after = model.features;
          std::set<std::uint64_t> changed;
          for (Feature& f : after)
            for (const auto& [id, pipe] : joined.trimmed)
              if (f.id == id) f.geometry = pipe, changed.insert(id);
          std::uint64_t next = head.next_feature_id;
          joined.fitting.id = next++;
          joined.fitting.sources = a->sources;
          joined.fitting.sources.insert(joined.fitting.sources.end(), b->sources.begin(),
                                        b->sources.end());
          joined.fitting.name = NameOf(joined.fitting);
          changed.insert(joined.fitting.id);
          const std::string description = "connect " + std::to_string(a->id) + " and " +
                                          std::to_string(b->id) + " by " +
                                          std::string(FeatureTypeName(joined.fitting.geometry));
          after.push_back(joined.fitting);
          if (joined.extra) {
            const Feature& run = *model.Find(joined.trimmed.back().first);
            Feature part = run;
            part.id = next++;
            part.geometry = *joined.extra;
            part.name = run.name.empty() ? NameOf(part) : run.name + " (after tee)";
            part.connections.clear();
            changed.insert(part.id);
            after.push_back(part);
          }
          std::vector<std::uint64_t> removed;
          if (joined.removed) {
            removed.push_back(*joined.removed);
            std::erase_if(after, [&](const Feature& f) { return f.id == *joined.removed; });
            changed.insert(*joined.removed);
          }
          return EditTo(model, std::move(after), changed, std::move(removed), description);
        });
  };
}

// ---- resize ---------------------------------------------------------------------------------

Result<PipeSize> SizeOfFeature(const StandardsCatalogue& catalogue, const Feature& f,
                               double diameter) {
  for (const auto& family : {catalogue.asme_pipes, catalogue.jis_pipes})
    for (const PipeSize& size : family)
      if (size.name == f.standard.size && size.standard == f.standard.standard) return size;
  return SnapPipeDiameter(catalogue, diameter, 0.003);
}

Result<Feature> Resized(const StandardsCatalogue& catalogue, const Feature& f, int step) {
  const auto next_of = [&](double diameter) -> Result<PipeSize> {
    ASBUILT_ASSIGN_OR_RETURN(const PipeSize size, SizeOfFeature(catalogue, f, diameter));
    const auto next = NextPipeSize(catalogue, size, step);
    if (!next)
      return Status::InvalidArgument(NameOf(f) + ": " + size.name + " is the " +
                                     (step > 0 ? "largest" : "smallest") + " size of " +
                                     size.standard);
    return *next;
  };
  Feature out = f;
  if (const auto* pipe = std::get_if<PipeFeature>(&f.geometry)) {
    ASBUILT_ASSIGN_OR_RETURN(const PipeSize next, next_of(pipe->outer_diameter));
    PipeFeature resized = *pipe;
    resized.outer_diameter = next.outer_diameter;
    out.geometry = resized;
    out.standard = {next.standard, next.name, f.standard.schedule};
  } else if (const auto* elbow = std::get_if<ElbowFeature>(&f.geometry)) {
    ASBUILT_ASSIGN_OR_RETURN(const PipeSize next, next_of(elbow->outer_diameter));
    const auto fitting = FittingFor(catalogue, next);
    if (!fitting) return Status::InvalidArgument("the fittings table has no " + next.name);
    ElbowFeature resized = *elbow;
    const bool short_radius = f.standard.schedule == "short radius";
    resized.bend_radius = short_radius ? fitting->elbow_short_radius : fitting->elbow_long_radius;
    resized.outer_diameter = next.outer_diameter;
    out.geometry = resized;
    out.standard = {"ASME B16.9", next.name, f.standard.schedule};
  } else if (const auto* flange = std::get_if<FlangeFeature>(&f.geometry)) {
    ASBUILT_ASSIGN_OR_RETURN(const PipeSize next, next_of(flange->bore_diameter));
    const auto size = FlangeFor(catalogue, next, f.standard.schedule);
    if (!size) return Status::InvalidArgument("the flange table has no " + next.name);
    FlangeFeature resized = *flange;
    resized.outer_diameter = size->outer_diameter;
    resized.thickness = size->thickness;
    resized.bore_diameter = next.outer_diameter;
    out.geometry = resized;
    out.standard = {size->standard, size->size, size->rating};
  } else {
    return Status::InvalidArgument("resize takes pipes, elbows and flanges; " + NameOf(f) +
                                   " is none (a tee or reducer: delete it and connect again)");
  }
  return out;
}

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
          ASBUILT_ASSIGN_OR_RETURN(const StandardsCatalogue* catalogue, Catalogue());
          ModelEdit edit;
          edit.description = "resize " + std::to_string(o->ids.size()) + " features by " +
                             std::to_string(o->step) + " sizes";
          for (std::uint64_t id : o->ids) {
            const Feature* f = model.Find(id);
            if (f == nullptr)
              return Status::InvalidArgument("resize: no feature " + std::to_string(id));
            ASBUILT_ASSIGN_OR_RETURN(Feature resized, Resized(*catalogue, *f, o->step));
            edit.replaced.push_back(std::move(resized));
          }
          return edit;
        });
  };
}

// ---- from-fit -------------------------------------------------------------------------------

struct FromFitOptions {
  std::string file, as = "pipe", name, kind = "slip-on";
  std::optional<std::uint32_t> primitive, scan;
  std::vector<std::string> rim, trace;
  double thickness = 0, hub_diameter = 0, hub_length = 0, snap_degrees = 5, sweep_degrees = 180;
  bool json = false;
};

// A surface of `asbuilt detect -o` (scans → primitives by id, with axial extents) or `asbuilt fit
// --json` (one surface at the top level), in its scan's frame.
struct FileSurface {
  Primitive surface;
  std::uint32_t scan = 0, label = 0;
  std::optional<std::pair<double, double>> extent;
  std::uint64_t points = 0;
};

Result<FileSurface> ReadFileSurface(const FromFitOptions& o) {
  std::ifstream in(o.file);
  if (!in) return Status::NotFound(o.file + ": cannot open");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded()) return Status::BadInput(o.file + ": not valid JSON");
  const nlohmann::json* p = &j;
  FileSurface out;
  if (j.contains("scans")) {
    if (!o.primitive)
      return Status::InvalidArgument(o.file + " is a detection: --primitive ID chooses a surface");
    p = nullptr;
    for (const auto& scan : j["scans"]) {
      if (o.scan && scan.value("scan", 0u) != *o.scan) continue;
      if (!scan.contains("primitives") || !scan["primitives"].is_array()) continue;
      for (const auto& q : scan["primitives"])  // by reference: p points into j
        if (q.value("id", 0u) == *o.primitive) {
          p = &q;
          out.scan = scan.value("scan", 0u);
        }
    }
    if (p == nullptr)
      return Status::BadInput(o.file + ": no primitive " + std::to_string(*o.primitive) +
                              (o.scan ? " in scan " + std::to_string(*o.scan) : std::string()));
    out.label = *o.primitive;
  } else {
    out.scan = o.scan ? *o.scan : j.value("scan", 0u);
  }
  ASBUILT_ASSIGN_OR_RETURN(out.surface, PrimitiveFromJson(*p));
  if (p->contains("axial_extent"))
    out.extent =
        std::pair{(*p)["axial_extent"][0].get<double>(), (*p)["axial_extent"][1].get<double>()};
  out.points = p->value("points", std::uint64_t{0});
  return out;
}

Result<std::vector<Vec3>> ParsePoints(const std::vector<std::string>& texts, const char* option) {
  std::vector<Vec3> points;
  for (const std::string& text : texts) {
    Vec3 v{};
    char tail = 0;
    if (std::sscanf(text.c_str(), "%lf,%lf,%lf%c", &v[0], &v[1], &v[2], &tail) != 3)
      return Status::InvalidArgument(std::string(option) + " '" + text +
                                     "' is not three comma-separated numbers x,y,z");
    points.push_back(v);
  }
  return points;
}

// An arch (seed 000 Fig 12): a torus sector of the fitted torus springing from the horizontal
// through its centre — start direction z × axis, so that the sweep rises — over --sweep-deg.
Result<Feature> ArchFromTorus(const FromFitOptions& o, const Primitive& torus) {
  if (torus.type != PrimitiveType::kTorus)
    return Status::InvalidArgument(o.file + ": an arch needs a torus, not a " +
                                   std::string(PrimitiveTypeName(torus.type)));
  const Vec3& n = torus.axis_dir;
  Vec3 start{-n[1], n[0], 0};  // z × n
  const double length = std::hypot(start[0], start[1]);
  if (length < 0.5)
    return Status::InvalidArgument(o.file +
                                   ": the torus's axis is not horizontal: no arch "
                                   "springs from its centre's level");
  for (double& c : start)
    c /= length;
  if (!(o.sweep_degrees > 0 && o.sweep_degrees <= 180))
    return Status::InvalidArgument("--sweep-deg must lie in (0, 180]");
  ElbowFeature arch{
      torus.center,          n, start, torus.major_radius, o.sweep_degrees * std::numbers::pi / 180,
      2 * torus.minor_radius};
  Feature f;
  f.geometry = arch;
  return f;
}

Result<Feature> FromFit(const FromFitOptions& o, const FileSurface& fs,
                        const std::array<double, 16>& pose) {
  ASBUILT_ASSIGN_OR_RETURN(const StandardsCatalogue* catalogue, Catalogue());
  const Primitive world = TransformPrimitive(fs.surface, pose);
  if (o.as == "pipe") {
    if (fs.surface.type != PrimitiveType::kCylinder)
      return Status::InvalidArgument(o.file + ": a pipe needs a cylinder, not a " +
                                     std::string(PrimitiveTypeName(fs.surface.type)));
    if (!fs.extent)
      return Status::InvalidArgument(o.file +
                                     ": the surface has no axial extent (a pipe is cut "
                                     "at its points' extent: use a detection's cylinder)");
    return PipeFromCylinder(world, fs.extent->first, fs.extent->second, *catalogue, {});
  }
  if (o.as == "cylinder") {  // a column or a vessel: a cylinder of its fitted diameter
    if (fs.surface.type != PrimitiveType::kCylinder || !fs.extent)
      return Status::InvalidArgument(o.file +
                                     ": a cylinder needs a detected cylinder (with its "
                                     "axial extent)");
    ConstructOptions loose;
    loose.allow_nonstandard = true;
    loose.snap_tolerance = 0;
    ASBUILT_ASSIGN_OR_RETURN(
        Feature f, PipeFromCylinder(world, fs.extent->first, fs.extent->second, *catalogue, loose));
    f.standard = {};
    return f;
  }
  if (o.as == "arch") return ArchFromTorus(o, world);
  if (o.as == "flange") {
    ASBUILT_ASSIGN_OR_RETURN(const std::vector<Vec3> rim, ParsePoints(o.rim, "--rim"));
    FlangeRequest request;
    if (o.kind == "weld-neck")
      request.kind = FlangeKind::kWeldNeck;
    else if (o.kind == "blind")
      request.kind = FlangeKind::kBlind;
    else if (o.kind != "slip-on")
      return Status::InvalidArgument("--kind '" + o.kind + "' (slip-on, weld-neck, blind)");
    request.hub_diameter = o.hub_diameter;
    request.hub_length = o.hub_length;
    return FlangeFromPlaneAndRim(world, rim, request, *catalogue, {});
  }
  if (o.as == "prism") {
    ASBUILT_ASSIGN_OR_RETURN(const std::vector<Vec3> trace, ParsePoints(o.trace, "--trace"));
    return PrismFromTrace(world, trace, o.thickness, o.snap_degrees);
  }
  return Status::InvalidArgument("--as '" + o.as + "' (pipe, cylinder, arch, flange, prism)");
}

ModelAction AddFromFit(CLI::App& sub, const ModelCliPtr& cli) {
  auto o = std::make_shared<FromFitOptions>();
  sub.add_option("--surface", o->file, "detect -o FILE or fit --json FILE")->required();
  sub.add_option("--primitive", o->primitive, "The primitive's id in a detection");
  sub.add_option("--scan", o->scan, "The scan it was fitted on (default: the file's)");
  sub.add_option("--as", o->as,
                 "pipe (a cylinder), flange (a plane + 3 --rim), prism (a plane + --trace)");
  sub.add_option("--rim", o->rim, "x,y,z (world) on the flange's rim; three of them");
  sub.add_option("--trace", o->trace, "x,y,z (world): the prism's polygon, in order");
  sub.add_option("--thickness", o->thickness, "The prism's thickness, metres");
  sub.add_option("--snap-degrees", o->snap_degrees, "Edges this near a right angle become one");
  sub.add_option("--kind", o->kind, "Flange: slip-on, weld-neck (with --hub-*), blind");
  sub.add_option("--hub-diameter", o->hub_diameter, "Weld-neck hub diameter, metres");
  sub.add_option("--hub-length", o->hub_length, "Weld-neck hub length, metres");
  sub.add_option("--name", o->name, "The feature's name");
  sub.add_flag("--json", o->json, "Print the version and the feature as JSON");
  return [o, cli]() -> Status {
    ASBUILT_ASSIGN_OR_RETURN(const FileSurface fs, ReadFileSurface(*o));
    return ApplyModelEditFromCli(
        *cli, o->json,
        [o, fs, cli](const FeatureModel& model, const ModelHead& head) -> Result<ModelEdit> {
          StoreOptions read;
          read.read_only = true;
          ASBUILT_ASSIGN_OR_RETURN(const auto store, OpenArchive(cli->archive, read));
          ASBUILT_ASSIGN_OR_RETURN(const std::vector<ScanInfo> scans, ReadScans(*store));
          const ScanInfo* scan = nullptr;
          for (const ScanInfo& s : scans)
            if (s.id == fs.scan) scan = &s;
          if (scan == nullptr)
            return Status::InvalidArgument(o->file + ": scan " + std::to_string(fs.scan) +
                                           " is not in " + cli->archive);
          ASBUILT_ASSIGN_OR_RETURN(Feature f, FromFit(*o, fs, scan->pose));
          f.id = head.next_feature_id;
          f.name = o->name.empty() ? NameOf(f) : o->name;
          f.sources = {{fs.scan, fs.label, fs.points}};
          std::vector<Feature> after = model.features;
          after.push_back(f);
          return EditTo(
              model, std::move(after), {f.id}, {},
              "from-fit " + std::string(FeatureTypeName(f.geometry)) + " " + std::to_string(f.id));
        });
  };
}

constexpr ModelSubcommand kMakeSubcommands[] = {
    {"auto", "Detect primitives and model the piping: pipes, flanges, elbows, tees, reducers",
     AddAuto},
    {"from-fit", "A pipe, flange or prism from a detected or fitted surface (--surface FILE)",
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
