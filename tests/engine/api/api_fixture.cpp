#include "tests/engine/api/api_fixture.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "engine/ingest/ingest.hpp"
#include "engine/visit/visitor_job.hpp"
#include "tests/engine/api/test_visitor.hpp"
#include "tests/support/ptx_fixture.hpp"

namespace asbuilt::testing {
namespace {

[[noreturn]] void Die(const std::string& what) {
  std::fprintf(stderr, "test archive: %s\n", what.c_str());
  std::abort();
}

}  // namespace

void BuildTestArchive(const std::string& directory) {
  PtxScanSpec a;
  a.columns = 96;
  a.rows = 64;
  a.seed = 11;
  PtxScanSpec b;
  b.columns = 80;
  b.rows = 48;
  b.seed = 12;
  b.colour = true;
  const double c = std::cos(0.5), s = std::sin(0.5);
  b.pose = {c, -s, 0, 4.5, s, c, 0, -2.0, 0, 0, 1, 0.75, 0, 0, 0, 1};
  const std::string ptx = directory + ".ptx";
  WritePtxFile(ptx, {a, b});
  IngestOptions ingest;
  ingest.archive = directory;
  ingest.files = {ptx};
  ingest.tile_size = 16;
  ingest.progress = ProgressMode::kNone;
  auto report = Ingest(ingest, nullptr);
  if (!report.ok()) Die(report.status().ToString());
  auto copy = MakeVisitor(TestVisitors(), "copy_intensity", {});
  auto mesh = MakeVisitor(TestVisitors(), "quad_mesh", {});
  if (!copy.ok() || !mesh.ok()) Die("the test visitors do not build");
  VisitorJobOptions job;
  job.archive = directory;
  job.progress = ProgressMode::kNone;
  auto ran = RunVisitorJob(job, {copy->get(), mesh->get()}, nullptr);
  if (!ran.ok()) Die(ran.status().ToString());
}

std::unique_ptr<ServerProcess> StartTestServer(const std::string& archive,
                                               const std::vector<std::string>& extra,
                                               const std::string& stderr_path) {
  std::vector<std::string> argv{ASBUILT_API_TEST_SERVER, archive};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return std::make_unique<ServerProcess>(argv, stderr_path);
}

}  // namespace asbuilt::testing
