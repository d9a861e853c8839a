// Scene, stations and truth as JSON (the format is documented in tools/README.md, "Scene
// description").
//
// Owns: parsing scene files and stations files into validated, prepared values — every problem
// is a kBadInput naming the file and the JSON Pointer of the offending value
// ("rack.json: /objects/12/radius: must be a positive number") — and writing scenes, stations
// and the truth JSON back out. A truth JSON loads again as a scene (its "scene") and as a
// stations file (its "stations"), reproducing the simulation exactly.
// Thread-safety: pure functions.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "storage/status.hpp"
#include "tools/simulator/scene.hpp"
#include "tools/simulator/simulator.hpp"

namespace asbuilt::sim {

inline constexpr const char* kTruthFormat = "asbuilt-simulate-truth";
inline constexpr int kTruthVersion = 1;

// `source` names the text in error messages (normally the file path).
Result<Scene> ParseSceneText(std::string_view text, const std::string& source);
Result<Scene> LoadSceneFile(const std::string& path);

// A stations file is an array of stations, an object {"scanner": {...}, "stations": [...]}, or a
// truth JSON. Station settings start from `defaults` (the scene's scanner block), then the file's
// "scanner", then the station's own "scanner".
Result<std::vector<Station>> ParseStationsText(std::string_view text, const std::string& source,
                                               const ScannerSettings& defaults);
Result<std::vector<Station>> LoadStationsFile(const std::string& path,
                                              const ScannerSettings& defaults);

nlohmann::json ScannerToJson(const ScannerSettings& scanner);
nlohmann::json StationToJson(const Station& station);
nlohmann::json ObjectToJson(const SceneObject& object, std::size_t id);
nlohmann::json SceneToJson(const Scene& scene);

struct TruthInfo {
  std::uint64_t seed = 1;
  std::string ptx_path;     // where the PTX went ("-" for standard output)
  std::string labels_path;  // empty: no labels file
};

// The truth document: format/version, seed, outputs, label encoding, the scene (objects with
// their ids) and the stations, each with its statistics.
nlohmann::json TruthJson(const Scene& scene, const std::vector<Station>& stations,
                         const std::vector<StationStats>& stats, const TruthInfo& info);

// Writes `document` (pretty-printed) to `path`; kIoError names the file.
Status WriteJsonFile(const nlohmann::json& document, const std::string& path);

}  // namespace asbuilt::sim
