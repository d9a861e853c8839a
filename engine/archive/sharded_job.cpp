#include "engine/archive/sharded_job.hpp"

#include <algorithm>
#include <charconv>
#include <map>
#include <optional>
#include <sstream>

#include "engine/archive/archive_federation.hpp"
#include "engine/run/archive_lock.hpp"
#include "index/tile_grid.hpp"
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

// The rest of a band line after its worker, points and scan: rows, the home's length, the home
// and the band store's directory.
bool DecodeBand(std::istringstream& words, std::uint32_t worker, std::uint64_t points,
                std::uint32_t scan, std::vector<JobBand>& bands) {
  std::string begin, end, length;
  std::uint64_t row_begin = 0, row_end = 0, size = 0;
  if (!(words >> begin >> end >> length) || !ParseNumber(begin, row_begin) ||
      !ParseNumber(end, row_end) || !ParseNumber(length, size) || row_begin >= row_end)
    return false;
  std::string rest;
  std::getline(words, rest);
  if (rest.size() < size + 3 || rest[0] != ' ' || rest[size + 1] != ' ') return false;
  bands.push_back({scan, static_cast<std::uint32_t>(row_begin), static_cast<std::uint32_t>(row_end),
                   worker, points, rest.substr(1, size), rest.substr(size + 2)});
  return true;
}

}  // namespace

std::uint64_t ShardedJobPlan::points() const {
  std::uint64_t sum = 0;
  for (const JobStore& store : stores)
    sum += store.points;
  for (const JobBand& band : bands)
    sum += band.points;
  return sum;
}

std::size_t ShardedJobPlan::scans() const {
  std::size_t sum = 0;
  for (const JobStore& store : stores)
    sum += store.scans.size();
  for (std::size_t i = 0; i < bands.size(); ++i)
    sum += i == 0 || bands[i].scan != bands[i - 1].scan;
  return sum;
}

std::string BandDirectory(const std::string& archive, std::uint32_t worker) {
  return archive + "/bands/" + std::to_string(worker);
}

namespace {

// A chosen scan and the store holding it.
struct ChosenScan {
  ScanInfo info;
  std::size_t store = 0;
};

// The bands of `scan` when it holds more than `share` points: ceil(points / share) of equal tile
// rows, at most one a tile row; none otherwise.
Result<std::vector<JobBand>> BandsOf(const ScanInfo& scan, const std::string& home,
                                     std::uint64_t share) {
  if (share == 0 || scan.stats.points <= share) return std::vector<JobBand>{};
  ASBUILT_ASSIGN_OR_RETURN(
      const TileGrid grid,
      TileGrid::Create(scan.columns, scan.rows, scan.tile_size, scan.azimuth_wraps));
  const std::uint64_t rows = grid.tile_rows();
  const std::uint64_t count =
      std::min<std::uint64_t>(rows, (scan.stats.points + share - 1) / share);
  std::vector<JobBand> bands;
  if (count < 2) return bands;
  for (std::uint64_t k = 0; k < count; ++k) {
    JobBand band;
    band.scan = scan.id;
    band.row_begin = static_cast<std::uint32_t>(k * rows / count);
    band.row_end = static_cast<std::uint32_t>((k + 1) * rows / count);
    band.points = scan.stats.points * (band.row_end - band.row_begin) / rows;
    band.home = home;
    bands.push_back(std::move(band));
  }
  return bands;
}

void SortBands(ShardedJobPlan& plan) {
  std::sort(plan.bands.begin(), plan.bands.end(), [](const JobBand& a, const JobBand& b) {
    return std::pair(a.scan, a.row_begin) < std::pair(b.scan, b.row_begin);
  });
}

// Fewer stores than workers (an unsharded archive of many scans): the scans are the units, not
// the stores. Every scan left whole and every band is placed by AssignShards of their points;
// a store is written by the worker its first scan went to, and each of its scans placed on
// another worker becomes a band of all its tile rows, written into that worker's band store
// and folded into the scan's store at the end as any band is.
Status SpreadScans(const std::string& archive, const std::vector<ChosenScan>& scans,
                   std::vector<JobStore>& stores, ShardedJobPlan& plan) {
  std::vector<const ChosenScan*> whole;  // the scans not split into bands, by store then id
  std::vector<std::uint64_t> points;
  for (const ChosenScan& chosen : scans) {
    const std::vector<std::uint32_t>& held = stores[chosen.store].scans;
    if (std::find(held.begin(), held.end(), chosen.info.id) == held.end()) continue;
    whole.push_back(&chosen);
    points.push_back(chosen.info.stats.points);
  }
  for (const JobBand& band : plan.bands)
    points.push_back(band.points);
  const std::vector<std::uint32_t> worker_of = AssignShards(points, plan.workers);
  for (std::size_t i = 0; i < plan.bands.size(); ++i) {
    plan.bands[i].worker = worker_of[whole.size() + i];
    plan.bands[i].directory = BandDirectory(archive, plan.bands[i].worker);
  }
  std::vector<std::optional<std::uint32_t>> writer(stores.size());
  for (JobStore& store : stores)
    store = JobStore{store.directory, 0, {}, 0};
  for (std::size_t i = 0; i < whole.size(); ++i) {
    const ChosenScan& chosen = *whole[i];
    JobStore& store = stores[chosen.store];
    if (!writer[chosen.store]) writer[chosen.store] = worker_of[i];
    if (worker_of[i] == *writer[chosen.store]) {
      store.scans.push_back(chosen.info.id);
      store.points += chosen.info.stats.points;
      continue;
    }
    ASBUILT_ASSIGN_OR_RETURN(const TileGrid grid,
                             TileGrid::Create(chosen.info.columns, chosen.info.rows,
                                              chosen.info.tile_size, chosen.info.azimuth_wraps));
    plan.bands.push_back({chosen.info.id, 0, static_cast<std::uint32_t>(grid.tile_rows()),
                          worker_of[i], chosen.info.stats.points, store.directory,
                          BandDirectory(archive, worker_of[i])});
  }
  SortBands(plan);
  for (std::size_t k = 0; k < stores.size(); ++k)
    if (!stores[k].scans.empty()) {
      stores[k].worker = *writer[k];
      plan.stores.push_back(std::move(stores[k]));
    }
  return Status::Ok();
}

}  // namespace

