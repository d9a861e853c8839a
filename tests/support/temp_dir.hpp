// A scratch directory for a test, removed with everything in it when the test ends.
// Thread-safety: one owner.
#pragma once

#include <filesystem>
#include <string>

namespace asbuilt::testing {

class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string Sub(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace asbuilt::testing
