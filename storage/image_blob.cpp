#include "storage/image_blob.hpp"

#include <vector>

#include "storage/blob_codec.hpp"

namespace asbuilt {
namespace {

constexpr std::string_view kImagePrefix = "image/";

void AppendBigEndian(std::string& out, std::uint64_t value, int bytes) {
  for (int k = bytes - 1; k >= 0; --k)
    out += static_cast<char>((value >> (8 * k)) & 0xff);
}

std::span<const std::uint8_t> Bytes(const std::string& text) {
  return {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()};
}

}  // namespace

std::string ImageKeyPrefix(std::uint32_t scan) {
  std::string key(kImagePrefix);
  AppendBigEndian(key, scan, 4);
  return key;
}

std::string ImageChunkKey(std::uint32_t scan, std::uint16_t image, std::uint32_t chunk) {
  std::string key = ImageKeyPrefix(scan);
  AppendBigEndian(key, image, 2);
  AppendBigEndian(key, chunk, 4);
  return key;
}

void PutImageChunk(WriteBatch& batch, std::uint32_t scan, std::uint16_t image, std::uint32_t chunk,
                   std::span<const std::uint8_t> bytes) {
  batch.Put(Db::kMeta, ImageChunkKey(scan, image, chunk), EncodeBlob(bytes, kTileZstdLevel));
}

Status ForEachImageChunk(const ReadSnapshot& snapshot, std::uint32_t scan, std::uint16_t image,
                         std::uint64_t bytes,
                         const std::function<Status(std::span<const std::uint8_t>)>& each) {
  const std::string what = "scan " + std::to_string(scan) + " image " + std::to_string(image);
  std::vector<std::uint8_t> raw;
  std::uint64_t read = 0;
  for (std::uint32_t chunk = 0; read < bytes; ++chunk) {
    ASBUILT_ASSIGN_OR_RETURN(const auto value,
                             snapshot.Get(Db::kMeta, ImageChunkKey(scan, image, chunk)));
    if (!value)
      return Status::Corruption(what + ": chunk " + std::to_string(chunk) + " is missing (" +
                                std::to_string(read) + " of its " + std::to_string(bytes) +
                                " bytes found)");
    if (Status decoded = DecodeBlob(*value, raw, kImageChunkBytes); !decoded.ok())
      return Status::Corruption(what + ": chunk " + std::to_string(chunk) + ": " +
                                decoded.message());
    if (raw.empty() || read + raw.size() > bytes)
      return Status::Corruption(what + ": chunk " + std::to_string(chunk) + " holds " +
                                std::to_string(raw.size()) + " bytes, the image " +
                                std::to_string(bytes - read) + " more");
    read += raw.size();
    ASBUILT_RETURN_IF_ERROR(each(raw));
  }
  return Status::Ok();
}

Status DeleteImageChunks(TileStore& store, std::uint32_t scan) {
  return store.DeletePrefix(Db::kMeta, Bytes(ImageKeyPrefix(scan))).status();
}

}  // namespace asbuilt
