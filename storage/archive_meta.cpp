#include "storage/archive_meta.hpp"

#include <algorithm>
#include <charconv>

#include "storage/capnp_support.hpp"

namespace asbuilt {
namespace {

constexpr std::string_view kFormatVersionKey = "format_version";
constexpr std::string_view kSettingsKey = "settings";
constexpr std::string_view kScanPrefix = "scan/";
constexpr std::string_view kLayerPrefix = "layer/";
constexpr std::string_view kNextScanIdKey = "next_scan_id";
constexpr int kMetaZstdLevel = 3;

std::string BigEndianKey(std::string_view prefix, std::uint64_t id, int bytes) {
  std::string key(prefix);
  for (int i = bytes - 1; i >= 0; --i)
    key += static_cast<char>((id >> (8 * i)) & 0xff);
  return key;
}

std::span<const std::uint8_t> Bytes(std::string_view text) {
  return {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()};
}

template <typename Reader, typename Fn>
Status ReadMessage(std::span<const std::uint8_t> blob, const std::string& what, Fn&& fill) {
  capnp_support::DecodedMessage message;
  ASBUILT_RETURN_IF_ERROR(capnp_support::DecodeMessage(blob, 16u << 20, message).WithContext(what));
  try {
    return fill(message.reader->getRoot<Reader>());
  } catch (const kj::Exception& e) {
    return Status::Corruption(what + ": malformed: " + e.getDescription().cStr());
  }
}

void FillBox(::capnp::List<double>::Builder list, const std::array<double, 6>& box) {
  for (unsigned i = 0; i < 6; ++i)
    list.set(i, box[i]);
}

Status ReadBox(::capnp::List<double>::Reader list, std::array<double, 6>& box, bool& present) {
  if (list.size() == 0) return Status::Ok();
  if (list.size() != 6)
    return Status::Corruption("bounding box has " + std::to_string(list.size()) + " values");
  for (unsigned i = 0; i < 6; ++i)
    box[i] = list[i];
  present = true;
  return Status::Ok();
}

Result<ScanInfo> DecodeScan(std::span<const std::uint8_t> blob, const std::string& what) {
  ScanInfo scan;
  ASBUILT_RETURN_IF_ERROR(
      ReadMessage<schema::ScanInfo>(blob, what, [&](schema::ScanInfo::Reader r) {
        scan.id = r.getId();
        scan.name = r.getName().cStr();
        scan.source = r.getSource().cStr();
        scan.columns = r.getColumns();
        scan.rows = r.getRows();
        scan.tile_size = r.getTileSize();
        scan.azimuth_wraps = r.getAzimuthWraps();
        scan.structured = r.getStructured();
        scan.has_colour = r.getHasColour();
        const auto pose = r.getPose();
        if (pose.size() != 16)
          return Status::Corruption(what + ": pose has " + std::to_string(pose.size()) + " values");
        for (unsigned i = 0; i < 16; ++i)
          scan.pose[i] = pose[i];
        scan.azimuth_start = r.getAzimuthStart();
        scan.azimuth_step = r.getAzimuthStep();
        scan.zenith_start = r.getZenithStart();
        scan.zenith_step = r.getZenithStep();
        const auto stats = r.getStats();
        scan.stats.points = stats.getPoints();
        scan.stats.no_return = stats.getNoReturn();
        scan.stats.dropped_collisions = stats.getDroppedCollisions();
        scan.stats.stacked = stats.getStacked();
        scan.stats.records = stats.getRecords();
        for (const auto invalid : stats.getInvalid())
          scan.stats.invalid.push_back({invalid.getReason().cStr(), invalid.getCount()});
        bool world = false;
        ASBUILT_RETURN_IF_ERROR(
            ReadBox(stats.getBboxScanner(), scan.stats.bbox_scanner, scan.stats.has_bbox));
        ASBUILT_RETURN_IF_ERROR(ReadBox(stats.getBboxWorld(), scan.stats.bbox_world, world));
        scan.stats.intensity_min = stats.getIntensityMin();
        scan.stats.intensity_max = stats.getIntensityMax();
        scan.source_name = r.getSourceName().cStr();
        for (const auto image : r.getImages()) {
          SourceImage& i = scan.images.emplace_back();
          i.name = image.getName().cStr();
          i.representation = image.getRepresentation().cStr();
          i.encoding = image.getEncoding().cStr();
          i.width = image.getWidth();
          i.height = image.getHeight();
          i.bytes = image.getBytes();
          i.guid = image.getGuid().cStr();
          i.associated_scan_guid = image.getAssociatedScanGuid().cStr();
          for (const double v : image.getPose())
            i.pose.push_back(v);
          for (const auto p : image.getParameters())
            i.parameters.emplace_back(p.getName().cStr(), p.getValue());
          i.stored = image.getStored();
        }
        for (const auto a : r.getAttributes()) {
          if (static_cast<std::uint16_t>(a.getType()) >
              static_cast<std::uint16_t>(ChannelType::kUint64))
            return Status::Corruption(what + ": attribute '" + std::string(a.getName().cStr()) +
                                      "' has an unknown type");
          scan.attributes.push_back({a.getName().cStr(), static_cast<ChannelType>(a.getType()),
                                     a.getComponents(), a.getSource().cStr()});
        }
        if (r.hasCamera() && r.getCamera().getFx() > 0) {
          const auto camera = r.getCamera();
          scan.camera = PinholeCamera{camera.getFx(), camera.getFy(),  camera.getCx(),
                                      camera.getCy(), camera.getRms(), camera.getSkew()};
        }
        return Status::Ok();
      }));
  return scan;
}

}  // namespace

std::string_view LayerKindName(LayerKind kind) {
  switch (kind) {
    case LayerKind::kPoints:
      return "points";
    case LayerKind::kMesh:
      return "mesh";
    case LayerKind::kValues:
      return "values";
  }
  return "unknown";
}

Result<std::uint32_t> ReadNextScanId(const ReadSnapshot& snapshot) {
  std::uint32_t next = 0;
  ASBUILT_ASSIGN_OR_RETURN(const auto stored, snapshot.Get(Db::kMeta, kNextScanIdKey));
  if (stored && stored->size() == 4)
    next = (std::uint32_t{(*stored)[0]} << 24) | (std::uint32_t{(*stored)[1]} << 16) |
           (std::uint32_t{(*stored)[2]} << 8) | (*stored)[3];
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<ScanInfo> scans, ReadScans(snapshot));
  for (const ScanInfo& scan : scans)
    next = std::max(next, scan.id + 1);
  return next;
}

