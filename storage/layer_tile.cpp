#include "storage/layer_tile.hpp"

#include <set>
#include <string>

#include "storage/capnp_support.hpp"

namespace asbuilt {
namespace {

using capnp_support::GetColumn;
using capnp_support::SetColumn;

constexpr std::uint16_t kLastChannelType = static_cast<std::uint16_t>(ChannelType::kUint64);

// Reads the column of a channel into the alternative of `values` that `type` names.
Status ReadChannelColumn(schema::Column::Reader column, ChannelType type, std::size_t expected,
                         const char* what, ChannelValues& values) {
  switch (type) {
    case ChannelType::kFloat32:
      return GetColumn(column, expected, what, values.emplace<std::vector<float>>());
    case ChannelType::kFloat64:
      return GetColumn(column, expected, what, values.emplace<std::vector<double>>());
    case ChannelType::kInt32:
      return GetColumn(column, expected, what, values.emplace<std::vector<std::int32_t>>());
    case ChannelType::kUint32:
      return GetColumn(column, expected, what, values.emplace<std::vector<std::uint32_t>>());
    case ChannelType::kUint16:
      return GetColumn(column, expected, what, values.emplace<std::vector<std::uint16_t>>());
    case ChannelType::kUint8:
      return GetColumn(column, expected, what, values.emplace<std::vector<std::uint8_t>>());
    case ChannelType::kInt16:
      return GetColumn(column, expected, what, values.emplace<std::vector<std::int16_t>>());
    case ChannelType::kInt8:
      return GetColumn(column, expected, what, values.emplace<std::vector<std::int8_t>>());
    case ChannelType::kInt64:
      return GetColumn(column, expected, what, values.emplace<std::vector<std::int64_t>>());
    case ChannelType::kUint64:
      return GetColumn(column, expected, what, values.emplace<std::vector<std::uint64_t>>());
  }
  return Status::Corruption(std::string("channel ") + what + " has an unknown type");
}

}  // namespace

std::string_view ChannelTypeName(ChannelType type) {
  switch (type) {
    case ChannelType::kFloat32:
      return "float32";
    case ChannelType::kFloat64:
      return "float64";
    case ChannelType::kInt32:
      return "int32";
    case ChannelType::kUint32:
      return "uint32";
    case ChannelType::kUint16:
      return "uint16";
    case ChannelType::kUint8:
      return "uint8";
    case ChannelType::kInt16:
      return "int16";
    case ChannelType::kInt8:
      return "int8";
    case ChannelType::kInt64:
      return "int64";
    case ChannelType::kUint64:
      return "uint64";
  }
  return "unknown";
}

std::size_t ChannelTypeBytes(ChannelType type) {
  switch (type) {
    case ChannelType::kFloat64:
    case ChannelType::kInt64:
    case ChannelType::kUint64:
      return 8;
    case ChannelType::kFloat32:
    case ChannelType::kInt32:
    case ChannelType::kUint32:
      return 4;
    case ChannelType::kUint16:
    case ChannelType::kInt16:
      return 2;
    case ChannelType::kUint8:
    case ChannelType::kInt8:
      return 1;
  }
  return 0;
}

std::size_t LayerChannel::size() const {
  return std::visit([](const auto& v) { return v.size(); }, values);
}

const LayerChannel* LayerTile::Find(std::string_view name) const {
  for (const LayerChannel& channel : channels)
    if (channel.name == name) return &channel;
  return nullptr;
}

std::size_t LayerTile::MemoryBytes() const {
  std::size_t bytes = sizeof(LayerTile) + channels.capacity() * sizeof(LayerChannel);
  for (const LayerChannel& channel : channels)
    bytes += channel.name.capacity() +
             std::visit([](const auto& v) { return v.capacity() * sizeof(v[0]); }, channel.values);
  return bytes;
}

Status LayerTile::Validate() const {
  if (std::uint64_t{count} > kMaxTilePoints)
    return Status::InvalidArgument("layer tile holds " + std::to_string(count) +
                                   " points, more than a tile may");
  if (channels.size() > kMaxLayerChannels)
    return Status::InvalidArgument("layer tile has " + std::to_string(channels.size()) +
                                   " channels, more than " + std::to_string(kMaxLayerChannels));
  std::set<std::string_view> names;
  for (const LayerChannel& channel : channels) {
    if (channel.name.empty() || channel.name.size() > kMaxChannelNameBytes)
      return Status::InvalidArgument("layer channel name '" + channel.name +
                                     "' is empty or longer than " +
                                     std::to_string(kMaxChannelNameBytes) + " bytes");
    if (!names.insert(channel.name).second)
      return Status::InvalidArgument("layer channel '" + channel.name + "' appears twice");
    if (channel.components == 0 || channel.components > kMaxChannelComponents)
      return Status::InvalidArgument("layer channel '" + channel.name + "' has " +
                                     std::to_string(channel.components) + " components");
    const std::size_t expected = std::size_t{count} * channel.components;
    if (channel.size() != expected)
      return Status::InvalidArgument("layer channel '" + channel.name + "' holds " +
                                     std::to_string(channel.size()) + " values, expected " +
                                     std::to_string(expected));
  }
  return Status::Ok();
}

namespace {

// Single bytes raw; integers of 2 to 8 bytes and float64 values of one component (GPS times,
// timestamps, scan angles, labels: neighbours in a tile are close, and so are the bits of close
// doubles) delta + zigzag + shuffle; float32 and several components shuffled. On the attributes
// of a binned LAS with per-point GPS time: 2.86 B/point against 4.75 shuffled (engine/ingest/
// README.md).
ColumnCoding LayerColumnCoding(const LayerChannel& channel) {
  const ChannelType type = channel.type();
  if (ChannelTypeBytes(type) == 1) return ColumnCoding::kRaw;
  if (channel.components == 1 && type != ChannelType::kFloat32)
    return ColumnCoding::kDeltaZigzagShuffle;
  return ColumnCoding::kShuffle;
}

}  // namespace

Result<std::vector<std::uint8_t>> EncodeLayerTile(const LayerTile& tile,
                                                  const LayerCodecOptions& options) {
  ASBUILT_RETURN_IF_ERROR(tile.Validate().WithContext(DescribeTileKey(tile.header.key)));
  ::capnp::MallocMessageBuilder message;
  auto root = message.initRoot<schema::LayerTile>();
  capnp_support::SetTileHeader(root.initHeader(), tile.header);
  root.setCount(tile.count);
  auto channels = root.initChannels(static_cast<unsigned>(tile.channels.size()));
  for (std::size_t i = 0; i < tile.channels.size(); ++i) {
    const LayerChannel& channel = tile.channels[i];
    auto out = channels[static_cast<unsigned>(i)];
    out.setName(channel.name);
    out.setType(static_cast<schema::ChannelType>(channel.type()));
    out.setComponents(channel.components);
    const ColumnCoding coding = LayerColumnCoding(channel);
    std::visit([&](const auto& values) { SetColumn(out.initData(), values, coding); },
               channel.values);
  }
  return capnp_support::EncodeMessage(message, options.zstd_level);
}

Result<LayerTile> DecodeLayerTile(std::span<const std::uint8_t> blob, std::uint64_t max_raw_bytes) {
  capnp_support::DecodedMessage message;
  ASBUILT_RETURN_IF_ERROR(capnp_support::DecodeMessage(blob, max_raw_bytes, message));
  LayerTile tile;
  try {
    const auto root = message.reader->getRoot<schema::LayerTile>();
    // One walk of the whole message under the nesting and traversal limits: a hostile message
    // (deep nesting, pointers out of range) fails here in bounded time.
    (void)root.totalSize();
    tile.header = capnp_support::GetTileHeader(root.getHeader());
    if (tile.header.width == 0 || tile.header.height == 0 || tile.header.width > 4096 ||
        tile.header.height > 4096)
      return Status::Corruption("layer tile of " + std::to_string(tile.header.width) + " x " +
                                std::to_string(tile.header.height) + " cells is not a valid tile");
    tile.count = root.getCount();
    if (std::uint64_t{tile.count} > kMaxTilePoints)
      return Status::Corruption("layer tile declares " + std::to_string(tile.count) +
                                " points, more than a tile may");
    const auto channels = root.getChannels();
    if (channels.size() > kMaxLayerChannels)
      return Status::Corruption("layer tile has " + std::to_string(channels.size()) +
                                " channels, more than " + std::to_string(kMaxLayerChannels));
    tile.channels.resize(channels.size());
    for (unsigned i = 0; i < channels.size(); ++i) {
      const auto in = channels[i];
      LayerChannel& channel = tile.channels[i];
      const auto name = in.getName();
      if (name.size() == 0 || name.size() > kMaxChannelNameBytes)
        return Status::Corruption("layer channel " + std::to_string(i) + " has a name of " +
                                  std::to_string(name.size()) + " bytes");
      channel.name.assign(name.cStr(), name.size());
      const auto type = static_cast<std::uint16_t>(in.getType());
      if (type > kLastChannelType)
        return Status::Corruption("layer channel '" + channel.name + "' has unknown type " +
                                  std::to_string(type));
      channel.components = in.getComponents();
      if (channel.components == 0 || channel.components > kMaxChannelComponents)
        return Status::Corruption("layer channel '" + channel.name + "' has " +
                                  std::to_string(channel.components) + " components");
      const std::size_t expected = std::size_t{tile.count} * channel.components;
      ASBUILT_RETURN_IF_ERROR(ReadChannelColumn(in.getData(), static_cast<ChannelType>(type),
                                                expected, channel.name.c_str(), channel.values));
    }
  } catch (const kj::Exception& e) {
    return Status::Corruption(std::string("malformed layer tile: ") + e.getDescription().cStr());
  }
  if (Status valid = tile.Validate(); !valid.ok()) return Status::Corruption(valid.message());
  return tile;
}

}  // namespace asbuilt
