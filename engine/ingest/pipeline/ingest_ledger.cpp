#include "engine/ingest/pipeline/ingest_ledger.hpp"

#include <nlohmann/json.hpp>

#include "storage/blob_codec.hpp"
#include "storage/image_blob.hpp"
#include "storage/overview_blob.hpp"
#include "storage/tile_key.hpp"

namespace asbuilt {
namespace {

nlohmann::json Invalid(const ScanStats& s) {
  nlohmann::json invalid = nlohmann::json::array();
  for (const InvalidCount& i : s.invalid)
    invalid.push_back({i.reason, i.count});
  return invalid;
}

nlohmann::json StatsJson(const ScanStats& s) {
  return {{"points", s.points},         {"no_return", s.no_return},
          {"stacked", s.stacked},       {"records", s.records},
          {"invalid", Invalid(s)},      {"dropped_collisions", s.dropped_collisions},
          {"has_bbox", s.has_bbox},     {"bbox_scanner", s.bbox_scanner},
          {"bbox_world", s.bbox_world}, {"intensity", {s.intensity_min, s.intensity_max}}};
}

void StatsFromJson(const nlohmann::json& j, ScanStats& s) {
  s.points = j.at("points");
  s.no_return = j.at("no_return");
  s.stacked = j.at("stacked");
  s.records = j.at("records");
  for (const auto& invalid : j.at("invalid"))
    s.invalid.push_back({invalid.at(0).get<std::string>(), invalid.at(1).get<std::uint64_t>()});
  s.dropped_collisions = j.at("dropped_collisions");
  s.has_bbox = j.at("has_bbox");
  s.bbox_scanner = j.at("bbox_scanner").get<std::array<double, 6>>();
  s.bbox_world = j.at("bbox_world").get<std::array<double, 6>>();
  s.intensity_min = j.at("intensity").at(0);
  s.intensity_max = j.at("intensity").at(1);
}

nlohmann::json ReplacingJson(const std::vector<ReplacedScan>& replacing) {
  nlohmann::json list = nlohmann::json::array();
  for (const ReplacedScan& scan : replacing)
    list.push_back({{"id", scan.id}, {"name", scan.name}, {"layers", scan.layers}});
  return list;
}

// Absent in records written before --replace kept ids: nothing in progress.
void ReplacingFromJson(const nlohmann::json& j, SourceProgress& p) {
  if (!j.contains("replacing")) return;
  for (const auto& scan : j.at("replacing"))
    p.replacing.push_back(
        {scan.at("id"), scan.at("name"), scan.at("layers").get<std::vector<std::string>>()});
  p.replace_cleared = j.at("replace_cleared");
}

}  // namespace

std::string LedgerKey(const std::string& path) {
  return "source/" + path;
}

std::vector<std::uint8_t> EncodeSourceProgress(const SourceProgress& p) {
  const AngleEstimate& a = p.angles;
  // Doubles go through JSON as shortest round-trip text, so a resumed ingest restores them exactly.
  nlohmann::json j = {{"path", p.path},
                      {"size", p.size},
                      {"mtime_ns", p.mtime_ns},
                      {"done", p.done},
                      {"scans", p.scans},
                      {"offset", p.offset},
                      {"line", p.line},
                      {"next_scan_index", p.next_scan_index},
                      {"in_scan", p.in_scan},
                      {"scan_id", p.scan_id},
                      {"scan_has_colour", p.scan_has_colour},
                      {"header",
                       {{"columns", p.header.columns},
                        {"rows", p.header.rows},
                        {"position", p.header.position},
                        {"axes", p.header.axes},
                        {"pose", p.header.pose},
                        {"line", p.header.line}}},
                      {"next_column", p.next_column},
                      {"stats", StatsJson(p.stats)},
                      {"angles",
                       {a.first_column, a.last_column, a.first_azimuth, a.last_azimuth, a.sweep,
                        a.n, a.sum_row, a.sum_zenith, a.sum_row2, a.sum_row_zenith}}};
  if (!p.replacing.empty()) {
    j["replacing"] = ReplacingJson(p.replacing);
    j["replace_cleared"] = p.replace_cleared;
  }
  const std::string text = j.dump();
  return EncodeBlob({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()}, 1);
}

Result<SourceProgress> DecodeSourceProgress(std::span<const std::uint8_t> blob) {
  std::vector<std::uint8_t> raw;
  ASBUILT_RETURN_IF_ERROR(DecodeBlob(blob, raw, 1u << 20).WithContext("ingest ledger"));
  SourceProgress p;
  try {
    const auto j = nlohmann::json::parse(raw.begin(), raw.end());
    p.path = j.at("path");
    p.size = j.at("size");
    p.mtime_ns = j.at("mtime_ns");
    p.done = j.at("done");
    p.scans = j.at("scans").get<std::vector<std::uint32_t>>();
    p.offset = j.at("offset");
    p.line = j.at("line");
    p.next_scan_index = j.at("next_scan_index");
    p.in_scan = j.at("in_scan");
    p.scan_id = j.at("scan_id");
    p.scan_has_colour = j.at("scan_has_colour");
    const auto& h = j.at("header");
    p.header.columns = h.at("columns");
    p.header.rows = h.at("rows");
    p.header.position = h.at("position").get<std::array<double, 3>>();
    p.header.axes = h.at("axes").get<std::array<double, 9>>();
    p.header.pose = h.at("pose").get<std::array<double, 16>>();
    p.header.line = h.at("line");
    p.next_column = j.at("next_column");
    StatsFromJson(j.at("stats"), p.stats);
    const auto& a = j.at("angles");
    AngleEstimate& e = p.angles;
    double* fields[] = {
        &e.first_column, &e.last_column, &e.first_azimuth, &e.last_azimuth,  &e.sweep, &e.n,
        &e.sum_row,      &e.sum_zenith,  &e.sum_row2,      &e.sum_row_zenith};
    for (std::size_t i = 0; i < 10; ++i)
      *fields[i] = a.at(i);
    ReplacingFromJson(j, p);
  } catch (const nlohmann::json::exception& e) {
    return Status::Corruption(std::string("ingest ledger record does not decode: ") + e.what());
  }
  return p;
}

Result<std::optional<SourceProgress>> ReadSourceProgress(const TileStore& store,
                                                         const std::string& path) {
  ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store.Snapshot());
  ASBUILT_ASSIGN_OR_RETURN(auto blob, snapshot.Get(Db::kLedger, LedgerKey(path)));
  if (!blob) return std::optional<SourceProgress>();
  ASBUILT_ASSIGN_OR_RETURN(SourceProgress progress, DecodeSourceProgress(*blob));
  return std::optional<SourceProgress>(std::move(progress));
}

