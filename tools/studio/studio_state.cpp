#include "tools/studio/studio_state.hpp"

#include <nlohmann/json.hpp>

#include "algorithms/model/feature_json.hpp"
#include "engine/imaging/shading_choice.hpp"
#include "tools/studio/studio_request.hpp"

namespace asbuilt::studio {

using nlohmann::json;

std::shared_ptr<const std::string> State::CachedTile(const TileKey& key) {
  std::lock_guard lock(tile_mutex);
  const auto it = tile_index.find(key);
  if (it == tile_index.end()) return nullptr;
  tile_lru.splice(tile_lru.begin(), tile_lru, it->second);
  return it->second->second;
}

void State::CacheTile(const TileKey& key, std::shared_ptr<const std::string> png,
                      std::uint64_t seen) {
  std::lock_guard lock(tile_mutex);
  // Refresh stores the stamp before it takes tile_mutex to drop: a tile from an older snapshot
  // is refused here or dropped there.
  if (seen < stamp.load() || tile_index.count(key)) return;
  tile_bytes += png->size();
  tile_lru.emplace_front(key, std::move(png));
  tile_index[key] = tile_lru.begin();
  while (tile_bytes > kTileCacheBytes && tile_lru.size() > 1) {
    tile_bytes -= tile_lru.back().second->size();
    tile_index.erase(tile_lru.back().first);
    tile_lru.pop_back();
  }
}

Result<Shading> State::ShadingOf(const FederatedArchive::Located& found, ImageKind kind) {
  const TileStore& holder = *found.store;  // the base, or the shard holding the scan
  const ScanInfo& scan = found.scan;
  std::shared_ptr<ShadingEntry> entry;
  {
    std::lock_guard lock(shading_mutex);
    auto& slot = shadings[{scan.id, kind}];
    if (!slot) slot = std::make_shared<ShadingEntry>();
    entry = slot;
  }
  std::lock_guard lock(entry->mutex);
  if (!entry->shading) {  // the stored overview's where it is current, else the sampled pass
    ASBUILT_ASSIGN_OR_RETURN(entry->shading,
                             ChooseShading(holder, scan, kind, std::nullopt, std::nullopt,
                                           options.budget.threads, kStretchTiles));
  }
  return *entry->shading;
}

Result<std::uint64_t> State::Refresh() {
  // The sum over the stores (base and shards) of their last transaction ids: it grows whenever
  // any of them commits.
  std::uint64_t txn = 0;
  for (const auto& held : archive.stores()) {
    ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, held->Snapshot());
    txn += snapshot.txn_id();
  }
  std::lock_guard refreshing(stamp_mutex);
  if (txn <= stamp.load()) return stamp.load();
  stamp.store(txn);
  // Invalidate (of any key) raises the cache's bar, so a window reading an older snapshot caches
  // nothing from now on; Clear drops the rest.
  cells->Invalidate(asbuilt::TileKey{}, txn);
  cells->Clear();
  {
    std::lock_guard lock(shading_mutex);
    shadings.clear();
  }
  std::lock_guard lock(tile_mutex);
  tile_lru.clear();
  tile_index.clear();
  tile_bytes = 0;
  return txn;
}

ApiAnswer State::Edit(const api::EditMaker& make) {
  auto applied = api::ApplyEdit(store, options.archive, make);
  if (!applied.ok()) return Error(applied.status());
  json features = json::array();
  for (const auto* list : {&applied->edit.added, &applied->edit.replaced})
    for (const Feature& f : *list)
      features.push_back(FeatureJson(f));
  return Json({{"version", VersionJson(applied->version)},
               {"head", applied->version.id},
               {"features", std::move(features)}});
}

}  // namespace asbuilt::studio
