#include "tests/support/temp_dir.hpp"

#include <stdlib.h>

#include <stdexcept>

namespace asbuilt::testing {

TempDir::TempDir() {
  std::string pattern = (std::filesystem::temp_directory_path() / "asbuilt-test-XXXXXX").string();
  if (!mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed for " + pattern);
  path_ = pattern;
}

TempDir::~TempDir() {
  std::error_code ignored;
  std::filesystem::remove_all(path_, ignored);
}

}  // namespace asbuilt::testing
