#include "tools/cli/summary_print.hpp"

#include <cstdio>
#include <string>

#include "storage/byte_size.hpp"

namespace asbuilt::cli {

namespace {

nlohmann::json InvalidJson(const ScanStats& stats) {
  nlohmann::json invalid = nlohmann::json::object();
  for (const InvalidCount& i : stats.invalid)
    invalid[i.reason] = i.count;
  return invalid;
}

nlohmann::json BoxJson(const ScanStats& stats, bool world) {
  if (!stats.has_bbox) return nlohmann::json::array();
  const auto& box = world ? stats.bbox_world : stats.bbox_scanner;
  return nlohmann::json(std::vector<double>(box.begin(), box.end()));
}

}  // namespace

nlohmann::json SummaryJson(const ArchiveSummary& summary) {
  nlohmann::json out;
  out["format_version"] = summary.settings.format_version;
  out["quantum"] = summary.settings.quantum;
  out["points"] = summary.points;
  out["bytes"] = summary.disk_bytes;
  out["tile_bytes"] = summary.tile_bytes;
  out["bytes_per_point"] = summary.bytes_per_point();
  out["compression_ratio"] = summary.compression_ratio();
  out["model"] = {{"version", summary.model_version}, {"features", summary.model_features}};
  out["scans"] = nlohmann::json::array();
  for (const ScanInfo& scan : summary.scans) {
    out["scans"].push_back(
        {{"id", scan.id},
         {"name", scan.name},
         {"source", scan.source},
         {"columns", scan.columns},
         {"rows", scan.rows},
         {"tile_size", scan.tile_size},
         {"structured", scan.structured},
         {"points", scan.stats.points},
         {"no_return", scan.stats.no_return},
         {"stacked", scan.stats.stacked},
         {"records", scan.stats.records},
         {"invalid", InvalidJson(scan.stats)},
         {"dropped_collisions", scan.stats.dropped_collisions},
         {"bbox_scanner", BoxJson(scan.stats, false)},
         {"bbox_world", BoxJson(scan.stats, true)},
         {"intensity_range", {scan.stats.intensity_min, scan.stats.intensity_max}},
         {"pose", std::vector<double>(scan.pose.begin(), scan.pose.end())}});
    if (!scan.source_name.empty()) out["scans"].back()["source_name"] = scan.source_name;
    if (!scan.attributes.empty()) {
      auto& attributes = out["scans"].back()["attributes"] = nlohmann::json::array();
      for (const ScanAttribute& a : scan.attributes)
        attributes.push_back({{"name", a.name},
                              {"type", std::string(ChannelTypeName(a.type))},
                              {"components", a.components},
                              {"source", a.source}});
    }
    if (!scan.images.empty()) {
      auto& images = out["scans"].back()["images"] = nlohmann::json::array();
      for (const SourceImage& image : scan.images)
        images.push_back({{"name", image.name},
                          {"representation", image.representation},
                          {"encoding", image.encoding},
                          {"width", image.width},
                          {"height", image.height},
                          {"bytes", image.bytes},
                          {"stored", image.stored}});
    }
  }
  out["layers"] = nlohmann::json::array();
  for (const LayerUsage& usage : summary.usage)
    out["layers"].push_back({{"scan", usage.scan},
                             {"name", usage.name},
                             {"id", usage.layer},
                             {"tiles", usage.tiles},
                             {"bytes", usage.bytes},
                             {"raw_bytes", usage.raw_bytes}});
  return out;
}

namespace {

void PrintBox(const char* label, const std::array<double, 6>& box) {
  std::printf("    bbox %-8s [%.4f, %.4f, %.4f] .. [%.4f, %.4f, %.4f]\n", label, box[0], box[1],
              box[2], box[3], box[4], box[5]);
}

}  // namespace

// "N records read, N stored, K invalid (reason)": the counts that reconcile. An archive written
// before records were counted has none to show; one made by an ingest that dropped points says
// how many.
void PrintRecords(const ScanStats& stats, std::FILE* out) {
  std::uint64_t invalid = 0;
  std::string reasons;
  for (const InvalidCount& i : stats.invalid) {
    invalid += i.count;
    reasons += (reasons.empty() ? "" : ", ") + std::to_string(i.count) + " " + i.reason;
  }
  if (stats.records)
    std::fprintf(out, "    %llu records read, %llu stored, %llu invalid%s\n",
                 static_cast<unsigned long long>(stats.records),
                 static_cast<unsigned long long>(stats.points),
                 static_cast<unsigned long long>(invalid),
                 reasons.empty() ? "" : (" (" + reasons + ")").c_str());
  if (stats.dropped_collisions)
    std::fprintf(
        out,
        "    %llu points were dropped by the ingest of an older asbuilt (format 1); ingest "
        "the source again with --replace to keep them\n",
        static_cast<unsigned long long>(stats.dropped_collisions));
}

// "attributes (layer `attributes`): classification uint8, wave_xyz float32 x3, ...".
void PrintAttributes(const std::vector<ScanAttribute>& attributes, std::FILE* out) {
  if (attributes.empty()) return;
  std::string line;
  for (const ScanAttribute& a : attributes) {
    line += (line.empty() ? "" : ", ") + a.name + " " + std::string(ChannelTypeName(a.type));
    if (a.components > 1) line += " x" + std::to_string(a.components);
  }
  std::fprintf(out, "    %zu attributes (layer attributes): %s\n", attributes.size(), line.c_str());
}

void PrintSummary(const std::string& archive, const ArchiveSummary& summary) {
  std::printf("archive %s: format %u, quantum %.4g mm, %zu scan(s)\n", archive.c_str(),
              summary.settings.format_version, summary.settings.quantum * 1000,
              summary.scans.size());
  for (const ScanInfo& scan : summary.scans) {
    std::printf("  scan %u %s: %u x %u cells (%s), tile %u, %llu points, %llu no-return", scan.id,
                scan.name.c_str(), scan.columns, scan.rows, scan.structured ? "lattice" : "binned",
                scan.tile_size, static_cast<unsigned long long>(scan.stats.points),
                static_cast<unsigned long long>(scan.stats.no_return));
    if (scan.stats.stacked)
      std::printf(" (%llu stacked behind a nearer point of their cell)",
                  static_cast<unsigned long long>(scan.stats.stacked));
    std::printf("\n");
    PrintRecords(scan.stats);
    PrintAttributes(scan.attributes);
    if (!scan.source_name.empty())
      std::printf("    source scan '%s' of %s\n", scan.source_name.c_str(), scan.source.c_str());
    for (const SourceImage& image : scan.images)
      std::printf("    image '%s': %s %llu x %llu %s, %s, %s\n", image.name.c_str(),
                  image.representation.c_str(), static_cast<unsigned long long>(image.width),
                  static_cast<unsigned long long>(image.height), image.encoding.c_str(),
                  FormatByteSize(image.bytes).c_str(),
                  image.stored ? "kept (asbuilt export-image)" : "in the source file only");
    if (scan.stats.has_bbox) {
      PrintBox("scanner", scan.stats.bbox_scanner);
      PrintBox("world", scan.stats.bbox_world);
      std::printf("    intensity %.4f .. %.4f\n", scan.stats.intensity_min,
                  scan.stats.intensity_max);
    }
  }
  for (const LayerUsage& usage : summary.usage)
    std::printf("  layer %-10s scan %u: %llu tiles, %s\n", usage.name.c_str(), usage.scan,
                static_cast<unsigned long long>(usage.tiles), FormatByteSize(usage.bytes).c_str());
  if (summary.model_features.empty()) {
    std::printf("  model: no features (asbuilt model ARCHIVE auto, or add)\n");
  } else {
    std::uint64_t features = 0;
    std::string types;
    for (const auto& [type, count] : summary.model_features) {
      features += count;
      types += (types.empty() ? "" : ", ") + std::to_string(count) + " " + type;
    }
    std::printf("  model: version %llu, %llu features (%s)\n",
                static_cast<unsigned long long>(summary.model_version),
                static_cast<unsigned long long>(features), types.c_str());
  }
  std::printf("  total: %llu points, %s on disk, %.2f bytes/point, compression %.2fx\n",
              static_cast<unsigned long long>(summary.points),
              FormatByteSize(summary.disk_bytes).c_str(), summary.bytes_per_point(),
              summary.compression_ratio());
}

}  // namespace asbuilt::cli
