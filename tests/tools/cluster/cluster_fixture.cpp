#include "tests/tools/cluster/cluster_fixture.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "tests/support/archive_dump.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt::testing {

// `asbuilt simulate` of `stations` pipe-rack stations, split into one PTX file a station.
std::vector<std::string> SimulatedScans(const TempDir& dir, int stations, const std::string& grid) {
  const std::string all = dir.Sub("all.ptx");
  const auto simulated = Cli({"simulate", "--scene", "pipe-rack", "--stations",
                              std::to_string(stations), "--grid", grid, "-o", all, "-q"});
  EXPECT_EQ(simulated.exit_code, 0) << simulated.err;
  std::ifstream in(all);
  std::vector<std::string> files;
  std::string line;
  while (std::getline(in, line)) {
    files.push_back(dir.Sub("scan" + std::to_string(files.size()) + ".ptx"));
    std::ofstream out(files.back());
    std::string rows;
    std::getline(in, rows);
    out << line << "\n" << rows << "\n";
    const std::uint64_t lines = 8 + std::stoull(line) * std::stoull(rows);
    for (std::uint64_t n = 0; n < lines && std::getline(in, line); ++n)
      out << line << "\n";
  }
  EXPECT_EQ(files.size(), static_cast<std::size_t>(stations));
  return files;
}

std::vector<std::string> IngestArgs(const std::string& archive,
                                    const std::vector<std::string>& files,
                                    std::vector<std::string> more) {
  std::vector<std::string> args = {"ingest", archive};
  args.insert(args.end(), files.begin(), files.end());
  for (const char* option : {"--tile", "32", "--memory", "64M", "--progress", "none"})
    args.push_back(option);
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

// `COMMAND ARCHIVE --memory 64M` and `more` (with --progress none unless `more` names one).
std::vector<std::string> Job(const std::string& command, const std::string& archive,
                             std::vector<std::string> more) {
  std::vector<std::string> args = {command, archive, "--memory", "64M"};
  if (std::find(more.begin(), more.end(), "--progress") == more.end())
    args.insert(args.end(), {"--progress", "none"});
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

std::vector<std::string> Cluster(const std::string& command, const std::string& archive,
                                 std::vector<std::string> more) {
  more.insert(more.begin(), {"--cluster", "local:4"});
  return Job(command, archive, std::move(more));
}

// Every tile, meta and ledger record of the two archives equal ("" when they are).
std::string Difference(const std::string& a, const std::string& b) {
  std::string difference = FirstDifference(DumpTilesAndMeta(a), DumpTilesAndMeta(b));
  if (difference.empty())
    difference = FirstDifference(DumpDatabase(a, Db::kLedger), DumpDatabase(b, Db::kLedger));
  return difference;
}

// The single-process archive: ingest, then each command.
std::string SingleProcess(const TempDir& dir, const std::vector<std::string>& files,
                          const std::vector<std::string>& commands, const std::string& name) {
  const std::string archive = dir.Sub(name);
  EXPECT_EQ(Cli(IngestArgs(archive, files)).exit_code, 0);
  for (const std::string& command : commands) {
    const auto run = Cli(Job(command, archive));
    EXPECT_EQ(run.exit_code, 0) << command << ": " << run.err;
  }
  return archive;
}

// An archive ingested by `workers` workers, then each command on 4 workers.
std::string Distributed(const TempDir& dir, const std::string& name,
                        const std::vector<std::string>& files,
                        const std::vector<std::string>& commands, int workers) {
  const std::string archive = dir.Sub(name);
  const auto ingest =
      Cli(IngestArgs(archive, files, {"--cluster", "local:" + std::to_string(workers)}));
  EXPECT_EQ(ingest.exit_code, 0) << ingest.err;
  for (const std::string& command : commands) {
    const auto run = Cli(Cluster(command, archive));
    EXPECT_EQ(run.exit_code, 0) << command << ": " << run.out << run.err;
  }
  return archive;
}

// The asbuilt processes mpirun started under `pid` (its ranks).
std::vector<pid_t> Ranks(pid_t pid) {
  std::map<pid_t, pid_t> parent;
  std::map<pid_t, std::string> name;
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string id = entry.path().filename().string();
    if (id.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(entry.path() / "stat");
    std::string text;
    std::getline(stat, text);
    const std::size_t close = text.rfind(')');
    if (close == std::string::npos) continue;
    char state = 0;
    int ppid = 0;
    std::istringstream rest(text.substr(close + 2));
    rest >> state >> ppid;
    const pid_t self = std::stoi(id);
    parent[self] = ppid;
    name[self] = text.substr(text.find('(') + 1, close - text.find('(') - 1);
  }
  std::vector<pid_t> ranks;
  for (const auto& [process, up] : parent)
    if (name[process] == "asbuilt" && name[up] == "mpirun" && parent[up] == pid)
      ranks.push_back(process);
  return ranks;
}

int MpiRank(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/environ", std::ios::binary);
  std::string entry;
  while (std::getline(in, entry, '\0'))
    if (entry.rfind("OMPI_COMM_WORLD_RANK=", 0) == 0) return std::stoi(entry.substr(21));
  return -1;
}

}  // namespace asbuilt::testing
