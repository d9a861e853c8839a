#include "engine/archive/pose_history_json.hpp"

#include <cmath>
#include <ctime>
#include <nlohmann/json.hpp>

#include "storage/archive_meta.hpp"
#include "storage/rigid_transform.hpp"

namespace asbuilt {
namespace {

nlohmann::json VersionJson(const PoseVersion& v, std::uint64_t head) {
  nlohmann::json changes = nlohmann::json::array();
  for (const PoseChange& c : v.changes) {
    const auto before = FromPose(c.before), after = FromPose(c.after);
    const bool rigid = before.ok() && after.ok();
    changes.push_back({{"scan", c.scan},
                       {"before", PoseJson(c.before)},
                       {"after", PoseJson(c.after)},
                       {"rotation_deg", rigid ? RotationErrorDegrees(*before, *after) : NAN},
                       {"translation_m", rigid ? TranslationError(*before, *after) : NAN}});
  }
  return {{"id", v.id},
          {"parent", v.parent},
          {"description", v.description},
          {"time", UtcTimeText(v.time_unix_ms)},
          {"time_unix_ms", v.time_unix_ms},
          {"undone", v.id > head},
          {"changes", std::move(changes)}};
}

}  // namespace

nlohmann::json PoseJson(const std::array<double, 16>& pose) {
  nlohmann::json j{{"matrix", pose}};
  if (const auto rigid = FromPose(pose); rigid.ok()) {
    j["quaternion"] = ToQuaternion(*rigid);
    j["translation"] = rigid->translation;
  }
  return j;
}

std::string UtcTimeText(std::int64_t unix_ms) {
  const std::time_t seconds = static_cast<std::time_t>(unix_ms / 1000);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return buffer;
}

std::string PoseVersionJson(const PoseVersion& version, std::uint64_t head, int indent) {
  return VersionJson(version, head).dump(indent);
}

Result<std::string> PoseHistoryJson(const ReadSnapshot& snapshot, std::optional<std::uint32_t> scan,
                                    int indent, const std::vector<ScanInfo>* archive_scans) {
  ASBUILT_ASSIGN_OR_RETURN(const PoseHead head, ReadPoseHead(snapshot));
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<PoseVersion> versions, ReadPoseHistory(snapshot));
  nlohmann::json document{{"head", head.head}};
  if (scan) {
    std::vector<ScanInfo> scans;
    if (archive_scans) {
      scans = *archive_scans;
    } else {
      ASBUILT_ASSIGN_OR_RETURN(scans, ReadScans(snapshot));
    }
    const bool known =
        std::any_of(scans.begin(), scans.end(), [&](const ScanInfo& s) { return s.id == *scan; });
    if (!known) return Status::NotFound("no scan " + std::to_string(*scan) + " in the archive");
    document["scan"] = *scan;
  }
  nlohmann::json list = nlohmann::json::array();
  for (PoseVersion v : versions) {
    if (scan) {
      std::erase_if(v.changes, [&](const PoseChange& c) { return c.scan != *scan; });
      if (v.changes.empty()) continue;
    }
    list.push_back(VersionJson(v, head.head));
  }
  document["versions"] = std::move(list);
  return document.dump(indent);
}

}  // namespace asbuilt
