#include "engine/ingest/formats/point_attributes.hpp"

#include <type_traits>
#include <variant>

namespace asbuilt {
namespace {

// A channel's values of `type`, empty.
ChannelValues EmptyValues(ChannelType type) {
  switch (type) {
    case ChannelType::kFloat32:
      return std::vector<float>();
    case ChannelType::kFloat64:
      return std::vector<double>();
    case ChannelType::kInt32:
      return std::vector<std::int32_t>();
    case ChannelType::kUint32:
      return std::vector<std::uint32_t>();
    case ChannelType::kUint16:
      return std::vector<std::uint16_t>();
    case ChannelType::kUint8:
      return std::vector<std::uint8_t>();
    case ChannelType::kInt16:
      return std::vector<std::int16_t>();
    case ChannelType::kInt8:
      return std::vector<std::int8_t>();
    case ChannelType::kInt64:
      return std::vector<std::int64_t>();
    case ChannelType::kUint64:
      return std::vector<std::uint64_t>();
  }
  return std::vector<std::uint8_t>();
}

}  // namespace

bool AttributeLayout::Add(std::string name, ChannelType type, std::uint8_t components,
                          std::string source) {
  if (fields_.size() >= kMaxFields || name.empty() || name.size() > kMaxChannelNameBytes ||
      components == 0 || components > kMaxChannelComponents || Find(name))
    return false;
  AttributeField field{std::move(name), type, components, std::move(source), record_bytes_};
  record_bytes_ += static_cast<std::uint32_t>(field.bytes());
  fields_.push_back(std::move(field));
  return true;
}

const AttributeField* AttributeLayout::Find(const std::string& name) const {
  for (const AttributeField& field : fields_)
    if (field.name == name) return &field;
  return nullptr;
}

std::vector<ScanAttribute> AttributeLayout::Describe() const {
  std::vector<ScanAttribute> out;
  for (const AttributeField& field : fields_)
    out.push_back({field.name, field.type, field.components, field.source});
  return out;
}

AttributeLayout AttributeLayout::Of(const std::vector<ScanAttribute>& attributes) {
  AttributeLayout layout;
  for (const ScanAttribute& a : attributes)
    layout.Add(a.name, a.type, a.components, a.source);
  return layout;
}

std::vector<LayerChannel> AttributeLayout::Channels(const std::uint8_t* records,
                                                    std::size_t count) const {
  std::vector<LayerChannel> channels;
  channels.reserve(fields_.size());
  for (const AttributeField& field : fields_) {
    LayerChannel& channel = channels.emplace_back();
    channel.name = field.name;
    channel.components = field.components;
    channel.values = EmptyValues(field.type);
    std::visit(
        [&](auto& values) {
          using T = typename std::decay_t<decltype(values)>::value_type;
          values.resize(count * field.components);
          const std::uint8_t* at = records + field.offset;
          for (std::size_t i = 0; i < count; ++i, at += record_bytes_)
            std::memcpy(&values[i * field.components], at, sizeof(T) * field.components);
        },
        channel.values);
  }
  return channels;
}

void PutAttributeAs(std::uint8_t* record, const AttributeField& field, double value,
                    std::uint8_t component) {
  std::uint8_t* at = record + field.offset + component * ChannelTypeBytes(field.type);
  switch (field.type) {
    case ChannelType::kFloat32:
      return PutAttribute(at, static_cast<float>(value));
    case ChannelType::kFloat64:
      return PutAttribute(at, value);
    case ChannelType::kInt32:
      return PutAttribute(at, static_cast<std::int32_t>(value));
    case ChannelType::kUint32:
      return PutAttribute(at, static_cast<std::uint32_t>(value));
    case ChannelType::kUint16:
      return PutAttribute(at, static_cast<std::uint16_t>(value));
    case ChannelType::kUint8:
      return PutAttribute(at, static_cast<std::uint8_t>(value));
    case ChannelType::kInt16:
      return PutAttribute(at, static_cast<std::int16_t>(value));
    case ChannelType::kInt8:
      return PutAttribute(at, static_cast<std::int8_t>(value));
    case ChannelType::kInt64:
      return PutAttribute(at, static_cast<std::int64_t>(value));
    case ChannelType::kUint64:
      return PutAttribute(at, static_cast<std::uint64_t>(value));
  }
}

}  // namespace asbuilt
