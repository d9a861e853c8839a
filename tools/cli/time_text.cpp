#include "tools/cli/time_text.hpp"

#include "engine/archive/pose_history_json.hpp"

namespace asbuilt::cli {

// One formatter for the CLI, the pose history's JSON and the query API.
std::string UtcTimeText(std::int64_t unix_ms) {
  return asbuilt::UtcTimeText(unix_ms);
}

}  // namespace asbuilt::cli
