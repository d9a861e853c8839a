#include "engine/archive/sharded_job.hpp"

#include <algorithm>
#include <charconv>
#include <map>
#include <sstream>

#include "engine/archive/archive_federation.hpp"
#include "engine/run/archive_lock.hpp"
#include "storage/shard_catalogue.hpp"

namespace asbuilt {
namespace {

// The output layers' entries over the union of the stores' catalogues, as LayerWriter allocates
// them on one store holding that union.
Result<std::vector<LayerInfo>> PlanLayers(const FederatedArchive& archive,
                                          const std::vector<OutputLayer>& outputs) {
  std::map<std::string, std::pair<LayerInfo, std::string>> by_name;  // entry, first store
  std::uint16_t next_id = kFirstCustomLayer;
  for (const auto& store : archive.stores()) {
    ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, store->Snapshot());
    ASBUILT_ASSIGN_OR_RETURN(const std::vector<LayerInfo> layers, ReadLayers(snapshot));
    for (const LayerInfo& layer : layers) {
      if (layer.id >= next_id) next_id = static_cast<std::uint16_t>(layer.id + 1);
      const auto [held, fresh] = by_name.try_emplace(layer.name, layer, store->directory());
      if (!fresh && (held->second.first.id != layer.id || held->second.first.kind != layer.kind))
        return Status::BadInput(
            "layer '" + layer.name + "' is id " + std::to_string(held->second.first.id) + " in " +
            held->second.second + " but id " + std::to_string(layer.id) + " in " +
            store->directory() + ": these stores are not shards of one archive");
    }
  }
  std::vector<LayerInfo> planned;
  for (const OutputLayer& output : outputs) {
    if (const auto found = by_name.find(output.name); found != by_name.end()) {
      if (found->second.first.kind != output.kind)
        return Status::InvalidArgument("layer '" + output.name + "' exists and is not a " +
                                       std::string(LayerKindName(output.kind)) + " layer");
      planned.push_back(found->second.first);
      continue;
    }
    if (next_id == 0xffff) return Status::Unsupported("the layer catalogue is full");
    planned.push_back({next_id++, output.name, output.kind});
  }
  return planned;
}

bool ParseNumber(const std::string& word, std::uint64_t& value) {
  const char* last = word.data() + word.size();
  const auto parsed = std::from_chars(word.data(), last, value);
  return !word.empty() && parsed.ec == std::errc() && parsed.ptr == last;
}

}  // namespace

std::uint64_t ShardedJobPlan::points() const {
  std::uint64_t sum = 0;
  for (const JobStore& store : stores)
    sum += store.points;
  return sum;
}

std::size_t ShardedJobPlan::scans() const {
  std::size_t sum = 0;
  for (const JobStore& store : stores)
    sum += store.scans.size();
  return sum;
}

Result<ShardedJobPlan> PlanShardedJob(const std::string& archive, const std::string& scan,
                                      const std::vector<OutputLayer>& outputs,
                                      std::uint32_t workers) {
  StoreOptions read;
  read.read_only = true;
  ASBUILT_ASSIGN_OR_RETURN(const FederatedArchive federated, FederatedArchive::Open(archive, read));
  ShardedJobPlan plan;
  plan.workers = std::max(1u, workers);
  std::uint32_t chosen = 0;
  if (!scan.empty()) {
    ASBUILT_ASSIGN_OR_RETURN(const FederatedArchive::Located located, federated.FindScan(scan));
    chosen = located.scan.id;
  }
  for (const auto& store : federated.stores()) {
    ASBUILT_ASSIGN_OR_RETURN(const std::vector<ScanInfo> scans, ReadScans(*store));
    JobStore job{store->directory(), 0, {}, 0};
    for (const ScanInfo& info : scans) {
      if (!scan.empty() && info.id != chosen) continue;
      job.scans.push_back(info.id);
      job.points += info.stats.points;
    }
    std::sort(job.scans.begin(), job.scans.end());
    if (!job.scans.empty()) plan.stores.push_back(std::move(job));
  }
  if (plan.stores.empty()) return Status::NotFound(archive + ": holds no scan");
  std::vector<std::uint64_t> points;
  for (const JobStore& store : plan.stores)
    points.push_back(store.points);
  const std::vector<std::uint32_t> worker_of = AssignShards(points, plan.workers);
  for (std::size_t i = 0; i < plan.stores.size(); ++i)
    plan.stores[i].worker = worker_of[i];
  ASBUILT_ASSIGN_OR_RETURN(plan.layers, PlanLayers(federated, outputs));
  return plan;
}