void PutNextScanId(WriteBatch& batch, std::uint32_t next) {
  std::vector<std::uint8_t> value(4);
  for (int i = 0; i < 4; ++i)
    value[i] = static_cast<std::uint8_t>(next >> (8 * (3 - i)));
  batch.Put(Db::kMeta, kNextScanIdKey, std::move(value));
}

std::string ScanMetaKey(std::uint32_t id) {
  return BigEndianKey(kScanPrefix, id, 4);
}

void PutSettings(WriteBatch& batch, const ArchiveSettings& settings) {
  std::vector<std::uint8_t> version(4);
  for (int i = 0; i < 4; ++i)
    version[i] = static_cast<std::uint8_t>(settings.format_version >> (8 * (3 - i)));
  batch.Put(Db::kMeta, kFormatVersionKey, std::move(version));
  ::capnp::MallocMessageBuilder message;
  auto root = message.initRoot<schema::ArchiveSettings>();
  root.setFormatVersion(settings.format_version);
  root.setQuantum(settings.quantum);
  root.setCreatedBy(settings.created_by);
  batch.Put(Db::kMeta, kSettingsKey, capnp_support::EncodeMessage(message, kMetaZstdLevel));
}

void PutScan(WriteBatch& batch, const ScanInfo& scan) {
  ::capnp::MallocMessageBuilder message;
  auto r = message.initRoot<schema::ScanInfo>();
  r.setId(scan.id);
  r.setName(scan.name);
  r.setSource(scan.source);
  r.setColumns(scan.columns);
  r.setRows(scan.rows);
  r.setTileSize(scan.tile_size);
  r.setAzimuthWraps(scan.azimuth_wraps);
  r.setStructured(scan.structured);
  r.setHasColour(scan.has_colour);
  auto pose = r.initPose(16);
  for (unsigned i = 0; i < 16; ++i)
    pose.set(i, scan.pose[i]);
  r.setAzimuthStart(scan.azimuth_start);
  r.setAzimuthStep(scan.azimuth_step);
  r.setZenithStart(scan.zenith_start);
  r.setZenithStep(scan.zenith_step);
  auto stats = r.initStats();
  stats.setPoints(scan.stats.points);
  stats.setNoReturn(scan.stats.no_return);
  stats.setDroppedCollisions(scan.stats.dropped_collisions);
  stats.setStacked(scan.stats.stacked);
  stats.setRecords(scan.stats.records);
  if (!scan.stats.invalid.empty()) {
    auto invalid = stats.initInvalid(static_cast<unsigned>(scan.stats.invalid.size()));
    for (unsigned i = 0; i < invalid.size(); ++i) {
      invalid[i].setReason(scan.stats.invalid[i].reason);
      invalid[i].setCount(scan.stats.invalid[i].count);
    }
  }
  if (scan.stats.has_bbox) {
    FillBox(stats.initBboxScanner(6), scan.stats.bbox_scanner);
    FillBox(stats.initBboxWorld(6), scan.stats.bbox_world);
  }
  stats.setIntensityMin(scan.stats.intensity_min);
  stats.setIntensityMax(scan.stats.intensity_max);
  if (!scan.source_name.empty()) r.setSourceName(scan.source_name);
  if (!scan.images.empty()) {
    auto images = r.initImages(static_cast<unsigned>(scan.images.size()));
    for (unsigned i = 0; i < images.size(); ++i) {
      const SourceImage& image = scan.images[i];
      images[i].setName(image.name);
      images[i].setRepresentation(image.representation);
      images[i].setEncoding(image.encoding);
      images[i].setWidth(image.width);
      images[i].setHeight(image.height);
      images[i].setBytes(image.bytes);
      if (!image.guid.empty()) images[i].setGuid(image.guid);
      if (!image.associated_scan_guid.empty())
        images[i].setAssociatedScanGuid(image.associated_scan_guid);
      if (!image.pose.empty()) {
        auto image_pose = images[i].initPose(static_cast<unsigned>(image.pose.size()));
        for (unsigned k = 0; k < image_pose.size(); ++k)
          image_pose.set(k, image.pose[k]);
      }
      if (!image.parameters.empty()) {
        auto parameters = images[i].initParameters(static_cast<unsigned>(image.parameters.size()));
        for (unsigned k = 0; k < parameters.size(); ++k) {
          parameters[k].setName(image.parameters[k].first);
          parameters[k].setValue(image.parameters[k].second);
        }
      }
      images[i].setStored(image.stored);
    }
  }
  if (scan.camera) {
    auto camera = r.initCamera();
    camera.setFx(scan.camera->fx);
    camera.setFy(scan.camera->fy);
    camera.setCx(scan.camera->cx);
    camera.setCy(scan.camera->cy);
    camera.setRms(scan.camera->rms);
    camera.setSkew(scan.camera->skew);
  }
  if (!scan.attributes.empty()) {
    auto attributes = r.initAttributes(static_cast<unsigned>(scan.attributes.size()));
    for (unsigned i = 0; i < attributes.size(); ++i) {
      const ScanAttribute& a = scan.attributes[i];
      attributes[i].setName(a.name);
      attributes[i].setType(static_cast<schema::ChannelType>(a.type));
      attributes[i].setComponents(a.components);
      attributes[i].setSource(a.source);
    }
  }
  batch.Put(Db::kMeta, ScanMetaKey(scan.id), capnp_support::EncodeMessage(message, kMetaZstdLevel));
}

