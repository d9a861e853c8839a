// Detected primitives in the model's frame: a scan's detection (scanner frame) moved by the
// scan's pose (world ← scanner) into the world frame the feature model lives in.
//
// Owns: the rigid motion of a Primitive, the conversion of a DetectResult, and the archive's
// points in a world box as the modelling asks for them.
// Thread-safety: pure functions.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <vector>

#include "algorithms/detect.hpp"
#include "algorithms/model/construct/auto_model.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

// `surface` moved by the row-major 4 × 4 rigid pose (world ← frame of the surface).
Primitive TransformPrimitive(const Primitive& surface, const std::array<double, 16>& pose);

// Every detected primitive of `scan_id`, in the world frame (`pose` is the scan's).
std::vector<ModelInputPrimitive> WorldPrimitives(const DetectResult& detection,
                                                 std::uint32_t scan_id,
                                                 const std::array<double, 16>& pose);

// The points of `scans` of `store` inside a world box (engine/points/point_query.hpp, at most
// 4 M a box), for the automatic modelling's flange search. A box that cannot be read gives no
// points and counts in `failures`: the search finds nothing there, the modelling goes on.
// REQUIRES: `store` and `failures` outlive the function.
PointsInBox ArchivePointsInBox(const TileStore& store, std::vector<std::uint32_t> scans,
                               const std::atomic<bool>* cancel, std::uint64_t& failures);
// The same over several stores seen as one archive (an unmerged archive's base and shards,
// engine/archive/archive_federation.hpp): the points the merged archive's store gives.
// REQUIRES: the stores and `failures` outlive the function.
PointsInBox ArchivePointsInBox(std::vector<const TileStore*> stores,
                               std::vector<std::uint32_t> scans, const std::atomic<bool>* cancel,
                               std::uint64_t& failures);
// The same points with their flags (PointQuery::flags: the `mixed` layer's where a scan has it),
// for the steel search.
FlaggedPointsInBox ArchiveFlaggedPointsInBox(const TileStore& store,
                                             std::vector<std::uint32_t> scans,
                                             const std::atomic<bool>* cancel,
                                             std::uint64_t& failures);
// The same over several stores seen as one archive.
// REQUIRES: the stores and `failures` outlive the function.
FlaggedPointsInBox ArchiveFlaggedPointsInBox(std::vector<const TileStore*> stores,
                                             std::vector<std::uint32_t> scans,
                                             const std::atomic<bool>* cancel,
                                             std::uint64_t& failures);

}  // namespace asbuilt
