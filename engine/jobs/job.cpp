#include "engine/jobs/job.hpp"

#include <optional>

#include "engine/run/archive_lock.hpp"
#include "engine/run/first_error.hpp"
#include "storage/archive_meta.hpp"

namespace asbuilt {

Result<const JobEntry*> FindJob(std::span<const JobEntry> table, std::string_view name) {
  std::string names;
  for (const JobEntry& entry : table) {
    if (entry.name == name) return &entry;
    names += (names.empty() ? "" : ", ") + std::string(entry.name);
  }
  return Status::NotFound("no job '" + std::string(name) + "' (known: " + names + ")");
}

Result<std::vector<ScanInfo>> SelectScans(const TileStore& store, const std::string& scan) {
  ASBUILT_ASSIGN_OR_RETURN(std::vector<ScanInfo> scans, ReadScans(store));
  if (!scan.empty()) {
    ASBUILT_ASSIGN_OR_RETURN(ScanInfo chosen, FindScan(scans, scan));
    scans = {chosen};
  }
  if (scans.empty()) return Status::NotFound(store.directory() + ": holds no scan");
  return scans;
}

namespace {

Result<JobResult> RunValidated(TileStore& store, const JobEntry& job, const ParameterValues& values,
                               const JobOptions& options, const std::atomic<bool>* cancel,
                               const JobObserver* observer) {
  std::optional<ArchiveLock> lock;
  if (job.writes) {
    if (store.read_only())
      return Status::InvalidArgument("job " + std::string(job.name) + " writes " +
                                     store.directory() + ", which is open read-only");
    ASBUILT_ASSIGN_OR_RETURN(lock, ArchiveLock::Acquire(store.directory(), job.name));
  }
  if (CancelRequested(cancel)) return Status::Cancelled("job " + std::string(job.name));
  return job.run({store, options, values, cancel, observer});
}

Result<ParameterValues> ValidateFor(const JobEntry& job, const ParameterTexts& texts) {
  auto values = ParseParameters(job.parameters, texts);
  if (!values.ok()) return values.status().WithContext("job " + std::string(job.name));
  return values;
}

}  // namespace

Result<JobResult> RunJob(TileStore& store, const JobEntry& job, const ParameterTexts& texts,
                         const JobOptions& options, const std::atomic<bool>* cancel,
                         const JobObserver* observer) {
  ASBUILT_ASSIGN_OR_RETURN(const ParameterValues values, ValidateFor(job, texts));
  return RunValidated(store, job, values, options, cancel, observer);
}

Result<JobResult> RunJob(const std::string& archive, const JobEntry& job,
                         const ParameterTexts& texts, const JobOptions& options,
                         const std::atomic<bool>* cancel, const JobObserver* observer) {
  // Parameters first: a mistyped value needs no archive.
  ASBUILT_ASSIGN_OR_RETURN(const ParameterValues values, ValidateFor(job, texts));
  StoreOptions store_options;
  store_options.read_only = !job.writes;
  ASBUILT_ASSIGN_OR_RETURN(auto store, OpenArchive(archive, store_options));
  return RunValidated(*store, job, values, options, cancel, observer);
}

}  // namespace asbuilt
