#include "tools/cli/exit_codes.hpp"

namespace asbuilt::cli {

int ExitCodeFor(const Status& status) {
  switch (status.code()) {
    case StatusCode::kOk:
      return kExitOk;
    case StatusCode::kInvalidArgument:
      return kExitUsage;
    case StatusCode::kBadInput:
    case StatusCode::kNotFound:  // a missing input file, scan or layer the user named
    case StatusCode::kUnsupported:
      return kExitBadInput;
    case StatusCode::kCorruption:
    case StatusCode::kIoError:
      return kExitStore;
    case StatusCode::kCancelled:
      return kExitInterrupted;
    case StatusCode::kInternal:
      return kExitInternal;
  }
  return kExitInternal;
}

}  // namespace asbuilt::cli
