#include "tools/cli/federated_scan.hpp"

#include "storage/shard_catalogue.hpp"

namespace asbuilt::cli {

Result<FederatedArchive> OpenFederatedReadOnly(const std::string& archive) {
  StoreOptions options;
  options.read_only = true;
  return FederatedArchive::Open(archive, options);
}

Result<FederatedScan> OpenFederatedScan(const std::string& archive, const std::string& scan) {
  FederatedScan opened;
  ASBUILT_ASSIGN_OR_RETURN(opened.archive, OpenFederatedReadOnly(archive));
  ASBUILT_ASSIGN_OR_RETURN(opened.located, opened.archive.FindScan(scan));
  return opened;
}

Status RequireMergedArchive(const std::string& archive, const std::string& command) {
  ASBUILT_ASSIGN_OR_RETURN(const std::optional<ShardCatalogue> catalogue, ReadCatalogue(archive));
  if (!catalogue || catalogue->shards == 0) return Status::Ok();
  return Status::Unsupported("`asbuilt " + command + "` works on one store, and " + archive +
                             " holds " + std::to_string(catalogue->shards) +
                             " unmerged shard(s) of a --cluster job whose scans that store does "
                             "not list: run `asbuilt merge " +
                             archive + "` first");
}

}  // namespace asbuilt::cli
