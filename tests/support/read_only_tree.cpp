#include "tests/support/read_only_tree.hpp"

#include <grp.h>
#include <unistd.h>

#include <filesystem>

namespace asbuilt::testing {
namespace {

namespace fs = std::filesystem;

void SetTree(const std::string& root, bool writable) {
  std::error_code ec;
  const auto apply = [&](const fs::path& path, bool folder) {
    fs::perms add = fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read;
    if (folder) add |= fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec;
    fs::permissions(path, add, fs::perm_options::add, ec);
    const fs::perms write =
        fs::perms::owner_write | fs::perms::group_write | fs::perms::others_write;
    if (writable)
      fs::permissions(path, fs::perms::owner_write, fs::perm_options::add, ec);
    else
      fs::permissions(path, write, fs::perm_options::remove, ec);
  };
  for (const auto& entry : fs::recursive_directory_iterator(root, ec))
    apply(entry.path(), entry.is_directory());
  apply(root, true);
  for (fs::path up = fs::path(root).parent_path(); !up.empty() && up != up.root_path();
       up = up.parent_path())
    fs::permissions(up, fs::perms::others_exec, fs::perm_options::add, ec);
}

}  // namespace

void MakeReadOnly(const std::string& root) {
  SetTree(root, false);
}

void MakeWritable(const std::string& root) {
  SetTree(root, true);
}

bool DropToOtherUser() {
  if (::geteuid() != 0) return true;
  const gid_t nobody_group = 65534;
  const uid_t nobody = 65534;
  return ::setgroups(0, nullptr) == 0 && ::setgid(nobody_group) == 0 && ::setuid(nobody) == 0;
}

}  // namespace asbuilt::testing
