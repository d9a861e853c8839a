// Two simulated stations of a built-in scene (the simulator's truth poses in the PTX headers)
// ingested into one archive with their `normals` layers: the registration tests' and benchmark's
// scan pair, whose true target ← source is known.
// Thread-safety: one owner.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "storage/archive_meta.hpp"
#include "storage/rigid_transform.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt::testing {

struct StationPairSpec {
  std::string scene = "hall";  // a built-in scene: hall, pipe-rack, monument, targets
  std::uint32_t columns = 720, rows = 360;
  int stations = 2;  // placed by the simulator; the pair is the first two
  // "area": PlaceStations (the scene's station area); "around": PlaceStationsAround.
  std::string layout = "area";
  unsigned threads = 2;
  std::uint32_t tile_size = 64;
  std::uint64_t seed = 1;
};

struct StationPair {
  std::string archive;
  std::unique_ptr<TileStore> store;  // read-only
  ScanInfo source, target;           // scans 1 and 0
  RigidTransform truth;              // target ← source from the simulator's poses
  double simulate_seconds = 0, ingest_seconds = 0, normals_seconds = 0;
};

// Simulates `spec` into `directory`/pair.ptx, ingests it into `directory`/archive and computes
// the normals; the first error otherwise.
Result<StationPair> MakeStationPair(const std::string& directory, const StationPairSpec& spec);

}  // namespace asbuilt::testing
