#include "tools/cluster/rank_outcome.hpp"

#include <charconv>

namespace asbuilt::cluster {

std::string EncodeOutcome(const Status& status, const std::string& rest) {
  std::string message = status.message();
  for (char& c : message)
    if (c == '\n') c = ' ';
  return std::to_string(static_cast<int>(status.code())) + "\n" + message + "\n" + rest;
}

RankOutcome DecodeOutcome(const std::string& text) {
  const std::size_t first = text.find('\n');
  const std::size_t second = first == std::string::npos ? first : text.find('\n', first + 1);
  if (second == std::string::npos)
    return {Status::Internal("a worker's outcome is malformed: '" + text.substr(0, 80) + "'"), {}};
  int code = 0;
  std::from_chars(text.data(), text.data() + first, code);
  return {Status(static_cast<StatusCode>(code), text.substr(first + 1, second - first - 1)),
          text.substr(second + 1)};
}

Status FirstFailure(const std::vector<RankOutcome>& outcomes, bool prefer_real) {
  Status first;
  for (std::size_t rank = 0; rank < outcomes.size(); ++rank) {
    const Status& status = outcomes[rank].status;
    if (status.ok()) continue;
    const bool better = first.ok() || (prefer_real && first.code() == StatusCode::kCancelled &&
                                       status.code() != StatusCode::kCancelled);
    if (better)
      first = Status(status.code(), "worker " + std::to_string(rank) + ": " + status.message());
  }
  return first;
}

}  // namespace asbuilt::cluster