void DeleteScanRecord(WriteBatch& batch, std::uint32_t id) {
  batch.Delete(Db::kMeta, ScanMetaKey(id));
}

void PutLayer(WriteBatch& batch, const LayerInfo& layer) {
  ::capnp::MallocMessageBuilder message;
  auto r = message.initRoot<schema::LayerInfo>();
  r.setId(layer.id);
  r.setName(layer.name);
  r.setKind(static_cast<schema::LayerKind>(layer.kind));
  batch.Put(Db::kMeta, BigEndianKey(kLayerPrefix, layer.id, 2),
            capnp_support::EncodeMessage(message, kMetaZstdLevel));
}

Result<ArchiveSettings> ReadSettings(const ReadSnapshot& snapshot) {
  ASBUILT_ASSIGN_OR_RETURN(auto version_bytes, snapshot.Get(Db::kMeta, kFormatVersionKey));
  if (!version_bytes) return Status::Corruption("archive has no format version in meta");
  if (version_bytes->size() != 4)
    return Status::Corruption("archive format version is not 4 bytes");
  std::uint32_t version = 0;
  for (std::uint8_t b : *version_bytes)
    version = (version << 8) | b;
  if (version > kFormatVersion)
    return Status::Unsupported("archive format version " + std::to_string(version) +
                               " is newer than this asbuilt supports (" +
                               std::to_string(kFormatVersion) + "); upgrade asbuilt to open it");
  ASBUILT_ASSIGN_OR_RETURN(auto blob, snapshot.Get(Db::kMeta, kSettingsKey));
  if (!blob) return Status::Corruption("archive has no settings in meta");
  ArchiveSettings settings;
  ASBUILT_RETURN_IF_ERROR(ReadMessage<schema::ArchiveSettings>(*blob, "meta settings", [&](auto r) {
    settings.format_version = r.getFormatVersion();
    settings.quantum = r.getQuantum();
    settings.created_by = r.getCreatedBy().cStr();
    if (!(settings.quantum > 0))
      return Status::Corruption("meta settings: quantum is not positive");
    return Status::Ok();
  }));
  settings.format_version = version;
  return settings;
}