// "workers N", then "layer ID KIND NAME" and "store WORKER POINTS SCANS ID... DIRECTORY" lines.
std::string EncodeJobPlan(const ShardedJobPlan& plan) {
  std::string text = "workers " + std::to_string(plan.workers) + "\n";
  for (const LayerInfo& layer : plan.layers)
    text += "layer " + std::to_string(layer.id) + " " +
            std::to_string(static_cast<int>(layer.kind)) + " " + layer.name + "\n";
  for (const JobStore& store : plan.stores) {
    text += "store " + std::to_string(store.worker) + " " + std::to_string(store.points) + " " +
            std::to_string(store.scans.size());
    for (const std::uint32_t id : store.scans)
      text += " " + std::to_string(id);
    text += " " + store.directory + "\n";
  }
  return text;
}

Result<ShardedJobPlan> DecodeJobPlan(const std::string& text) {
  ShardedJobPlan plan;
  std::istringstream lines(text);
  std::string line;
  for (std::size_t number = 1; std::getline(lines, line); ++number) {
    std::istringstream words(line);
    std::string kind, a, b, c;
    words >> kind >> a;
    std::uint64_t x = 0, y = 0, n = 0;
    bool good = ParseNumber(a, x);
    if (kind == "workers" && good) {
      plan.workers = static_cast<std::uint32_t>(x);
    } else if (kind == "layer" && good && (words >> b) && ParseNumber(b, y) && y <= 2) {
      std::string name;
      std::getline(words >> std::ws, name);
      good = !name.empty() && x < 0xffff;
      plan.layers.push_back({static_cast<std::uint16_t>(x), name, static_cast<LayerKind>(y)});
    } else if (kind == "store" && good && (words >> b >> c) && ParseNumber(b, y) &&
               ParseNumber(c, n)) {
      JobStore store{{}, static_cast<std::uint32_t>(x), {}, y};
      for (std::uint64_t i = 0; i < n && good; ++i) {
        std::string id;
        std::uint64_t value = 0;
        good = (words >> id) && ParseNumber(id, value);
        store.scans.push_back(static_cast<std::uint32_t>(value));
      }
      std::getline(words >> std::ws, store.directory);
      good = good && !store.directory.empty();
      plan.stores.push_back(std::move(store));
    } else {
      good = false;
    }
    if (!good)
      return Status::Corruption("job plan line " + std::to_string(number) + ": '" + line + "'");
  }
  return plan;
}

Status EnsureJobLayers(TileStore& store, const std::vector<LayerInfo>& layers) {
  WriteBatch batch;
  bool any = false;
  {
    ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, store.Snapshot());
    ASBUILT_ASSIGN_OR_RETURN(const std::vector<LayerInfo> held, ReadLayers(snapshot));
    for (const LayerInfo& layer : layers) {
      const auto same_name = std::find_if(held.begin(), held.end(),
                                          [&](const LayerInfo& h) { return h.name == layer.name; });
      const auto same_id = std::find_if(held.begin(), held.end(),
                                        [&](const LayerInfo& h) { return h.id == layer.id; });
      if (same_name != held.end() && same_name->id == layer.id && same_name->kind == layer.kind)
        continue;
      if (same_name != held.end() || same_id != held.end())
        return Status::BadInput(store.directory() + ": its layer catalogue disagrees with the " +
                                "job's entry for '" + layer.name + "' (id " +
                                std::to_string(layer.id) + ")");
      PutLayer(batch, layer);
      any = true;
    }
  }  // the snapshot ends before writing
  if (any) ASBUILT_RETURN_IF_ERROR(store.Apply(batch).status());
  return Status::Ok();
}

Status RunWorkerStores(const ShardedJobPlan& plan, std::uint32_t worker, const StoreWork& work) {
  for (const JobStore& which : plan.stores) {
    if (which.worker != worker) continue;
    ASBUILT_ASSIGN_OR_RETURN(auto store, OpenArchive(which.directory, StoreOptions{}));
    {
      ASBUILT_ASSIGN_OR_RETURN(const ArchiveLock lock,
                               ArchiveLock::Acquire(which.directory, "layer catalogue"));
      ASBUILT_RETURN_IF_ERROR(EnsureJobLayers(*store, plan.layers));
    }
    ASBUILT_RETURN_IF_ERROR(work(*store, which));
  }
  return Status::Ok();
}

}  // namespace asbuilt
