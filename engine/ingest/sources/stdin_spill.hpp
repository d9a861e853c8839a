// StdinSpill: standard input copied to a file in the archive directory, so that every format
// can read it twice and detection can look at its first bytes (PTX does not need it: it streams
// straight from standard input); the file is removed when the spill is destroyed.
// Thread-safety: one owner.
#pragma once

#include <string>
#include <string_view>

#include "storage/status.hpp"

namespace asbuilt {

class StdinSpill {
 public:
  StdinSpill() = default;
  ~StdinSpill();
  StdinSpill(const StdinSpill&) = delete;
  StdinSpill& operator=(const StdinSpill&) = delete;

  // Writes `already_read` (what detection buffered), then the rest of standard input, to
  // <archive>/ingest-stdin.spill.
  Status Copy(const std::string& archive, std::string_view already_read);
  // The file's path; empty before Copy.
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace asbuilt
