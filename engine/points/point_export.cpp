#include "engine/points/point_export.hpp"

#include <cmath>
#include <memory>
#include <vector>

#include "engine/tiles/layer_writer.hpp"
#include "engine/tiles/scan_reader.hpp"
#include "engine/tiles/tile_decode.hpp"
#include "engine/tiles/well_known_layers.hpp"
#include "storage/layer_tile.hpp"
#include "storage/point_tile.hpp"

namespace asbuilt {
namespace {

// The layer an export of a derived layer reads beside the points.
struct LayerSource {
  std::optional<LayerInfo> layer;
  bool smoothed = false, normals = false, labels = false;
  bool drop_flagged = false;            // smoothed: leave out the points it flagged as outliers
  std::optional<LayerInfo> attributes;  // the scan's attributes layer, when it has attributes
};

// The `labels` layer, which `detect` writes whole after its global pass: a record left
// incomplete means an interrupted write whose tiles are not to be trusted.
Result<LayerInfo> LabelsLayer(const ScanReader& reader, const ScanInfo& scan) {
  ASBUILT_ASSIGN_OR_RETURN(
      const LayerInfo layer,
      reader.RequireLayer(layers::kLabels, LayerKind::kValues, "run asbuilt detect first"));
  ASBUILT_ASSIGN_OR_RETURN(const bool complete,
                           LayerComplete(reader.snapshot(), scan, layers::kLabels, "detect"));
  if (!complete)
    return Status::BadInput("scan " + std::to_string(scan.id) +
                                   ": layer 'labels' was not written to the end (an interrupted "
                                   "or older detection); rerun asbuilt detect");
  return layer;
}

Result<LayerSource> ResolveLayer(const ScanReader& reader, const ScanInfo& scan,
                                 const PointExportOptions& options) {
  const std::string& name = options.layer;
  LayerSource source;
  if (!scan.attributes.empty()) {
    ASBUILT_ASSIGN_OR_RETURN(source.attributes,
                             reader.RequireLayer(layers::kAttributes, LayerKind::kValues,
                                                 "ingest the scan's source again with --replace"));
  }
  if (name == layers::kPoints) return source;
  if (name == layers::kLabels) {
    if (options.format == PointFileFormat::kE57)
      return Status::InvalidArgument(options.output +
                                     ": E57 has no field for a label; write labels as ply, pcd, "
                                     "xyz or las");
    source.labels = true;
    ASBUILT_ASSIGN_OR_RETURN(source.layer, LabelsLayer(reader, scan));
    return source;
  }
  source.smoothed = name == layers::kSmoothed;
  source.normals = name == layers::kNormals;
  source.drop_flagged = source.smoothed && !options.keep_flagged;
  if (!source.smoothed && !source.normals)
    return Status::InvalidArgument(
        "layer '" + name + "' cannot be exported as points (points, smoothed, normals, labels)");
  ASBUILT_ASSIGN_OR_RETURN(
      source.layer,
      reader.RequireLayer(name, LayerKind::kValues,
                          source.smoothed ? "run asbuilt smooth" : "run asbuilt normals"));
  return source;
}

// One tile of a band: its points, their cell lookup, and per point the smoothed displacement (3)
// or the normal and confidence (4) of the exported layer, its label, or its smoothing flags.
struct BandTile {
  std::optional<PointTile> points;
  std::vector<std::int32_t> index;
  std::vector<float> extra;
  std::vector<std::uint32_t> labels;
  std::vector<std::uint8_t> flags;
  std::vector<std::uint8_t> attributes;  // packed records (tile_decode.hpp PackAttributes)
};

// The packed attribute records of the tile's `count` points.
Status ReadAttributes(const ScanReader& reader, const LayerSource& source, TileCoord coord,
                      std::uint32_t count, BandTile& out) {
  ASBUILT_ASSIGN_OR_RETURN(const LayerTile layer,
                           reader.ReadValues(*source.attributes, coord, count,
                                             "ingest the scan's source again with --replace"));
  return PackAttributes(layer, reader.scan().attributes, out.attributes);
}

Status ReadBandTile(const ScanReader& reader, const LayerSource& source, TileCoord coord,
                    BandTile& out) {
  const TileGrid& grid = reader.grid();
  out.index.assign(std::size_t{grid.TileWidth(coord)} * grid.TileHeight(coord), -1);
  out.extra.clear();
  out.labels.clear();
  out.flags.clear();
  ASBUILT_ASSIGN_OR_RETURN(out.points, reader.ReadPoints(coord));
  if (!out.points) return Status::Ok();  // a tile with no returns at all is not stored
  const PointTile& tile = *out.points;
  // Each cell names its first point; the points stacked behind it follow it in the tile.
  for (std::size_t i = tile.size(); i-- > 0;)
    out.index[tile.cells[i]] = static_cast<std::int32_t>(i);
  if (source.attributes)
    ASBUILT_RETURN_IF_ERROR(
        ReadAttributes(reader, source, coord, static_cast<std::uint32_t>(tile.size()), out));
  if (!source.layer) return Status::Ok();
  ASBUILT_ASSIGN_OR_RETURN(
      const LayerTile layer,
      reader.ReadValues(*source.layer, coord, static_cast<std::uint32_t>(tile.size()),
                        "rerun its command"));
  if (source.labels) {
    ASBUILT_ASSIGN_OR_RETURN(const std::vector<std::uint32_t>* labels,
                             Uint32Channel(layer, channels::kPrimitive, 1));
    out.labels = *labels;
    return Status::Ok();
  }
  if (source.drop_flagged) {
    ASBUILT_ASSIGN_OR_RETURN(const std::vector<std::uint8_t>* flags,
                             Uint8Channel(layer, channels::kFlags, 1));
    out.flags = *flags;
  }
  ASBUILT_ASSIGN_OR_RETURN(
      const std::vector<float>* values,
      FloatChannel(layer, source.smoothed ? channels::kDisplacement : channels::kNormal, 3));
  const std::vector<float>* confidence = nullptr;
  if (source.normals) {
    ASBUILT_ASSIGN_OR_RETURN(confidence, FloatChannel(layer, channels::kConfidence, 1));
  }
  for (std::size_t i = 0; i < tile.size(); ++i) {
    out.extra.insert(out.extra.end(), values->begin() + 3 * i, values->begin() + 3 * i + 3);
    if (confidence) out.extra.push_back((*confidence)[i]);
  }
  return Status::Ok();
}

// What the writer is told of the scan: its fields, and for LAS and E57 its quantum and box (E57:
// in the scanner frame, with the pose and the lattice of a structured scan).
Result<PointFields> FieldsFor(const ScanInfo& scan, const ArchiveSettings& settings,
                              const LayerSource& source, const PointExportOptions& options) {
  const bool e57 = options.format == PointFileFormat::kE57;
  if (e57 && options.frame == CoordinateFrame::kWorld)
    return Status::InvalidArgument(
        options.output +
        ": E57 holds scanner-frame points with the scan's pose; leave out --frame world");
  PointFields fields;
  fields.colour = scan.has_colour;
  fields.normals = source.normals;
  // Text coordinates carry one decimal more than the archive's quantum needs.
  fields.decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(settings.quantum)))) + 1;
  fields.quantum = settings.quantum;
  if (scan.stats.has_bbox)
    fields.bounds =
        options.frame == CoordinateFrame::kWorld ? scan.stats.bbox_world : scan.stats.bbox_scanner;
  fields.name = scan.source_name.empty() ? scan.name : scan.source_name;
  fields.pose = scan.pose;
  fields.attributes = scan.attributes;
  fields.label = source.labels;
  for (const ScanAttribute& a : scan.attributes)
    if (a.name == fields.label_name) fields.label_name = "primitive";
  fields.pcd_double = options.pcd_double;
  if (scan.structured) {
    fields.rows = scan.rows;
    fields.columns = scan.columns;
  }
  return fields;
}

