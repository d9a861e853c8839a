#include "storage/capnp_support.hpp"

namespace asbuilt::capnp_support {

std::vector<std::uint8_t> EncodeMessage(::capnp::MessageBuilder& message, int zstd_level) {
  const kj::Array<::capnp::word> words = ::capnp::messageToFlatArray(message);
  const auto bytes = words.asBytes();
  return EncodeBlob(std::span<const std::uint8_t>(bytes.begin(), bytes.size()), zstd_level);
}

void SetTileHeader(schema::TileHeader::Builder out, const TileHeader& header) {
  out.setScan(header.key.scan);
  out.setLayer(header.key.layer);
  out.setTileRow(header.key.tile_row);
  out.setTileCol(header.key.tile_col);
  out.setWidth(header.width);
  out.setHeight(header.height);
}

TileHeader GetTileHeader(schema::TileHeader::Reader in) {
  TileHeader header;
  header.key = {in.getScan(), in.getLayer(), in.getTileRow(), in.getTileCol()};
  header.width = in.getWidth();
  header.height = in.getHeight();
  return header;
}

Status DecodeMessage(std::span<const std::uint8_t> blob, std::uint64_t max_raw_bytes,
                     DecodedMessage& out) {
  out.reader.reset();
  ASBUILT_RETURN_IF_ERROR(DecodeBlobInto(blob, out.raw, out.size, max_raw_bytes));
  if (out.size % sizeof(::capnp::word) != 0 || out.size == 0)
    return Status::Corruption("message of " + std::to_string(out.size) +
                              " bytes is not whole 8-byte words");
  ::capnp::ReaderOptions options;
  // A well-formed message is traversed about once; the slack covers list headers.
  options.traversalLimitInWords = out.size / sizeof(::capnp::word) + 1024;
  options.nestingLimit = 16;
  try {
    // std::vector's buffer comes from operator new, aligned for any scalar, so for words too.
    const kj::ArrayPtr<const ::capnp::word> words(
        reinterpret_cast<const ::capnp::word*>(out.raw.data()), out.size / sizeof(::capnp::word));
    out.reader = std::make_unique<::capnp::FlatArrayMessageReader>(words, options);
  } catch (const kj::Exception& e) {
    return Status::Corruption(std::string("malformed message: ") + e.getDescription().cStr());
  }
  return Status::Ok();
}

}  // namespace asbuilt::capnp_support
