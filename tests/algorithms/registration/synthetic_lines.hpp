// Synthetic line sets for the registration tests: the edges and faces of boxes (a room with a
// pillar, a cabinet and a beam; a pipe rack's columns and beams; a corridor), moved by known
// poses, with noise, partial overlap, shuffled order and outlier lines.
// Thread-safety: value types and pure functions (the noise draws from the generator passed in).
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "algorithms/registration/registration_types.hpp"

namespace asbuilt::testing {

struct LineScene {
  std::vector<PlaneLine> lines;
  std::vector<SupportedPlane> planes;
};

// Adds a box (centre, edge lengths, turned about the vertical by `yaw_degrees`): its 6 faces as
// planes and its 12 edges as lines, segments along the whole edge.
void AddBox(LineScene& scene, const Vec3& centre, const Vec3& size, double yaw_degrees);

LineScene Room();          // 12 × 8 × 4 m room, a pillar, a cabinet, a ceiling beam: asymmetric
LineScene PipeRack();      // two rows of 4 columns, beams along and across at two levels
LineScene Corridor();      // the four long edges of a corridor, all parallel to x
LineScene SymmetricBox();  // a bare 10 × 6 × 3 m box: a half-turn maps it onto itself

RigidTransform Pose(const Vec3& axis, double degrees, const Vec3& translation);

// The scene moved by `transform` (lines' points kept nearest the origin).
LineScene Transformed(const LineScene& scene, const RigidTransform& transform);

// Each line turned by about `angle_sigma` radians and moved across itself by about `offset_sigma`
// metres; its segment ends moved along it by up to `end_jitter` metres.
void AddNoise(LineScene& scene, double angle_sigma, double offset_sigma, double end_jitter,
              std::mt19937& rng);

// `count` random lines (within a 20 m box, random directions, 1–5 m segments) appended.
void AddOutlierLines(LineScene& scene, int count, std::mt19937& rng);

// Keeps only lines whose segment midpoint has x ≥ `min_x` (plane indices are kept as they are),
// returning the kept lines' former indices.
std::vector<std::uint32_t> KeepWhereX(LineScene& scene, double min_x);

// Shuffles the lines; returns new index → old index.
std::vector<std::uint32_t> Shuffle(LineScene& scene, std::mt19937& rng);

// A PlaneLine from a segment (point nearest the origin, unit direction).
PlaneLine Segment(const Vec3& start, const Vec3& end);

}  // namespace asbuilt::testing
