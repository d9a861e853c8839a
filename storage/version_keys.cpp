#include "storage/version_keys.hpp"

#include <chrono>
#include <string>

#include "storage/guarded_commit.hpp"

namespace asbuilt {
namespace {

std::span<const std::uint8_t> Span(std::string_view text) {
  return {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()};
}

}  // namespace

std::vector<std::uint8_t> VersionKey(const VersionKeys& keys, std::uint64_t version) {
  std::vector<std::uint8_t> key(keys.prefix.begin(), keys.prefix.end());
  AppendBigEndian64(key, version);
  return key;
}

Result<std::uint64_t> ParseVersionKey(const VersionKeys& keys, std::span<const std::uint8_t> key) {
  if (key.size() != keys.prefix.size() + 8)
    return Status::Corruption(std::string(keys.what) + " version key of " +
                              std::to_string(key.size()) + " bytes, expected " +
                              std::to_string(keys.prefix.size() + 8));
  return ReadBigEndian64(key.subspan(keys.prefix.size()));
}

Status ForEachVersion(const ReadSnapshot& snapshot, const VersionKeys& keys,
                      const VersionVisitor& visit) {
  return snapshot.ForEach(Db::kMeta, Span(keys.prefix), [&](auto key, auto value) -> Status {
    return visit(ParseVersionKey(keys, key), value);
  });
}

Result<std::optional<std::pair<std::uint64_t, std::vector<std::uint8_t>>>> FirstVersionAfter(
    const ReadSnapshot& snapshot, const VersionKeys& keys, std::uint64_t head) {
  std::optional<std::pair<std::uint64_t, std::vector<std::uint8_t>>> next;
  ASBUILT_RETURN_IF_ERROR(snapshot.ForEachUntil(
      Db::kMeta, Span(keys.prefix), VersionKey(keys, head + 1),
      [&](auto key, auto value) -> Result<ReadSnapshot::Walk> {
        ASBUILT_ASSIGN_OR_RETURN(const std::uint64_t id, ParseVersionKey(keys, key));
        next.emplace(id, std::vector<std::uint8_t>(value.begin(), value.end()));
        return ReadSnapshot::Walk::kStop;
      }));
  return next;
}

Status DeleteVersionsAfter(const ReadSnapshot& snapshot, const VersionKeys& keys,
                           std::uint64_t head, WriteBatch& batch) {
  return snapshot.ForEach(Db::kMeta, Span(keys.prefix), [&](auto key, auto) -> Status {
    ASBUILT_ASSIGN_OR_RETURN(const std::uint64_t id, ParseVersionKey(keys, key));
    if (id > head) batch.Delete(Db::kMeta, key);
    return Status::Ok();
  });
}

std::int64_t NowUnixMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace asbuilt
