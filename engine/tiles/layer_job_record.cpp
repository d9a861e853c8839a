#include "engine/tiles/layer_job_record.hpp"

#include <nlohmann/json.hpp>

#include "storage/blob_codec.hpp"

namespace asbuilt {

bool LayerJobRecord::SameJob(const LayerJobRecord& other) const {
  return visitor == other.visitor && parameters == other.parameters && layer == other.layer &&
         tile_size == other.tile_size && points == other.points;
}

std::string LayerJobKey(std::uint32_t scan, std::uint16_t layer) {
  return LayerJobScanPrefix(scan) + std::to_string(layer);
}

std::string LayerJobScanPrefix(std::uint32_t scan) {
  return "visitor/" + std::to_string(scan) + "/";
}

std::vector<std::uint8_t> EncodeLayerJobRecord(const LayerJobRecord& record) {
  const nlohmann::json json = {{"visitor", record.visitor}, {"parameters", record.parameters},
                               {"layer", record.layer},     {"tile_size", record.tile_size},
                               {"points", record.points},   {"complete", record.complete}};
  const std::string text = json.dump();
  return EncodeBlob({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()}, 1);
}

Result<LayerJobRecord> DecodeLayerJobRecord(std::span<const std::uint8_t> blob) {
  std::vector<std::uint8_t> raw;
  ASBUILT_RETURN_IF_ERROR(DecodeBlob(blob, raw, 1u << 20).WithContext("visitor job record"));
  const auto json = nlohmann::json::parse(raw.begin(), raw.end(), nullptr, false);
  if (json.is_discarded() || !json.is_object())
    return Status::Corruption("visitor job record is not a JSON object");
  LayerJobRecord record;
  try {
    record.visitor = json.at("visitor").get<std::string>();
    record.parameters = json.at("parameters").get<std::string>();
    record.layer = json.at("layer").get<std::string>();
    record.tile_size = json.at("tile_size").get<std::uint32_t>();
    record.points = json.at("points").get<std::uint64_t>();
    record.complete = json.at("complete").get<bool>();
  } catch (const nlohmann::json::exception& e) {
    return Status::Corruption(std::string("visitor job record: ") + e.what());
  }
  return record;
}

}  // namespace asbuilt