// The points of the scan that smoothing flagged as outliers: the header's count comes first, so
// a pass over the smoothed layer's flags (its tiles only, far smaller than the points) counts
// them before any point is written.
Result<std::uint64_t> CountFlagged(const ScanReader& reader, const LayerInfo& layer) {
  const TileGrid& grid = reader.grid();
  std::uint64_t flagged = 0;
  for (std::uint16_t row = 0; row < grid.tile_rows(); ++row)
    for (std::uint16_t col = 0; col < grid.tile_cols(); ++col) {
      ASBUILT_ASSIGN_OR_RETURN(const auto blob, reader.Blob(layer.id, {row, col}));
      if (!blob) continue;  // a tile without points; a missing one the export pass names
      ASBUILT_ASSIGN_OR_RETURN(const LayerTile tile,
                               DecodeValuesAt(*blob, {reader.scan().id, layer.id, row, col}, grid));
      ASBUILT_ASSIGN_OR_RETURN(const std::vector<std::uint8_t>* flags,
                               Uint8Channel(tile, channels::kFlags, 1));
      for (const std::uint8_t f : *flags)
        flagged += (f & kFlagOutlier) != 0;
    }
  return flagged;
}

}  // namespace

Result<CoordinateFrame> ParseCoordinateFrame(std::string_view name) {
  if (name == "scanner") return CoordinateFrame::kScanner;
  if (name == "world") return CoordinateFrame::kWorld;
  return Status::InvalidArgument("frame '" + std::string(name) + "' is not scanner or world");
}

