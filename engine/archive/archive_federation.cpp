#include "engine/archive/archive_federation.hpp"

#include <algorithm>
#include <filesystem>

#include "storage/shard_catalogue.hpp"

namespace asbuilt {

Result<FederatedArchive> FederatedArchive::Open(const std::string& archive,
                                                const StoreOptions& options) {
  FederatedArchive federated;
  ASBUILT_ASSIGN_OR_RETURN(auto base, OpenArchive(archive, options));
  federated.stores_.push_back(std::move(base));
  ASBUILT_ASSIGN_OR_RETURN(const auto catalogue, ReadCatalogue(archive));
  if (!catalogue) return federated;
  StoreOptions read;
  read.read_only = true;
  for (std::uint32_t k = 0; k < catalogue->shards; ++k) {
    const std::string shard = ShardDirectory(archive, k);
    std::error_code error;
    if (!std::filesystem::exists(shard + "/data.mdb", error)) continue;  // not started yet
    auto store = OpenArchive(shard, read);
    if (!store.ok())
      return Status(store.status().code(), "shard " + std::to_string(k) + " of " + archive + ": " +
                                               store.status().message());
    federated.stores_.push_back(std::move(store).value());
  }
  return federated;
}

std::vector<const TileStore*> FederatedArchive::StorePointers() const {
  std::vector<const TileStore*> stores;
  for (const auto& store : stores_)
    stores.push_back(store.get());
  return stores;
}

Status FederatedArchive::RefuseLayerWrites(const std::string& archive,
                                           const std::string& what) const {
  if (shards() == 0) return Status::Ok();
  return Status::Unsupported(
      what + " writes layers beside scans, and " + archive + " holds " + std::to_string(shards()) +
      " unmerged shard(s) of a --cluster job: run `asbuilt merge " + archive +
      "` first, or the command itself (with or without --cluster), which writes every shard as "
      "one job");
}

Result<std::vector<ScanInfo>> FederatedArchive::Scans() const {
  std::vector<ScanInfo> scans;
  for (const auto& store : stores_) {
    ASBUILT_ASSIGN_OR_RETURN(std::vector<ScanInfo> some, ReadScans(*store));
    for (ScanInfo& scan : some)
      scans.push_back(std::move(scan));
  }
  std::sort(scans.begin(), scans.end(),
            [](const ScanInfo& a, const ScanInfo& b) { return a.id < b.id; });
  return scans;
}

Result<std::vector<LayerInfo>> FederatedArchive::Layers() const {
  std::vector<LayerInfo> layers;
  for (const auto& store : stores_) {
    ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, store->Snapshot());
    ASBUILT_ASSIGN_OR_RETURN(std::vector<LayerInfo> some, ReadLayers(snapshot));
    for (LayerInfo& layer : some)
      if (std::none_of(layers.begin(), layers.end(),
                       [&](const LayerInfo& l) { return l.id == layer.id; }))
        layers.push_back(std::move(layer));
  }
  std::sort(layers.begin(), layers.end(),
            [](const LayerInfo& a, const LayerInfo& b) { return a.id < b.id; });
  return layers;
}

Result<FederatedArchive::Located> FederatedArchive::FindScan(const std::string& id_or_name) const {
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<ScanInfo> scans, Scans());
  ASBUILT_ASSIGN_OR_RETURN(ScanInfo scan, asbuilt::FindScan(scans, id_or_name));
  // An archive of one store (the usual case, and every studio tile) needs no second look.
  if (stores_.size() == 1) return Located{stores_.front().get(), std::move(scan), 0};
  for (std::size_t k = 0; k < stores_.size(); ++k) {
    ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, stores_[k]->Snapshot());
    ASBUILT_ASSIGN_OR_RETURN(const auto found, ReadScan(snapshot, scan.id));
    if (found) return Located{stores_[k].get(), std::move(scan), k};
  }
  return Status::Internal("scan " + std::to_string(scan.id) + " vanished while it was looked up");
}

Result<ArchiveSummary> SummarizeFederated(const FederatedArchive& archive) {
  ASBUILT_ASSIGN_OR_RETURN(ArchiveSummary whole, SummarizeArchive(archive.base()));
  for (std::size_t k = 1; k < archive.stores().size(); ++k) {
    ASBUILT_ASSIGN_OR_RETURN(ArchiveSummary shard, SummarizeArchive(*archive.stores()[k]));
    for (ScanInfo& scan : shard.scans)
      whole.scans.push_back(std::move(scan));
    for (LayerInfo& layer : shard.layers) {
      const bool known = std::any_of(whole.layers.begin(), whole.layers.end(),
                                     [&](const LayerInfo& l) { return l.id == layer.id; });
      if (!known) whole.layers.push_back(std::move(layer));
    }
    for (LayerUsage& usage : shard.usage)
      whole.usage.push_back(std::move(usage));
    whole.points += shard.points;
    whole.tile_bytes += shard.tile_bytes;
    whole.tile_raw_bytes += shard.tile_raw_bytes;
    whole.point_layer_bytes += shard.point_layer_bytes;
    whole.disk_bytes += shard.disk_bytes;
  }
  std::sort(whole.scans.begin(), whole.scans.end(),
            [](const ScanInfo& a, const ScanInfo& b) { return a.id < b.id; });
  std::sort(whole.layers.begin(), whole.layers.end(),
            [](const LayerInfo& a, const LayerInfo& b) { return a.id < b.id; });
  std::sort(whole.usage.begin(), whole.usage.end(), [](const LayerUsage& a, const LayerUsage& b) {
    return std::pair(a.scan, a.layer) < std::pair(b.scan, b.layer);
  });
  return whole;
}

}  // namespace asbuilt