Result<ShardedJobPlan> PlanShardedJob(const std::string& archive, const std::string& scan,
                                      const std::vector<OutputLayer>& outputs,
                                      std::uint32_t workers, bool row_bands) {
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
  std::vector<ChosenScan> scans;
  std::uint64_t total = 0;
  for (std::size_t s = 0; s < federated.stores().size(); ++s) {
    ASBUILT_ASSIGN_OR_RETURN(std::vector<ScanInfo> held, ReadScans(*federated.stores()[s]));
    std::sort(held.begin(), held.end(),
              [](const ScanInfo& a, const ScanInfo& b) { return a.id < b.id; });
    for (ScanInfo& info : held) {
      if (!scan.empty() && info.id != chosen) continue;
      total += info.stats.points;
      scans.push_back({std::move(info), s});
    }
  }
  if (scans.empty()) return Status::NotFound(archive + ": holds no scan");
  const std::uint64_t share =
      row_bands && plan.workers > 1 ? (total + plan.workers - 1) / plan.workers : 0;
  std::vector<JobStore> stores(federated.stores().size());
  for (const ChosenScan& chosen_scan : scans) {
    const std::string& home = federated.stores()[chosen_scan.store]->directory();
    ASBUILT_ASSIGN_OR_RETURN(std::vector<JobBand> bands, BandsOf(chosen_scan.info, home, share));
    if (!bands.empty()) {
      for (JobBand& band : bands)
        plan.bands.push_back(std::move(band));
      continue;
    }
    JobStore& store = stores[chosen_scan.store];
    store.directory = home;
    store.scans.push_back(chosen_scan.info.id);
    store.points += chosen_scan.info.stats.points;
  }
  const auto holding = static_cast<std::uint32_t>(std::count_if(
      stores.begin(), stores.end(), [](const JobStore& s) { return !s.scans.empty(); }));
  if (row_bands && plan.workers > 1 && holding < plan.workers) {
    ASBUILT_RETURN_IF_ERROR(SpreadScans(archive, scans, stores, plan));
  } else {
    SortBands(plan);
    std::vector<std::uint64_t> points;
    for (JobStore& store : stores)
      if (!store.scans.empty()) {
        points.push_back(store.points);
        plan.stores.push_back(std::move(store));
      }
    for (const JobBand& band : plan.bands)
      points.push_back(band.points);
    const std::vector<std::uint32_t> worker_of = AssignShards(points, plan.workers);
    for (std::size_t i = 0; i < plan.stores.size(); ++i)
      plan.stores[i].worker = worker_of[i];
    for (std::size_t i = 0; i < plan.bands.size(); ++i) {
      JobBand& band = plan.bands[i];
      band.worker = worker_of[plan.stores.size() + i];
      band.directory = BandDirectory(archive, band.worker);
    }
  }
  ASBUILT_ASSIGN_OR_RETURN(plan.layers, PlanLayers(federated, outputs));
  return plan;
}

// "workers N", then "layer ID KIND NAME", "store WORKER POINTS SCANS ID... DIRECTORY" and
// "band WORKER POINTS SCAN ROW_BEGIN ROW_END HOME_LENGTH HOME DIRECTORY" lines.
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
  for (const JobBand& band : plan.bands)
    text += "band " + std::to_string(band.worker) + " " + std::to_string(band.points) + " " +
            std::to_string(band.scan) + " " + std::to_string(band.row_begin) + " " +
            std::to_string(band.row_end) + " " + std::to_string(band.home.size()) + " " +
            band.home + " " + band.directory + "\n";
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
    } else if (kind == "band" && good && (words >> b >> c) && ParseNumber(b, y) &&
               ParseNumber(c, n)) {
      good = DecodeBand(words, static_cast<std::uint32_t>(x), y, static_cast<std::uint32_t>(n),
                        plan.bands);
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

Status RunWorkerStores(const ShardedJobPlan& plan, std::uint32_t worker, const StoreWork& work,
                       const BandWork& band) {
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
  for (const JobBand& which : plan.bands) {
    if (which.worker != worker) continue;
    if (!band) return Status::Internal("this job has row bands and no band work");
    StoreOptions make;
    make.create = true;
    ASBUILT_ASSIGN_OR_RETURN(auto band_store, OpenArchive(which.directory, make));
    {
      ASBUILT_ASSIGN_OR_RETURN(const ArchiveLock lock,
                               ArchiveLock::Acquire(which.directory, "layer catalogue"));
      ASBUILT_RETURN_IF_ERROR(EnsureJobLayers(*band_store, plan.layers));
    }
    StoreOptions read;
    read.read_only = true;
    ASBUILT_ASSIGN_OR_RETURN(const auto home, OpenArchive(which.home, read));
    ASBUILT_RETURN_IF_ERROR(band(*home, *band_store, which));
  }
  return Status::Ok();
}

}  // namespace asbuilt
