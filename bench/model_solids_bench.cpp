// The model's solids end to end (issue 20's "200 features made, connected and exported"): N
// features of a pipe rack (pipes, elbows, weld-neck flanges, tees, H beams) made into B-reps,
// checked, exported as a STEP assembly, read back and compared volume by volume, and the same
// model as STL. Target: < 30 s for 200 features on the 2-core machine.
//
// asbuilt_bench_model_solids [--features N] [--dir DIR] [--repeat R]: each phase's best of R
// rounds.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "algorithms/model/solids/model_export.hpp"

namespace asbuilt {
namespace {

struct Size {
  const char* nps;
  double od, wall, flange_od, flange_t, hub_d;
};
// ASME B36.10M STD pipes and B16.5 class 150 weld-neck flanges (metres).
constexpr Size kSizes[] = {{"NPS 2", 0.0603, 0.00391, 0.152, 0.0191, 0.078},
                           {"NPS 4", 0.1143, 0.00602, 0.229, 0.0238, 0.135},
                           {"NPS 6", 0.1683, 0.00711, 0.279, 0.0254, 0.192},
                           {"NPS 8", 0.2191, 0.00818, 0.343, 0.0286, 0.246}};

Feature Part(std::uint64_t id, std::string name, FeatureGeometry geometry, const char* standard,
             const char* size) {
  Feature feature;
  feature.id = id;
  feature.name = std::move(name);
  feature.geometry = std::move(geometry);
  feature.standard = {standard, size, ""};
  return feature;
}

// Lines of five parts: a pipe along x, a 90° long-radius elbow turning it up, a flange at its
// start, a tee on a parallel run, and an H beam under the rack.
std::vector<Feature> Rack(int count) {
  std::vector<Feature> model;
  for (int line = 0; model.size() < static_cast<std::size_t>(count); ++line) {
    const Size& s = kSizes[line % 4];
    const double y = 0.6 * line, length = 3 + line % 5;
    const std::string tag = "line " + std::to_string(line) + " ";
    const double bend = 1.5 * s.od;  // long radius: 1.5 D
    const auto id = [&] { return static_cast<std::uint64_t>(model.size() + 1); };
    model.push_back(Part(id(), tag + "pipe", PipeFeature{{0, y, 2}, {length, y, 2}, s.od, s.wall},
                         "ASME B36.10M", s.nps));
    model.push_back(
        Part(id(), tag + "elbow",
             ElbowFeature{
                 {length, y, 2 + bend}, {0, -1, 0}, {0, 0, -1}, bend, std::numbers::pi / 2, s.od},
             "ASME B16.9", s.nps));
    model.push_back(Part(id(), tag + "flange",
                         FlangeFeature{{-s.flange_t - 0.05, y, 2},
                                       {1, 0, 0},
                                       FlangeKind::kWeldNeck,
                                       s.flange_od,
                                       s.flange_t,
                                       s.od - 2 * s.wall,
                                       s.hub_d,
                                       0.05},
                         "ASME B16.5", s.nps));
    model.push_back(
        Part(id(), tag + "tee",
             TeeFeature{{0, y, 3}, {1, y, 3}, {0.5, y, 3}, {0.5, y, 3.4}, s.od, s.od * 0.75},
             "ASME B16.9", s.nps));
    model.push_back(Part(
        id(), tag + "beam",
        SteelFeature{{0, y, 1}, {length, y, 1}, {0, 0, 1}, SectionKind::kH, 0.2, 0.2, 0.008, 0.012},
        "JIS G 3192", "H 200x200x8x12"));
  }
  model.resize(static_cast<std::size_t>(count));
  return model;
}

double Best(int repeat, const std::function<void()>& phase) {
  double best = 1e300;
  for (int r = 0; r < repeat; ++r) {
    const auto start = std::chrono::steady_clock::now();
    phase();
    best = std::min(
        best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  return best;
}

[[noreturn]] void Fail(const Status& status) {
  std::fprintf(stderr, "model_solids_bench: %s\n", status.ToString().c_str());
  std::exit(1);
}

int Run(int features, const std::string& dir, int repeat) {
  std::filesystem::create_directories(dir);
  const std::vector<Feature> model = Rack(features);
  const std::string step = dir + "/rack.step", stl = dir + "/rack.stl";
  std::vector<Solid> solids;
  const double make = Best(repeat, [&] {
    solids.clear();
    for (const Feature& feature : model) {
      auto solid = MakeSolid(feature, model);
      if (!solid.ok()) Fail(solid.status());
      solids.push_back(std::move(solid).value());
    }
  });
  const double check = Best(repeat, [&] {
    for (const Solid& solid : solids)
      if (Status status = solid.Check(); !status.ok()) Fail(status);
  });
  ModelExportReport report;
  const double write = Best(repeat, [&] {
    auto written = ExportModel(model, step, ModelFileFormat::kStep);
    if (!written.ok()) Fail(written.status());
    report = *written;
  });
  std::vector<StepSolid> back;
  const double read = Best(repeat, [&] {
    auto solids_back = ReadStepSolids(step);
    if (!solids_back.ok()) Fail(solids_back.status());
    back = std::move(solids_back).value();
  });
  double worst = 0;
  int invalid = 0;
  const double verify = Best(1, [&] {
    for (std::size_t i = 0; i < back.size() && i < solids.size(); ++i) {
      worst = std::max(worst, std::abs(back[i].solid.Volume() / solids[i].Volume() - 1));
      invalid += back[i].solid.Check().ok() ? 0 : 1;
    }
  });
  ModelExportReport mesh;
  const double stl_time = Best(repeat, [&] {
    auto written = ExportModel(model, stl, ModelFileFormat::kStl);
    if (!written.ok()) Fail(written.status());
    mesh = *written;
  });
  std::printf("features                 %d (%zu solids read back, %d invalid)\n", features,
              back.size(), invalid);
  std::printf("make solids              %.3f s (%.2f ms per feature)\n", make,
              1e3 * make / features);
  std::printf("check (BRepCheck)        %.3f s\n", check);
  std::printf("export STEP (make+write) %.3f s, %.1f MB\n", write, report.bytes / 1e6);
  std::printf("read STEP back           %.3f s\n", read);
  std::printf("verify volumes + check   %.3f s, worst relative volume difference %.2e\n", verify,
              worst);
  std::printf("made, checked, exported, read back and verified: %.3f s (target < 30 s)\n",
              make + check + write + read + verify);
  std::printf("export STL at 1 mm       %.3f s, %llu triangles, %.1f MB\n", stl_time,
              static_cast<unsigned long long>(mesh.triangles), mesh.bytes / 1e6);
  return back.size() == solids.size() && invalid == 0 && worst < 1e-6 ? 0 : 1;
}

}  // namespace
}  // namespace asbuilt

int main(int argc, char** argv) {
  int features = 200, repeat = 1;
  std::string dir = std::filesystem::temp_directory_path().string() + "/asbuilt_model_solids_bench";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--features")
      features = std::atoi(argv[i + 1]);
    else if (flag == "--dir")
      dir = argv[i + 1];
    else if (flag == "--repeat")
      repeat = std::max(1, std::atoi(argv[i + 1]));
    else {
      std::fprintf(stderr, "usage: %s [--features N] [--dir DIR] [--repeat R]\n", argv[0]);
      return 2;
    }
  }
  if (features < 1) return 2;
  return asbuilt::Run(features, dir, repeat);
}
