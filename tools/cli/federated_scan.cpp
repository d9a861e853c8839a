#include "tools/cli/federated_scan.hpp"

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

}  // namespace asbuilt::cli