Status ForgetSource(TileStore& store, const std::string& path) {
  WriteBatch batch;
  const std::string key = LedgerKey(path);
  batch.Delete(Db::kLedger, {reinterpret_cast<const std::uint8_t*>(key.data()), key.size()});
  return store.Apply(batch).status();
}

Result<std::optional<SourceProgress>> DropRecord(TileStore& store, const std::string& path) {
  ASBUILT_ASSIGN_OR_RETURN(auto record, ReadSourceProgress(store, path));
  if (!record) return record;
  if (!record->done && record->in_scan)
    ASBUILT_RETURN_IF_ERROR(DeleteScanData(store, record->scan_id, false));
  ASBUILT_RETURN_IF_ERROR(ForgetSource(store, path));
  return record;
}

Status DeleteScanData(TileStore& store, std::uint32_t scan, bool record) {
  if (record) {
    WriteBatch batch;
    DeleteScanRecord(batch, scan);
    ASBUILT_RETURN_IF_ERROR(store.Apply(batch).status());
  }
  ASBUILT_RETURN_IF_ERROR(DeleteImageChunks(store, scan));
  ASBUILT_RETURN_IF_ERROR(DeleteOverviews(store, scan));
  return store.DeletePrefix(Db::kTiles, ScanKeyPrefix(scan)).status();
}

}  // namespace asbuilt
