#include "storage/shard_catalogue.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numeric>
#include <sstream>
#include <string_view>

#include "storage/blob_codec.hpp"

namespace asbuilt {
namespace {

constexpr std::string_view kMagicLine = "asbuilt-catalogue";
// A catalogue is a few lines a partition; this bounds what a damaged file can make us allocate.
constexpr std::uint64_t kMaxCatalogueBytes = 64ull << 20;

bool ParseU32(std::string_view text, std::uint32_t& value) {
  const char* last = text.data() + text.size();
  const auto parsed = std::from_chars(text.data(), last, value);
  return !text.empty() && parsed.ec == std::errc() && parsed.ptr == last;
}

// The next space-separated word of `line` from `at`, which moves past it.
std::string_view Word(std::string_view line, std::size_t& at) {
  const std::size_t end = std::min(line.find(' ', at), line.size());
  const std::string_view word = line.substr(at, end - at);
  at = end < line.size() ? end + 1 : end;
  return word;
}

// "file <shard> <first_scan_id> <scans> <path>": the path is the rest of the line.
bool ParsePartition(std::string_view line, CataloguePartition& partition) {
  std::size_t at = 0;
  if (Word(line, at) != "file") return false;
  if (!ParseU32(Word(line, at), partition.shard) ||
      !ParseU32(Word(line, at), partition.first_scan_id) ||
      !ParseU32(Word(line, at), partition.scans))
    return false;
  partition.path = std::string(line.substr(at));
  return !partition.path.empty();
}

Status SyncPath(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return Status::IoError(path + ": " + std::strerror(errno));
  const int synced = ::fsync(fd);
  ::close(fd);
  if (synced != 0) return Status::IoError(path + ": fsync: " + std::strerror(errno));
  return Status::Ok();
}

}  // namespace

std::vector<std::uint32_t> AssignShards(const std::vector<std::uint64_t>& sizes,
                                        std::uint32_t shards) {
  std::vector<std::size_t> order(sizes.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return sizes[a] > sizes[b]; });
  std::vector<std::uint64_t> load(std::max<std::uint32_t>(shards, 1), 0);
  std::vector<std::uint32_t> shard_of(sizes.size(), 0);
  for (const std::size_t file : order) {
    const auto least = std::min_element(load.begin(), load.end()) - load.begin();
    shard_of[file] = static_cast<std::uint32_t>(least);
    load[static_cast<std::size_t>(least)] += sizes[file];
  }
  return shard_of;
}

std::string CataloguePath(const std::string& archive) {
  return archive + "/catalogue";
}

std::string ShardDirectory(const std::string& archive, std::uint32_t shard) {
  return archive + "/shards/" + std::to_string(shard);
}

Result<std::vector<std::uint8_t>> EncodeCatalogue(const ShardCatalogue& catalogue) {
  std::string text = std::string(kMagicLine) + " " + std::to_string(catalogue.version) + "\n";
  text += "shards " + std::to_string(catalogue.shards) + "\n";
  for (const CataloguePartition& partition : catalogue.partitions) {
    if (partition.path.find_first_of("\r\n") != std::string::npos)
      return Status::InvalidArgument("'" + partition.path +
                                     "': a path with a line break cannot be catalogued");
    text += "file " + std::to_string(partition.shard) + " " +
            std::to_string(partition.first_scan_id) + " " + std::to_string(partition.scans) + " " +
            partition.path + "\n";
  }
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(text.data());
  return EncodeBlob({bytes, text.size()}, kTileZstdLevel);
}

Result<ShardCatalogue> DecodeCatalogue(const std::vector<std::uint8_t>& stored,
                                       const std::string& name) {
  std::vector<std::uint8_t> raw;
  const Status decoded = DecodeBlob(stored, raw, kMaxCatalogueBytes);
  if (!decoded.ok()) return Status::Corruption(name + ": " + decoded.message());
  std::istringstream lines(std::string(raw.begin(), raw.end()));
  std::string line;
  ShardCatalogue catalogue;
  std::uint64_t number = 0;
  auto bad = [&](const std::string& what) {
    return Status::Corruption(name + ": line " + std::to_string(number) + ": " + what);
  };
  while (std::getline(lines, line)) {
    ++number;
    std::size_t at = 0;
    if (number == 1) {
      if (Word(line, at) != kMagicLine || !ParseU32(Word(line, at), catalogue.version))
        return bad("not an asbuilt catalogue");
      if (catalogue.version > kCatalogueVersion)
        return Status::Unsupported(name + ": catalogue version " +
                                   std::to_string(catalogue.version) + "; this build reads up to " +
                                   std::to_string(kCatalogueVersion));
    } else if (number == 2) {
      if (Word(line, at) != "shards" || !ParseU32(Word(line, at), catalogue.shards) ||
          catalogue.shards == 0)
        return bad("expected 'shards N' with N > 0");
    } else {
      CataloguePartition partition;
      if (!ParsePartition(line, partition)) return bad("expected 'file SHARD FIRST SCANS PATH'");
      if (partition.shard >= catalogue.shards)
        return bad("shard " + std::to_string(partition.shard) + " of " +
                   std::to_string(catalogue.shards));
      catalogue.partitions.push_back(std::move(partition));
    }
  }
  if (number < 2) return bad("truncated");
  return catalogue;
}

Result<std::optional<ShardCatalogue>> ReadCatalogue(const std::string& archive) {
  const std::string path = CataloguePath(archive);
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (errno == ENOENT || !std::filesystem::exists(path)) return std::optional<ShardCatalogue>();
    return Status::IoError(path + ": " + std::strerror(errno));
  }
  std::vector<std::uint8_t> stored((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
  if (in.bad()) return Status::IoError(path + ": read failed");
  ASBUILT_ASSIGN_OR_RETURN(ShardCatalogue catalogue, DecodeCatalogue(stored, path));
  return std::optional<ShardCatalogue>(std::move(catalogue));
}

Status WriteCatalogue(const std::string& archive, const ShardCatalogue& catalogue) {
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<std::uint8_t> stored, EncodeCatalogue(catalogue));
  const std::string path = CataloguePath(archive), aside = path + ".new";
  {
    std::ofstream out(aside, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(stored.data()),
              static_cast<std::streamsize>(stored.size()));
    out.close();
    if (!out) return Status::IoError(aside + ": write failed");
  }
  ASBUILT_RETURN_IF_ERROR(SyncPath(aside, O_RDONLY));
  if (std::rename(aside.c_str(), path.c_str()) != 0)
    return Status::IoError(path + ": rename: " + std::strerror(errno));
  return SyncPath(archive, O_RDONLY | O_DIRECTORY);
}

Status RemoveCatalogue(const std::string& archive) {
  const std::string path = CataloguePath(archive);
  if (std::remove(path.c_str()) != 0 && errno != ENOENT)
    return Status::IoError(path + ": " + std::strerror(errno));
  return SyncPath(archive, O_RDONLY | O_DIRECTORY);
}

}  // namespace asbuilt
