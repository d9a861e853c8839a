// An archive on read-only media, or another user's (issue 18 item 7), as a user meets it: nobody
// may write it (chmod -R a-w; as root the commands run as `nobody`, since root writes through
// permission bits), and info, export-points, image and serve read it all the same.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/support/read_only_tree.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/server_process.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::RunCommand;
using testing::TempDir;

// `asbuilt args...` as another user when this process is root.
std::vector<std::string> AsReader(std::vector<std::string> args) {
  std::vector<std::string> argv;
  if (geteuid() == 0)
    argv = {"/usr/bin/setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"};
  argv.push_back(ASBUILT_CLI);
  argv.insert(argv.end(), args.begin(), args.end());
  return argv;
}

TEST(ReadOnlyCli, AnArchiveNoOneCanWriteServesInfoExportImageAndServe) {
  if (geteuid() == 0 && !std::filesystem::exists("/usr/bin/setpriv"))
    GTEST_SKIP() << "running as root without setpriv: cannot read as another user";
  TempDir dir;
  ASSERT_EQ(
      Cli({"simulate", "--scene", "pipe-rack", "--grid", "256x128", "-o", dir.Sub("s.ptx"), "-q"})
          .exit_code,
      0);
  ASSERT_EQ(Cli({"ingest", dir.Sub("a"), dir.Sub("s.ptx"), "-q"}).exit_code, 0);
  // Where the reader may write its outputs.
  std::filesystem::create_directory(dir.Sub("out"));
  chmod(dir.Sub("out").c_str(), 0777);
  const auto written = std::filesystem::last_write_time(dir.Sub("a/data.mdb"));
  const auto size = std::filesystem::file_size(dir.Sub("a/data.mdb"));
  testing::MakeReadOnly(dir.Sub("a"));
  chmod(dir.Sub("out").c_str(), 0777);

  const auto info = RunCommand(AsReader({"info", dir.Sub("a"), "--json"}));
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_EQ(nlohmann::json::parse(info.out)["scans"].size(), 1u);
  const auto exported = RunCommand(
      AsReader({"export-points", dir.Sub("a"), "--scan", "0", "-o", dir.Sub("out/p.ply")}));
  EXPECT_EQ(exported.exit_code, 0) << exported.err;
  const auto image =
      RunCommand(AsReader({"image", dir.Sub("a"), "--scan", "0", "-o", dir.Sub("out/r.png")}));
  EXPECT_EQ(image.exit_code, 0) << image.err;
  EXPECT_TRUE(std::filesystem::exists(dir.Sub("out/r.png")));
  {
    testing::ServerProcess server(AsReader({"serve", dir.Sub("a"), "--listen", "127.0.0.1:0"}),
                                  dir.Sub("out/serve.err"));
    const auto remote = Cli({"query", server.address(), "info", "--json"});
    ASSERT_EQ(remote.exit_code, 0) << remote.err;
    EXPECT_EQ(nlohmann::json::parse(remote.out)["scans"].size(), 1u);
  }
  // Nothing was written into the archive.
  EXPECT_EQ(std::filesystem::last_write_time(dir.Sub("a/data.mdb")), written);
  EXPECT_EQ(std::filesystem::file_size(dir.Sub("a/data.mdb")), size);
  testing::MakeWritable(dir.Sub("a"));
}

}  // namespace
}  // namespace asbuilt
