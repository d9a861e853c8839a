#include "engine/archive/shard_check.hpp"

#include <filesystem>

#include "engine/archive/archive_verify.hpp"
#include "storage/archive_meta.hpp"
#include "storage/shard_catalogue.hpp"

namespace asbuilt {

Result<std::string> DropShardFailingVerify(const std::string& archive, std::uint32_t shard) {
  const std::string directory = ShardDirectory(archive, shard);
  std::error_code error;
  if (!std::filesystem::exists(directory + "/data.mdb", error)) return std::string();
  std::string first;
  std::size_t problems = 0;
  {
    auto store = OpenArchive(directory, {.read_only = true});
    if (!store.ok() && store.status().code() != StatusCode::kCorruption) return store.status();
    if (!store.ok()) {
      first = store.status().message();
      problems = 1;
    } else {
      ASBUILT_ASSIGN_OR_RETURN(const VerifyReport report, VerifyArchive(**store));
      problems = report.meta_problems.size() + report.tile_problems.size();
      if (!report.meta_problems.empty())
        first = report.meta_problems.front();
      else if (!report.tile_problems.empty())
        first = report.tile_problems.front().where + ": " + report.tile_problems.front().problem;
    }
  }  // closed before it goes
  if (problems == 0) return std::string();
  std::filesystem::remove_all(directory, error);
  if (error) return Status::IoError(directory + ": " + error.message());
  return "shard " + std::to_string(shard) + " (" + directory +
         ") fails verify: " + std::to_string(problems) + " problem(s), the first " + first +
         "; dropped, its partitions are ingested again\n";
}

}  // namespace asbuilt
