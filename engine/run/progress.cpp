#include "engine/run/progress.hpp"

#include <unistd.h>

#include <cinttypes>

#include "storage/byte_size.hpp"

namespace asbuilt {
namespace {

std::string FormatDuration(double seconds) {
  if (!(seconds >= 0) || seconds > 360000) return "--:--";
  const auto total = static_cast<long long>(seconds + 0.5);
  char buffer[32];
  if (total >= 3600)
    std::snprintf(buffer, sizeof buffer, "%lld:%02lld:%02lld", total / 3600, total / 60 % 60,
                  total % 60);
  else
    std::snprintf(buffer, sizeof buffer, "%lld:%02lld", total / 60, total % 60);
  return buffer;
}

std::string FormatRate(double per_second) {
  char buffer[32];
  if (per_second >= 1e9)
    std::snprintf(buffer, sizeof buffer, "%.2f G", per_second / 1e9);
  else if (per_second >= 1e6)
    std::snprintf(buffer, sizeof buffer, "%.2f M", per_second / 1e6);
  else if (per_second >= 1e3)
    std::snprintf(buffer, sizeof buffer, "%.1f k", per_second / 1e3);
  else
    std::snprintf(buffer, sizeof buffer, "%.1f ", per_second);
  return buffer;
}

std::string JsonEscape(std::string_view text) {
  std::string out;
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) out += c;
  }
  return out;
}

}  // namespace

Result<ProgressMode> ParseProgressMode(std::string_view text) {
  if (text == "auto") return ProgressMode::kAuto;
  if (text == "bar") return ProgressMode::kBar;
  if (text == "json") return ProgressMode::kJson;
  if (text == "none") return ProgressMode::kNone;
  return Status::InvalidArgument("progress mode '" + std::string(text) +
                                 "' is not one of auto, bar, json, none");
}

ProgressReporter::ProgressReporter(std::string task, std::uint64_t total, std::string unit,
                                   ProgressMode mode, std::FILE* out, std::string rate_unit,
                                   std::chrono::milliseconds min_interval)
    : task_(std::move(task)),
      unit_(std::move(unit)),
      rate_unit_(std::move(rate_unit)),
      mode_(mode),
      out_(out),
      min_interval_(min_interval),
      start_(std::chrono::steady_clock::now()),
      total_(total) {
  if (mode_ == ProgressMode::kAuto)
    mode_ = isatty(fileno(out_)) ? ProgressMode::kBar : ProgressMode::kNone;
  if (min_interval_.count() == 0)
    min_interval_ = std::chrono::milliseconds(mode_ == ProgressMode::kJson ? 1000 : 200);
}

ProgressReporter::~ProgressReporter() = default;

void ProgressReporter::Advance(std::uint64_t units, std::uint64_t rate_items) {
  done_.fetch_add(units, std::memory_order_relaxed);
  items_.fetch_add(rate_items, std::memory_order_relaxed);
  if (mode_ == ProgressMode::kNone) return;
  const std::int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                               std::chrono::steady_clock::now() - start_)
                               .count();
  std::int64_t last = last_print_ns_.load(std::memory_order_relaxed);
  const std::int64_t interval = std::chrono::nanoseconds(min_interval_).count();
  if (now - last < interval) return;
  if (!last_print_ns_.compare_exchange_strong(last, now)) return;  // another thread prints
  Print(false);
}

void ProgressReporter::Finish() {
  if (mode_ == ProgressMode::kNone) return;
  Print(true);
}

void ProgressReporter::Print(bool final_line) {
  std::lock_guard lock(print_mutex_);
  if (finished_) return;
  finished_ = final_line;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const std::uint64_t done = done_.load(std::memory_order_relaxed);
  const std::uint64_t total = total_.load(std::memory_order_relaxed);
  const std::uint64_t counted = rate_unit_.empty() ? done : items_.load(std::memory_order_relaxed);
  const double rate = elapsed > 0 ? static_cast<double>(counted) / elapsed : 0.0;
  const double unit_rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
  const double eta =
      (total > done && unit_rate > 0) ? static_cast<double>(total - done) / unit_rate : 0.0;
  const std::string& rate_name = rate_unit_.empty() ? unit_ : rate_unit_;

  if (mode_ == ProgressMode::kJson) {
    std::fprintf(
        out_,
        "{\"task\":\"%s\",\"done\":%" PRIu64 ",\"total\":%" PRIu64
        ",\"unit\":\"%s\",\"elapsed_s\":%.3f,\"rate\":%.1f,\"rate_unit\":\"%s\",\"eta_s\":%.1f,"
        "\"finished\":%s}\n",
        JsonEscape(task_).c_str(), done, total, JsonEscape(unit_).c_str(), elapsed, rate,
        JsonEscape(rate_name).c_str(), final_line ? 0.0 : eta, final_line ? "true" : "false");
  } else {
    std::string line = "\r" + task_ + " ";
    char buffer[160];
    if (total > 0) {
      const double fraction = std::min(1.0, static_cast<double>(done) / static_cast<double>(total));
      constexpr int kWidth = 24;
      const int filled = static_cast<int>(fraction * kWidth);
      line += "[" + std::string(filled, '#') + std::string(kWidth - filled, '.') + "] ";
      if (unit_ == "bytes")
        std::snprintf(buffer, sizeof buffer, "%3.0f%% %s / %s", fraction * 100,
                      FormatByteSize(done).c_str(), FormatByteSize(total).c_str());
      else
        std::snprintf(buffer, sizeof buffer, "%3.0f%% %" PRIu64 "/%" PRIu64 " %s", fraction * 100,
                      done, total, unit_.c_str());
    } else if (unit_ == "bytes") {
      std::snprintf(buffer, sizeof buffer, "%s", FormatByteSize(done).c_str());
    } else {
      std::snprintf(buffer, sizeof buffer, "%" PRIu64 " %s", done, unit_.c_str());
    }
    line += buffer;
    line += ", " + FormatRate(rate) + rate_name + "/s";
    line += final_line ? ", " + FormatDuration(elapsed) + " elapsed"
                       : ", ETA " + FormatDuration(total > 0 ? eta : -1);
    line += "\033[K";  // clear what a longer previous line left
    if (final_line) line += "\n";
    std::fputs(line.c_str(), out_);
  }
  std::fflush(out_);
}

}  // namespace asbuilt
