// PoseHistory: the scans' poses (ScanInfo::pose, world ← scanner) as a versioned, reversible
// history in the `meta` database — each change of poses (`asbuilt pose set`, a site
// registration) one version that keeps the poses it replaced, so undo gives them back exactly.
//
// Owns: the history's key range (keys private to pose_history.cpp; big-endian numbers):
//   "pose/head"                    PoseHead: the current version, the next version id
//   "pose/version/" + version:u64  PoseVersion: parent, description, time, and per scan changed
//                                  its pose and world box before and after
// and the rule that a version and the ScanInfo records it changes are written in ONE transaction.
//
// Versions (as storage/model_store.hpp's, the same read-check-write, storage/guarded_commit.hpp):
// each edit writes version `next` whose parent is the head and moves the head to it; undo
// writes each change's `before` into its scan's record and moves the head to the parent; redo
// writes `after` again and moves the head forward, until the next edit, which drops the undone
// versions. The current poses live in the ScanInfo records (every reader of a pose — exports in
// the world frame, points in a box, images with the model, the query API — reads them there);
// the history records how they got there.
//
// World box: a scan's `bbox_world` after a change is the box of its scanner box's eight corners
// moved by the new pose — conservative (it contains every point, and may be larger than the
// points' own box by up to √3 for a rotation of 45°); undo restores the box that was stored.
//
// A scan whose pose changed outside the history since a version (an ingest --replace writes the
// file's pose) makes undo and redo of that version refuse (kInvalidArgument naming the scan), so
// they never overwrite a pose they did not write; a scan deleted since is skipped and listed.
// Thread-safety: free functions; writers take turns in a process and are guarded by the head
// record across processes. The CLI also holds the archive lock (engine/run/archive_lock.hpp), so
// no ingest rewrites a ScanInfo record meanwhile.
// REQUIRES (writers): no snapshot of the calling thread is open (the map may need to grow).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "storage/status.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

inline constexpr std::uint16_t kPoseSchemaVersion = 1;

struct PoseHead {
  std::uint64_t head = 0;  // 0: no change yet, or all undone (the poses ingest wrote)
  std::uint64_t next_version = 1;
  friend bool operator==(const PoseHead&, const PoseHead&) = default;
};

struct PoseChange {
  std::uint32_t scan = 0;
  std::array<double, 16> before{}, after{};  // row-major world ← scanner
  bool has_box = false;                      // the scan had a bounding box (a non-empty scan)
  std::array<double, 6> box_before{}, box_after{};  // bbox_world
  friend bool operator==(const PoseChange&, const PoseChange&) = default;
};

struct PoseVersion {
  std::uint64_t id = 0;
  std::uint64_t parent = 0;
  std::string description;  // "set scan 3", "register site: 8 scans, 16 links (pose graph)"
  std::int64_t time_unix_ms = 0;
  std::vector<PoseChange> changes;  // ascending by scan
  friend bool operator==(const PoseVersion&, const PoseVersion&) = default;
};

// One change of poses: new world ← scanner poses by scan id (each scan once, present in the
// archive, each pose a rigid 4 × 4 — re-orthonormalised as storage/rigid_transform.hpp's FromPose
// does). An empty edit is refused.
struct PoseEdit {
  std::string description;
  std::vector<std::pair<std::uint32_t, std::array<double, 16>>> poses;
};

// What undo or redo did: the version, and the scans of it that the archive no longer has.
struct PoseStep {
  PoseVersion version;
  std::vector<std::uint32_t> skipped;
};

Result<PoseHead> ReadPoseHead(const ReadSnapshot& snapshot);
// Every stored version in id order: the head's ancestry, then the undone versions after it.
Result<std::vector<PoseVersion>> ReadPoseHistory(const ReadSnapshot& snapshot);

// Decodes every record of the history and checks that the head's version is stored and each
// record is the one its key names: the problems found, one a record (`asbuilt verify` reports
// them). Fails only when the snapshot cannot be read.
Result<std::vector<std::string>> CheckPoseRecords(const ReadSnapshot& snapshot);

// Validates and writes `edit` as a new version with the scans' new poses and world boxes; returns
// the version. kInvalidArgument (nothing written) naming the scan when the edit is invalid.
Result<PoseVersion> ApplyPoseEdit(TileStore& store, const PoseEdit& edit);
// Gives the head version's scans their poses from before it. kInvalidArgument at version 0.
Result<PoseStep> UndoPoseEdit(TileStore& store);
// Gives the version undone last its poses again. kInvalidArgument when there is none.
Result<PoseStep> RedoPoseEdit(TileStore& store);

// The world box of a scanner-frame box under `pose`: the box of its eight corners moved.
std::array<double, 6> WorldBoxOf(const std::array<double, 6>& scanner_box,
                                 const std::array<double, 16>& pose);

}  // namespace asbuilt
