#include "tests/support/archive_dump.hpp"

#include <algorithm>

#include "storage/archive_meta.hpp"

namespace asbuilt::testing {

ArchiveEntries DumpDatabase(const std::string& archive, Db db) {
  ArchiveEntries entries;
  auto store = OpenArchive(archive, {.read_only = true});
  if (!store.ok()) return entries;
  auto snapshot = (*store)->Snapshot();
  if (!snapshot.ok()) return entries;
  const Status walked = snapshot->ForEach(db, {}, [&](auto key, auto value) {
    entries.emplace_back(std::vector<std::uint8_t>(key.begin(), key.end()),
                         std::vector<std::uint8_t>(value.begin(), value.end()));
    return Status::Ok();
  });
  if (!walked.ok()) entries.clear();
  return entries;
}

ArchiveEntries DumpTilesAndMeta(const std::string& archive) {
  ArchiveEntries entries = DumpDatabase(archive, Db::kTiles);
  ArchiveEntries meta = DumpDatabase(archive, Db::kMeta);
  entries.insert(entries.end(), meta.begin(), meta.end());
  return entries;
}

std::string FirstDifference(const ArchiveEntries& got, const ArchiveEntries& want) {
  for (std::size_t i = 0; i < std::min(got.size(), want.size()); ++i) {
    if (got[i] == want[i]) continue;
    return "entry " + std::to_string(i) + " differs (key of " +
           std::to_string(got[i].first.size()) + " bytes, values of " +
           std::to_string(got[i].second.size()) + " and " + std::to_string(want[i].second.size()) +
           " bytes)";
  }
  if (got.size() != want.size())
    return std::to_string(got.size()) + " entries, expected " + std::to_string(want.size());
  return {};
}

}  // namespace asbuilt::testing