Result<std::vector<ScanInfo>> ReadScans(const ReadSnapshot& snapshot) {
  std::vector<ScanInfo> scans;
  ASBUILT_RETURN_IF_ERROR(
      snapshot.ForEach(Db::kMeta, Bytes(kScanPrefix), [&](auto key, auto value) {
        std::uint32_t id = 0;
        for (std::size_t i = kScanPrefix.size(); i < key.size(); ++i)
          id = (id << 8) | key[i];
        ASBUILT_ASSIGN_OR_RETURN(ScanInfo scan,
                                 DecodeScan(value, "meta scan " + std::to_string(id)));
        if (scan.id != id || key.size() != kScanPrefix.size() + 4)
          return Status::Corruption("meta scan " + std::to_string(id) + " holds scan " +
                                    std::to_string(scan.id));
        scans.push_back(std::move(scan));
        return Status::Ok();
      }));
  return scans;
}

Result<std::vector<ScanInfo>> ReadScans(const TileStore& store) {
  ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store.Snapshot());
  return ReadScans(snapshot);
}

Result<std::optional<ScanInfo>> ReadScan(const ReadSnapshot& snapshot, std::uint32_t id) {
  ASBUILT_ASSIGN_OR_RETURN(auto blob, snapshot.Get(Db::kMeta, ScanMetaKey(id)));
  if (!blob) return std::optional<ScanInfo>();
  ASBUILT_ASSIGN_OR_RETURN(ScanInfo scan, DecodeScan(*blob, "meta scan " + std::to_string(id)));
  return std::optional<ScanInfo>(std::move(scan));
}

