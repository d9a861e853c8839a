// Scoring automatic detection (`asbuilt detect`) against the simulator's truth.
//
// Owns: the truth primitives of a simulated scan — one per visible surface of an object: a
// rectangle, a box face, a cylinder's lateral surface or cap, a cone, a sphere, a torus — found
// from the labels file (object per cell) and each point's position in the object's frame, and
// the count of every truth primitive's points under every detected primitive (the archive's
// `labels` layer). Mixed pixels and outliers (label bits 29, 30) are left out.
// Thread-safety: value types and pure functions.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "algorithms/primitive.hpp"
#include "storage/status.hpp"

namespace asbuilt::testing {

struct TruthPrimitive {
  int object = 0, face = 0;  // face: box 0..5, capped cylinder 0 lateral / 1, 2 caps
  PrimitiveType type = PrimitiveType::kPlane;
  std::string name, role;
  std::uint64_t points = 0;  // visible, clean cells of it
  // Its surface in the world frame, for planes and cylinders (cones, spheres and tori are each
  // their own surface), and the index of the first truth primitive with the same surface: faces
  // of several objects on one plane (a row of beams' flanges), pipe segments on one axis split
  // by flanges.
  std::optional<Primitive> surface;
  std::size_t same_surface = 0;
};

struct DetectionScore {
  std::vector<TruthPrimitive> truth;
  // detected primitive id → (truth index → points of it labelled with that id)
  std::map<std::uint32_t, std::map<std::size_t, std::uint64_t>> overlap;
  std::map<std::uint32_t, std::uint64_t> labelled;  // detected id → its clean points
};

// A point of the scan with the id of the detected primitive it was given (0: none).
struct LabelledPoint {
  std::uint32_t column = 0, row = 0;  // its cell
  Vec3 position{};                    // scanner frame
  std::uint32_t id = 0;
};

// Reads scan 0 of `archive` (its points and `labels` layer), the truth JSON and the labels file.
Result<DetectionScore> ScoreDetection(const std::string& archive, const std::string& truth_json,
                                      const std::string& labels_file);
// The same for points labelled by another detector (a baseline); `pose` is world ← scanner, row
// major.
Result<DetectionScore> ScorePoints(std::span<const LabelledPoint> points,
                                   const std::array<double, 16>& pose,
                                   const std::string& truth_json, const std::string& labels_file);
// Scan 0's points of `archive` (scanner frame, with their cells), every id 0.
Result<std::vector<LabelledPoint>> ReadScanPoints(const std::string& archive);

struct DetectionCounts {
  int truth = 0, found = 0;      // truth primitives of at least `min_points`, found of them
  int detected = 0, false_ = 0;  // detected primitives, those matching no truth primitive
  std::vector<std::string> missed, falses;
};

// A truth primitive is found when at least half of its points carry the ids of detected
// primitives of its type whose points lie mostly (more than half) on its surface (on it and the
// truth primitives of the same surface: one detected plane over a row of coplanar flanges covers
// each of them); a detected primitive is false when no truth surface of its type holds more than
// half of its points. `types`: id →
// type, from primitives.json. Truth primitives with a role in `skip_roles` are left out.
DetectionCounts CountDetection(const DetectionScore& score,
                               const std::map<std::uint32_t, PrimitiveType>& types,
                               std::uint64_t min_points,
                               const std::vector<std::string>& skip_roles);

}  // namespace asbuilt::testing
