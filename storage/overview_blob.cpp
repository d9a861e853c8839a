#include "storage/overview_blob.hpp"

#include "storage/blob_codec.hpp"

namespace asbuilt {
namespace {

constexpr std::string_view kOverviewPrefix = "overview/";

void AppendBigEndian(std::string& out, std::uint64_t value, int bytes) {
  for (int k = bytes - 1; k >= 0; --k)
    out += static_cast<char>((value >> (8 * k)) & 0xff);
}

std::span<const std::uint8_t> Bytes(const std::string& text) {
  return {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()};
}

Result<std::optional<std::vector<std::uint8_t>>> ReadValue(const ReadSnapshot& snapshot,
                                                           const std::string& key,
                                                           const std::string& what) {
  ASBUILT_ASSIGN_OR_RETURN(const auto value, snapshot.Get(Db::kMeta, key));
  if (!value) return std::optional<std::vector<std::uint8_t>>();
  std::vector<std::uint8_t> raw;
  if (Status decoded = DecodeBlob(*value, raw, kOverviewMaxRawBytes); !decoded.ok())
    return Status::Corruption(what + ": " + decoded.message());
  return std::optional<std::vector<std::uint8_t>>(std::move(raw));
}

}  // namespace

std::string OverviewScanPrefix(std::uint32_t scan) {
  std::string key(kOverviewPrefix);
  AppendBigEndian(key, scan, 4);
  return key;
}

std::string OverviewKindPrefix(std::uint32_t scan, std::uint8_t kind) {
  std::string key = OverviewScanPrefix(scan);
  AppendBigEndian(key, kind, 1);
  return key;
}

std::string OverviewTileKey(std::uint32_t scan, std::uint8_t kind, std::uint8_t zoom,
                            std::uint32_t x, std::uint32_t y) {
  std::string key = OverviewKindPrefix(scan, kind);
  AppendBigEndian(key, zoom, 1);
  AppendBigEndian(key, x, 4);
  AppendBigEndian(key, y, 4);
  return key;
}

void PutOverviewHead(WriteBatch& batch, std::uint32_t scan, std::uint8_t kind,
                     std::span<const std::uint8_t> head) {
  batch.Put(Db::kMeta, OverviewKindPrefix(scan, kind), EncodeBlob(head, kTileZstdLevel));
}

void PutOverviewTile(WriteBatch& batch, std::uint32_t scan, std::uint8_t kind, std::uint8_t zoom,
                     std::uint32_t x, std::uint32_t y, std::span<const std::uint8_t> png) {
  batch.Put(Db::kMeta, OverviewTileKey(scan, kind, zoom, x, y), EncodeBlob(png, kTileZstdLevel));
}

Result<std::optional<std::vector<std::uint8_t>>> ReadOverviewHead(const ReadSnapshot& snapshot,
                                                                  std::uint32_t scan,
                                                                  std::uint8_t kind) {
  return ReadValue(
      snapshot, OverviewKindPrefix(scan, kind),
      "scan " + std::to_string(scan) + " overview " + std::to_string(kind) + "'s head");
}

Result<std::optional<std::vector<std::uint8_t>>> ReadOverviewTile(
    const ReadSnapshot& snapshot, std::uint32_t scan, std::uint8_t kind, std::uint8_t zoom,
    std::uint32_t x, std::uint32_t y) {
  return ReadValue(snapshot, OverviewTileKey(scan, kind, zoom, x, y),
                   "scan " + std::to_string(scan) + " overview " + std::to_string(kind) + " tile " +
                       std::to_string(zoom) + "/" + std::to_string(x) + "/" + std::to_string(y));
}

Result<std::vector<std::string>> CheckOverviewRecords(const ReadSnapshot& snapshot) {
  std::vector<std::string> problems;
  std::vector<std::uint8_t> raw;
  const std::string prefix(kOverviewPrefix);
  ASBUILT_RETURN_IF_ERROR(snapshot.ForEach(Db::kMeta, Bytes(prefix), [&](auto key, auto value) {
    if (DecodeBlob(value, raw, kOverviewMaxRawBytes).ok()) return Status::Ok();
    const auto be = [&](std::size_t at, int bytes) {
      std::uint64_t v = 0;
      for (int k = 0; k < bytes && at + k < key.size(); ++k)
        v = v << 8 | key[at + k];
      return v;
    };
    const std::size_t at = prefix.size();
    std::string what =
        "overview of scan " + std::to_string(be(at, 4)) + " kind " + std::to_string(be(at + 4, 1));
    what += key.size() == at + 5
                ? std::string("'s head")
                : " tile " + std::to_string(be(at + 5, 1)) + "/" + std::to_string(be(at + 6, 4)) +
                      "/" + std::to_string(be(at + 10, 4));
    problems.push_back(what + " does not decode (rewrite it: asbuilt tiles --overview)");
    return Status::Ok();
  }));
  return problems;
}

Status DeleteOverview(TileStore& store, std::uint32_t scan, std::uint8_t kind) {
  return store.DeletePrefix(Db::kMeta, Bytes(OverviewKindPrefix(scan, kind))).status();
}

Status DeleteOverviews(TileStore& store, std::uint32_t scan) {
  return store.DeletePrefix(Db::kMeta, Bytes(OverviewScanPrefix(scan))).status();
}

}  // namespace asbuilt
