// The pose history as JSON: what `asbuilt pose ARCHIVE history --json` prints and the query API's
// Archive.poseHistory answers — one function, so the two cannot drift apart.
//
// Owns: the document {"head", "scan"?, "versions": [{"id", "parent", "description", "time",
// "time_unix_ms", "undone", "changes": [{"scan", "before", "after", "rotation_deg",
// "translation_m"}]}]}, each pose {"matrix" (row-major world ← scanner), "quaternion" (w, x, y,
// z), "translation"}; and the UTC time text of a stored version.
// Thread-safety: pure functions over a snapshot.
#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "storage/archive_meta.hpp"
#include "storage/pose_history.hpp"
#include "storage/status.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

// One pose as {"matrix", "quaternion", "translation"} (the last two only when it is rigid): the
// form every pose takes in the CLI's and the API's JSON.
nlohmann::json PoseJson(const std::array<double, 16>& pose);

// "2026-12-24T17:42:20Z".
std::string UtcTimeText(std::int64_t unix_ms);

// One version as its JSON object text (compact), `head` telling whether it is undone.
std::string PoseVersionJson(const PoseVersion& version, std::uint64_t head, int indent = -1);

// Every stored version (storage/pose_history.hpp ReadPoseHistory order); with `scan`, only the
// versions that changed that scan, each with that scan's change only ("scan" then names it).
// kNotFound naming the scan when the snapshot has no such scan — or, given `archive_scans` (an
// unmerged archive's scans of every store: the poses live in the base, its scans in the shards),
// when they have none; the store's errors otherwise.
Result<std::string> PoseHistoryJson(const ReadSnapshot& snapshot,
                                    std::optional<std::uint32_t> scan = std::nullopt,
                                    int indent = -1,
                                    const std::vector<ScanInfo>* archive_scans = nullptr);

}  // namespace asbuilt
