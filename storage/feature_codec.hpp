// FeatureCodec: a feature (storage/feature.hpp) as stored bytes — a Cap'n Proto FeatureRecord
// (storage/schema/model.capnp) framed by the blob codec, like every meta value.
//
// Owns: the encoding of every field of every feature type, the record's schema version, and
// decoding of untrusted bytes: the blob's size is bounded (kMaxFeatureRecordBytes) before
// anything is allocated, the capnp reader runs with a traversal limit ∝ the message and nesting
// limit 16, every list and text is checked against the limits below, enum values and the
// geometry's type must be known, and a record must carry the feature id and version its key
// names. A failed decode is kCorruption (kUnsupported for a newer schema) naming what is wrong,
// never a partial feature. Parameters are not judged here (storage/model_validation.hpp).
// Thread-safety: pure functions.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "storage/feature.hpp"
#include "storage/status.hpp"

namespace asbuilt {

// 1: the first feature records (issue 20).
inline constexpr std::uint16_t kFeatureSchemaVersion = 1;

// What one record may hold; a longer list or text is refused both ways (encode: kInvalidArgument
// from the model's validation, decode: kCorruption).
inline constexpr std::uint64_t kMaxFeatureRecordBytes = 64ull << 20;
inline constexpr std::size_t kMaxFeatureText = 4096;  // name, standard, size, schedule (bytes)
inline constexpr std::size_t kMaxFeatureSources = 65536;
inline constexpr std::size_t kMaxFeatureConnections = 4096;
inline constexpr std::size_t kMaxPrismVertices = 1u << 20;
inline constexpr std::size_t kMaxBooleanOperands = 65536;

// A feature as one model version left it: `feature` is nullopt when that version removed it.
struct StoredFeature {
  std::uint64_t feature_id = 0;
  std::uint64_t version = 0;
  std::optional<Feature> feature;
  friend bool operator==(const StoredFeature&, const StoredFeature&) = default;
};

std::vector<std::uint8_t> EncodeStoredFeature(const StoredFeature& record);
// `what` prefixes every error ("feature 12 version 3"). kCorruption naming the field or list.
Result<StoredFeature> DecodeStoredFeature(std::span<const std::uint8_t> blob,
                                          const std::string& what);

// A lone feature (a record of version 0), for tests and tools that move features as bytes.
std::vector<std::uint8_t> EncodeFeature(const Feature& feature);
Result<Feature> DecodeFeature(std::span<const std::uint8_t> blob);

}  // namespace asbuilt
