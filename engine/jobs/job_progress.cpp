#include "engine/jobs/job_progress.hpp"

namespace asbuilt {

ScanProgress::ScanProgress(const JobObserver* observer, ProgressMode mode, const std::string& task,
                           const ScanInfo& scan, std::size_t index, std::size_t scans,
                           std::uint64_t total, std::string rate_unit)
    : observer_(observer),
      scan_(scan),
      reporter_(task + " scan " + std::to_string(scan.id), total, "tiles",
                observer ? ProgressMode::kNone : mode, stderr, std::move(rate_unit)) {
  if (observer_ && observer_->started) observer_->started(scan_, index, scans, reporter_);
}

ScanProgress::~ScanProgress() {
  Finish();
}

void ScanProgress::Finish() {
  if (finished_) return;
  finished_ = true;
  if (observer_ && observer_->finished) observer_->finished(scan_);
  reporter_.Finish();
}

}  // namespace asbuilt