Result<std::vector<LayerInfo>> ReadLayers(const ReadSnapshot& snapshot) {
  std::vector<LayerInfo> layers;
  ASBUILT_RETURN_IF_ERROR(snapshot.ForEach(Db::kMeta, Bytes(kLayerPrefix), [&](auto, auto value) {
    LayerInfo layer;
    ASBUILT_RETURN_IF_ERROR(ReadMessage<schema::LayerInfo>(value, "meta layer", [&](auto r) {
      layer.id = r.getId();
      layer.name = r.getName().cStr();
      layer.kind = static_cast<LayerKind>(r.getKind());
      return Status::Ok();
    }));
    layers.push_back(std::move(layer));
    return Status::Ok();
  }));
  return layers;
}

Result<std::unique_ptr<TileStore>> OpenArchive(const std::string& directory,
                                               const StoreOptions& options,
                                               const ArchiveSettings& settings_for_new) {
  ASBUILT_ASSIGN_OR_RETURN(std::unique_ptr<TileStore> store, TileStore::Open(directory, options));
  std::optional<ArchiveSettings> existing;
  {
    ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store->Snapshot());
    ASBUILT_ASSIGN_OR_RETURN(auto version, snapshot.Get(Db::kMeta, kFormatVersionKey));
    if (version) {
      Result<ArchiveSettings> read = ReadSettings(snapshot);
      if (!read.ok()) return read.status().WithContext(directory);
      existing = read.value();
    }
  }  // the snapshot ends before any write (the map may have to grow)
  if (existing) {
    if (existing->format_version == kFormatVersion || options.read_only) return store;
    // An older archive opened for writing: what this build writes may use the newer format.
    existing->format_version = kFormatVersion;
    WriteBatch batch;
    PutSettings(batch, *existing);
    ASBUILT_RETURN_IF_ERROR(store->Apply(batch).status().WithContext(directory));
    return store;
  }
  if (options.read_only || !options.create)
    return Status::Corruption(directory + ": not an asbuilt archive (no format version)");
  WriteBatch batch;
  ArchiveSettings settings = settings_for_new;
  settings.format_version = kFormatVersion;
  PutSettings(batch, settings);
  PutLayer(batch, {kPointsLayer, "points", LayerKind::kPoints});
  ASBUILT_RETURN_IF_ERROR(store->Apply(batch).status());
  return store;
}

Result<ScanInfo> FindScan(const std::vector<ScanInfo>& scans, const std::string& id_or_name) {
  std::uint32_t id = 0;
  const auto parsed = std::from_chars(id_or_name.data(), id_or_name.data() + id_or_name.size(), id);
  const bool numeric =
      parsed.ec == std::errc() && parsed.ptr == id_or_name.data() + id_or_name.size();
  for (const ScanInfo& scan : scans)
    if ((numeric && scan.id == id) || scan.name == id_or_name) return scan;
  // Then by the scan's own name inside its file (an E57's), when exactly one scan has it.
  const ScanInfo* by_source = nullptr;
  int matches = 0;
  for (const ScanInfo& scan : scans)
    if (!scan.source_name.empty() && scan.source_name == id_or_name) {
      by_source = &scan;
      ++matches;
    }
  if (matches == 1) return *by_source;
  if (matches > 1)
    return Status::NotFound("scan name '" + id_or_name + "' is the source name of " +
                            std::to_string(matches) + " scans; name one by its id");
  std::string known;
  for (const ScanInfo& scan : scans)
    known += (known.empty() ? "" : ", ") + std::to_string(scan.id) + " " + scan.name;
  return Status::NotFound("no scan '" + id_or_name +
                          "' in the archive (scans: " + (known.empty() ? "none" : known) + ")");
}

}  // namespace asbuilt
