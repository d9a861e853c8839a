// Detected primitives in the model's frame: a scan's detection (scanner frame) moved by the
// scan's pose (world ← scanner) into the world frame the feature model lives in.
//
// Owns: the rigid motion of a Primitive and the conversion of a DetectResult.
// Thread-safety: pure functions.
#pragma once

#include <array>
#include <vector>

#include "algorithms/detect.hpp"
#include "algorithms/model/construct/auto_model.hpp"

namespace asbuilt {

// `surface` moved by the row-major 4 × 4 rigid pose (world ← frame of the surface).
Primitive TransformPrimitive(const Primitive& surface, const std::array<double, 16>& pose);

// Every detected primitive of `scan_id`, in the world frame (`pose` is the scan's).
std::vector<ModelInputPrimitive> WorldPrimitives(const DetectResult& detection,
                                                 std::uint32_t scan_id,
                                                 const std::array<double, 16>& pose);

}  // namespace asbuilt
