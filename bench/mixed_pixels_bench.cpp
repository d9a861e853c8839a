// asbuilt_bench_mixed --archive A --labels L.bin
//
// The mixed-pixel flag of a simulated archive (`asbuilt mixed A` run first) against the
// simulator's truth of the cells it mixed (tests/support/mixed_truth.hpp), every scan against its
// station of the labels file. Prints one JSON object: returns, truth-mixed cells, flagged cells,
// both, precision, recall, and the cells at silhouettes flagged.
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/mixed_truth.hpp"

int main(int argc, char** argv) {
  std::string archive, labels;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--archive") == 0) archive = argv[i + 1];
    if (std::strcmp(argv[i], "--labels") == 0) labels = argv[i + 1];
  }
  if (archive.empty() || labels.empty()) {
    std::fprintf(stderr, "usage: asbuilt_bench_mixed --archive A --labels L.bin\n");
    return 2;
  }
  const auto score = asbuilt::testing::ScoreMixedPixels(archive, labels);
  if (!score.ok()) {
    std::fprintf(stderr, "asbuilt_bench_mixed: %s\n", score.status().ToString().c_str());
    return 1;
  }
  const nlohmann::json out = {
      {"returns", score->returns},       {"mixed", score->mixed},
      {"flagged", score->flagged},       {"flagged_mixed", score->flagged_mixed},
      {"precision", score->precision()}, {"recall", score->recall()},
      {"edge_cells", score->edge_cells}, {"flagged_edge_cells", score->flagged_edge_cells}};
  std::printf("%s\n", out.dump(1).c_str());
  return 0;
}