Result<std::uint64_t> ExportPoints(const TileStore& store, const ScanInfo& scan,
                                   const PointExportOptions& options, ProgressReporter* progress,
                                   PointExportReport* report) {
  ASBUILT_ASSIGN_OR_RETURN(const std::unique_ptr<ScanReader> reader,
                           ScanReader::Open(store, scan, {.recent = 0}));
  const TileGrid& grid = reader->grid();
  ASBUILT_ASSIGN_OR_RETURN(const ArchiveSettings settings, ReadSettings(reader->snapshot()));
  ASBUILT_ASSIGN_OR_RETURN(const LayerSource source, ResolveLayer(*reader, scan, options));
  std::uint64_t flagged = 0;
  if (source.drop_flagged) {
    ASBUILT_ASSIGN_OR_RETURN(flagged, CountFlagged(*reader, *source.layer));
  }
  if (flagged > scan.stats.points)
    return Status::Corruption("scan " + std::to_string(scan.id) + " records " +
                              std::to_string(scan.stats.points) +
                              " points but its smoothed layer "
                              "flags " +
                              std::to_string(flagged));
  ASBUILT_ASSIGN_OR_RETURN(const std::unique_ptr<OutputFile> out, OutputFile::Open(options.output));
  ASBUILT_ASSIGN_OR_RETURN(const PointFields fields, FieldsFor(scan, settings, source, options));
  PointFileWriter writer(*out, options.format, fields);
  ASBUILT_RETURN_IF_ERROR(writer.Header(scan.stats.points - flagged));

  const auto& m = scan.pose;
  std::uint64_t written = 0, left_out = 0;
  std::vector<BandTile> band(grid.tile_rows());
  const std::uint8_t no_colour[3] = {0, 0, 0};
  std::size_t record = 0;
  for (const ScanAttribute& a : scan.attributes)
    record += ChannelTypeBytes(a.type) * a.components;
  for (std::uint16_t tile_col = 0; tile_col < grid.tile_cols(); ++tile_col) {
    for (std::uint16_t tile_row = 0; tile_row < grid.tile_rows(); ++tile_row) {
      ASBUILT_RETURN_IF_ERROR(ReadBandTile(*reader, source, {tile_row, tile_col}, band[tile_row]));
    }
    const std::uint32_t width = grid.TileWidth({0, tile_col});
    for (std::uint32_t c = 0; c < width; ++c) {
      for (std::uint32_t row = 0; row < scan.rows; ++row) {
        const std::uint16_t tile_row = static_cast<std::uint16_t>(row / scan.tile_size);
        const std::uint32_t cell = (row - std::uint32_t{tile_row} * scan.tile_size) * width + c;
        const BandTile& entry = band[tile_row];
        const std::int32_t i = entry.index[cell];
        if (i < 0) continue;
        const PointTile& tile = *entry.points;
        for (std::size_t at = static_cast<std::size_t>(i);
             at < tile.size() && tile.cells[at] == cell; ++at) {
          if (!entry.flags.empty() && (entry.flags[at] & kFlagOutlier)) {
            ++left_out;
            continue;
          }
          auto s = tile.Position(at);
          float normal[4] = {0, 0, 0, 0};
          if (source.smoothed)
            for (int k = 0; k < 3; ++k)
              s[k] += entry.extra[3 * at + k];
          if (source.normals)
            for (int k = 0; k < 4; ++k)
              normal[k] = entry.extra[4 * at + k];
          double p[3] = {s[0], s[1], s[2]};
          if (options.frame == CoordinateFrame::kWorld) {
            for (int r = 0; r < 3; ++r)
              p[r] = m[4 * r] * s[0] + m[4 * r + 1] * s[1] + m[4 * r + 2] * s[2] + m[4 * r + 3];
            const float n[3] = {normal[0], normal[1], normal[2]};  // directions: rotation only
            for (int r = 0; r < 3; ++r)
              normal[r] =
                  static_cast<float>(m[4 * r] * n[0] + m[4 * r + 1] * n[1] + m[4 * r + 2] * n[2]);
          }
          const float intensity = static_cast<float>(tile.intensity[at]) / 65535.0f;
          ASBUILT_RETURN_IF_ERROR(
              writer.Point(p, intensity, tile.rgb.empty() ? no_colour : &tile.rgb[3 * at], normal,
                           row, std::uint32_t{tile_col} * scan.tile_size + c,
                           record ? &entry.attributes[record * at] : nullptr,
                           source.labels ? entry.labels[at] : 0));
          ++written;
        }
      }
    }
    if (progress) progress->Advance(grid.tile_rows(), 0);
  }
  if (written + left_out != scan.stats.points || left_out != flagged)
    return Status::Corruption("scan " + std::to_string(scan.id) + " records " +
                              std::to_string(scan.stats.points) + " points but its tiles hold " +
                              std::to_string(written + left_out) +
                              (left_out != flagged ? " (flags changed between passes)" : ""));
  ASBUILT_RETURN_IF_ERROR(writer.Finish());
  ASBUILT_RETURN_IF_ERROR(out->Commit());
  if (report) *report = {written, left_out, writer.float32_error()};
  return written;
}

}  // namespace asbuilt
