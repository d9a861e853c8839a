// Internal to storage/: helpers shared by the .cpp files that read and write Cap'n Proto
// messages (never included by public headers, so capnp stays out of the rest of the build).
//
// Owns: message → bytes, untrusted bytes → reader with limits, and Column <-> typed vectors.
// Thread-safety: reentrant functions.
#pragma once

#include <capnp/message.h>
#include <capnp/serialize.h>
#include <kj/exception.h>

#include <cstring>
#include <memory>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "storage/blob_codec.hpp"
#include "storage/column_coding.hpp"
#include "storage/point_tile.hpp"
#include "storage/schema/tiles.capnp.h"
#include "storage/status.hpp"

namespace asbuilt::capnp_support {

// Serialises a built message and frames it with BlobCodec.
std::vector<std::uint8_t> EncodeMessage(::capnp::MessageBuilder& message, int zstd_level);

// A decoded message: owns the raw bytes its reader points into.
struct DecodedMessage {
  std::vector<std::uint8_t> raw;  // at least `size` bytes; reused capacity is kept
  std::size_t size = 0;
  std::unique_ptr<::capnp::FlatArrayMessageReader> reader;
};

// BlobCodec decode, then a FlatArrayMessageReader with traversal limit = message words + 1024
// and nesting limit 16. Throws nothing: capnp's exceptions become kCorruption.
Status DecodeMessage(std::span<const std::uint8_t> blob, std::uint64_t max_raw_bytes,
                     DecodedMessage& out);

// Decodes `blob` (at most `max_raw_bytes`) and calls `fill` with its root as `Reader`; capnp's
// exceptions while reading become kCorruption naming `what`.
template <typename Reader, typename Fn>
Status ReadRoot(std::span<const std::uint8_t> blob, std::uint64_t max_raw_bytes,
                const std::string& what, Fn&& fill) {
  DecodedMessage message;
  Status decoded = DecodeMessage(blob, max_raw_bytes, message);
  if (!decoded.ok()) return decoded.WithContext(what);
  try {
    return fill(message.reader->template getRoot<Reader>());
  } catch (const kj::Exception& e) {
    return Status::Corruption(what + ": malformed: " + e.getDescription().cStr());
  }
}

// The key and size every tile message carries (schema TileHeader).
void SetTileHeader(schema::TileHeader::Builder out, const TileHeader& header);
TileHeader GetTileHeader(schema::TileHeader::Reader in);

// Fills `column` from a typed vector with the given coding.
template <typename T>
void SetColumn(schema::Column::Builder column, const std::vector<T>& values, ColumnCoding coding) {
  static_assert(std::is_trivially_copyable_v<T>);
  const std::span<const std::uint8_t> bytes(reinterpret_cast<const std::uint8_t*>(values.data()),
                                            values.size() * sizeof(T));
  const std::vector<std::uint8_t> coded = EncodeColumn(bytes, sizeof(T), coding);
  column.setCoding(static_cast<schema::ColumnCoding>(coding));
  column.setElementBytes(sizeof(T));
  column.setCount(static_cast<std::uint32_t>(values.size()));
  column.setData(kj::arrayPtr(coded.data(), coded.size()));
}

// Reads a typed vector from `column`; the element width and count must match `expected_count`
// (pass SIZE_MAX to accept the column's own count). Errors name `what`.
template <typename T>
Status GetColumn(schema::Column::Reader column, std::size_t expected_count, const char* what,
                 std::vector<T>& out) {
  static_assert(std::is_trivially_copyable_v<T>);
  if (column.getElementBytes() != sizeof(T))
    return Status::Corruption(std::string("column ") + what + " has elements of " +
                              std::to_string(column.getElementBytes()) + " bytes, expected " +
                              std::to_string(sizeof(T)));
  const std::size_t count = column.getCount();
  if (expected_count != SIZE_MAX && count != expected_count)
    return Status::Corruption(std::string("column ") + what + " holds " + std::to_string(count) +
                              " values, expected " + std::to_string(expected_count));
  const auto data = column.getData();
  const auto coding = static_cast<ColumnCoding>(column.getCoding());
  if (data.size() != count * sizeof(T))
    return Status::Corruption(std::string("column ") + what + " holds " +
                              std::to_string(data.size()) + " bytes, expected " +
                              std::to_string(count * sizeof(T)));
  out.resize(count);  // bounded: `data` is inside the message, whose size the blob bounds
  Status status =
      DecodeColumnInto(std::span<const std::uint8_t>(data.begin(), data.size()), sizeof(T), count,
                       coding, reinterpret_cast<std::uint8_t*>(out.data()));
  if (!status.ok()) return status.WithContext(std::string("column ") + what);
  return Status::Ok();
}

}  // namespace asbuilt::capnp_support
