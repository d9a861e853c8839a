// AttributeLayout: the per-point attributes a reader hands on besides coordinates, intensity and
// colour (LAS classification, returns, GPS time and extra bytes; E57 return index and timestamps;
// PLY and PCD scalar fields by name), as a fixed-size record per point.
//
// Owns: the layout a reader declares in its CloudHeader (each field's name, channel type,
// components, source and byte offset in the record; record_bytes per point, 0 when the scan has
// none, so a scan without attributes carries nothing), the little-endian packing of one value
// into a record, and the channels of the `attributes` value layer that a layout makes (one per
// field, in the layout's order; storage/README.md).
// Thread-safety: value type; const members from any number of threads.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "storage/archive_meta.hpp"
#include "storage/layer_tile.hpp"

namespace asbuilt {

struct AttributeField {
  std::string name;
  ChannelType type = ChannelType::kUint8;
  std::uint8_t components = 1;
  std::string source;        // "LAS gps_time", "PLY property 'quality'", ...
  std::uint32_t offset = 0;  // in the record
  std::size_t bytes() const { return ChannelTypeBytes(type) * components; }
};

class AttributeLayout {
 public:
  // The most fields a layout holds (a LayerTile's channels).
  static constexpr std::size_t kMaxFields = kMaxLayerChannels;

  // Appends a field at the record's end; false (nothing added) when the layout is full or the
  // name is taken, so the reader can count what it cannot keep.
  bool Add(std::string name, ChannelType type, std::uint8_t components, std::string source);
  bool empty() const { return fields_.empty(); }
  const std::vector<AttributeField>& fields() const { return fields_; }
  std::uint32_t record_bytes() const { return record_bytes_; }
  // The field called `name`, or nullptr.
  const AttributeField* Find(const std::string& name) const;
  // What ScanInfo::attributes records of the layout.
  std::vector<ScanAttribute> Describe() const;
  // The layout of a stored scan's attributes (offsets packed in order).
  static AttributeLayout Of(const std::vector<ScanAttribute>& attributes);

  // The channels of `count` records (back to back in `records`), one per field.
  std::vector<LayerChannel> Channels(const std::uint8_t* records, std::size_t count) const;

 private:
  std::vector<AttributeField> fields_;
  std::uint32_t record_bytes_ = 0;
};

// Writes `value` converted to T at `at` (little-endian hosts only, as every format here).
template <typename T>
inline void PutAttribute(std::uint8_t* at, T value) {
  std::memcpy(at, &value, sizeof(T));
}

// Writes `value` as the field's type (a float, or an integer truncated as a cast does).
void PutAttributeAs(std::uint8_t* record, const AttributeField& field, double value,
                    std::uint8_t component = 0);

}  // namespace asbuilt
