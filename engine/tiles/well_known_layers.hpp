// The names of the layers and channels that more than one part of asbuilt writes or reads: the
// algorithms that produce them, the exports, images and queries that consume them. One place,
// so that a producer and its readers cannot drift apart.
//
// Owns: names only; what each channel means is documented by its producer
// (algorithms/smoothing.hpp, algorithms/normals.hpp, algorithms/mixed_pixels.hpp,
// algorithms/grid_mesh.hpp, algorithms/labels_layer.hpp, algorithms/update/distance_layer.hpp,
// algorithms/update/region_layer.hpp).
// Thread-safety: constants.
#pragma once

#include <string_view>

namespace asbuilt::layers {

// The scan's points (storage/archive_meta.hpp kPointsLayer, id 0).
inline constexpr std::string_view kPoints = "points";
// The attributes ingest keeps (storage/archive_meta.hpp kAttributesLayer, id 1): one channel per
// ScanInfo::attributes entry, named and typed as it says.
inline constexpr std::string_view kAttributes = "attributes";
// Robust smoothing (seed 000 eq. 4.1): channels kDisplacement (float32 × 3), kFlags (uint8).
inline constexpr std::string_view kSmoothed = "smoothed";
// PCA normals (seed 001 eq. 4.2): channels kNormal (float32 × 3), kConfidence (float32).
inline constexpr std::string_view kNormals = "normals";
// Mixed pixels (algorithms/mixed_pixels.hpp): channel kFlags (uint8, kFlagMixedPixel set).
inline constexpr std::string_view kMixed = "mixed";
// The grid mesh (seed 000 §4.2): a mesh layer.
inline constexpr std::string_view kMesh = "mesh";
// Automatic detection: channel kPrimitive (uint32, 0 = none).
inline constexpr std::string_view kLabels = "labels";
// The distance field K of a scan's mesh vertices to a solid model (seed 001 eq. 4.11,
// algorithms/update/distance_layer.hpp): channel kDistance (float32 metres, NaN off the mesh).
inline constexpr std::string_view kDistance = "distance";
// Segmentation (algorithms/update/region_layer.hpp): channel kRegion (uint32, 0 = none).
inline constexpr std::string_view kRegions = "regions";

}  // namespace asbuilt::layers

namespace asbuilt::channels {

inline constexpr std::string_view kDisplacement = "displacement";
inline constexpr std::string_view kFlags = "flags";
inline constexpr std::string_view kNormal = "normal";
inline constexpr std::string_view kConfidence = "confidence";
inline constexpr std::string_view kPrimitive = "primitive";
inline constexpr std::string_view kDistance = "distance";
inline constexpr std::string_view kRegion = "region";

}  // namespace asbuilt::channels
