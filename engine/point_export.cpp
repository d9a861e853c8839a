#include "engine/point_export.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include "index/tile_grid.hpp"
#include "storage/layer_tile.hpp"
#include "storage/point_tile.hpp"

namespace asbuilt {
namespace {

struct FileCloser {
  void operator()(std::FILE* file) const {
    if (file && file != stdout) std::fclose(file);
  }
};

class PointWriter {
 public:
  PointWriter(std::FILE* out, PointFileFormat format, bool colour, int decimals, bool normals)
      : out_(out), format_(format), colour_(colour), decimals_(decimals), normals_(normals) {}

  void Header(std::uint64_t count) {
    std::string header;
    if (format_ == PointFileFormat::kPly) {
      header =
          "ply\nformat binary_little_endian 1.0\ncomment written by asbuilt\nelement vertex " +
          std::to_string(count) +
          "\nproperty double x\nproperty double y\nproperty double z\nproperty float intensity\n";
      if (colour_) header += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
      if (normals_)
        header +=
            "property float nx\nproperty float ny\nproperty float nz\nproperty float "
            "confidence\n";
      header += "end_header\n";
    } else if (format_ == PointFileFormat::kPcd) {
      header =
          std::string("# .PCD v0.7 - written by asbuilt\nVERSION 0.7\nFIELDS x y z intensity") +
          (colour_ ? " rgb" : "") + (normals_ ? " normal_x normal_y normal_z confidence" : "") +
          "\nSIZE 8 8 8 4" + (colour_ ? " 4" : "") + (normals_ ? " 4 4 4 4" : "") +
          "\nTYPE F F F F" + (colour_ ? " U" : "") + (normals_ ? " F F F F" : "") +
          "\nCOUNT 1 1 1 1" + (colour_ ? " 1" : "") + (normals_ ? " 1 1 1 1" : "") + "\nWIDTH " +
          std::to_string(count) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
          std::to_string(count) + "\nDATA binary\n";
    }
    std::fwrite(header.data(), 1, header.size(), out_);
  }

  // `normal` holds nx ny nz confidence when the writer has normals.
  void Point(const double p[3], float intensity, const std::uint8_t* rgb, const float* normal) {
    if (format_ == PointFileFormat::kXyz) {
      char line[240];
      char* at = line;
      for (int i = 0; i < 3; ++i) {
        at = std::to_chars(at, line + sizeof line, p[i], std::chars_format::fixed, decimals_).ptr;
        *at++ = ' ';
      }
      at = std::to_chars(at, line + sizeof line, intensity, std::chars_format::fixed, 6).ptr;
      for (int i = 0; normals_ && i < 4; ++i) {
        *at++ = ' ';
        at = std::to_chars(at, line + sizeof line, normal[i], std::chars_format::fixed, 6).ptr;
      }
      *at++ = '\n';
      std::fwrite(line, 1, static_cast<std::size_t>(at - line), out_);
      return;
    }
    std::uint8_t record[52];
    std::memcpy(record, p, 24);
    std::memcpy(record + 24, &intensity, 4);
    std::size_t size = 28;
    if (colour_) {
      if (format_ == PointFileFormat::kPly) {
        std::memcpy(record + 28, rgb, 3);
        size = 31;
      } else {
        const std::uint32_t packed =
            (std::uint32_t{rgb[0]} << 16) | (std::uint32_t{rgb[1]} << 8) | rgb[2];
        std::memcpy(record + 28, &packed, 4);
        size = 32;
      }
    }
    if (normals_) {
      std::memcpy(record + size, normal, 16);
      size += 16;
    }
    std::fwrite(record, 1, size, out_);
  }

 private:
  std::FILE* out_;
  PointFileFormat format_;
  bool colour_;
  int decimals_;
  bool normals_;
};

// The layer tiles an export of a derived layer reads beside the points.
struct LayerSource {
  std::uint16_t id = 0;
  bool smoothed = false, normals = false;
  const char* channel = nullptr;
};

}  // namespace

Result<PointFileFormat> ParsePointFileFormat(std::string_view name) {
  std::string lower;
  for (char c : name)
    lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (lower == "ply" || lower.ends_with(".ply")) return PointFileFormat::kPly;
  if (lower == "xyz" || lower.ends_with(".xyz") || lower.ends_with(".txt"))
    return PointFileFormat::kXyz;
  if (lower == "pcd" || lower.ends_with(".pcd")) return PointFileFormat::kPcd;
  return Status::InvalidArgument("point format of '" + std::string(name) +
                                 "' is not ply, xyz or pcd");
}

Result<CoordinateFrame> ParseCoordinateFrame(std::string_view name) {
  if (name == "scanner") return CoordinateFrame::kScanner;
  if (name == "world") return CoordinateFrame::kWorld;
  return Status::InvalidArgument("frame '" + std::string(name) + "' is not scanner or world");
}

Result<std::uint64_t> ExportPoints(const TileStore& store, const ScanInfo& scan,
                                   const PointExportOptions& options, ProgressReporter* progress) {
  ASBUILT_ASSIGN_OR_RETURN(
      const TileGrid grid,
      TileGrid::Create(scan.columns, scan.rows, scan.tile_size, scan.azimuth_wraps));
  ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store.Snapshot());
  ASBUILT_ASSIGN_OR_RETURN(const ArchiveSettings settings, ReadSettings(snapshot));
  LayerSource source;
  if (options.layer != "points") {
    ASBUILT_ASSIGN_OR_RETURN(const std::vector<LayerInfo> layers, ReadLayers(snapshot));
    const LayerInfo* found = nullptr;
    for (const LayerInfo& layer : layers)
      if (layer.name == options.layer) found = &layer;
    source.smoothed = options.layer == "smoothed";
    source.normals = options.layer == "normals";
    if (!source.smoothed && !source.normals)
      return Status::InvalidArgument("layer '" + options.layer +
                                     "' cannot be exported as points (points, smoothed, normals)");
    if (!found)
      return Status::NotFound("layer '" + options.layer + "' does not exist in this archive (run " +
                              (source.smoothed ? "asbuilt smooth" : "asbuilt normals") + ")");
    source.id = found->id;
    source.channel = source.smoothed ? "displacement" : "normal";
  }
  const bool to_stdout = options.output == "-";
  std::unique_ptr<std::FILE, FileCloser> out(to_stdout ? stdout
                                                       : std::fopen(options.output.c_str(), "wb"));
  if (!out) return Status::IoError(options.output + ": cannot create: " + std::strerror(errno));
  std::vector<char> buffer(1u << 20);
  if (!to_stdout) std::setvbuf(out.get(), buffer.data(), _IOFBF, buffer.size());
  const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(settings.quantum)))) + 1;
  PointWriter writer(out.get(), options.format, scan.has_colour, decimals, source.normals);
  writer.Header(scan.stats.points);

  const auto& m = scan.pose;
  std::uint64_t written = 0;
  std::vector<PointTile> band(grid.tile_rows());
  std::vector<std::vector<std::int32_t>> index(grid.tile_rows());
  // Per point of a band tile: smoothed displacement (3) or normal + confidence (4).
  std::vector<std::vector<float>> extra(grid.tile_rows());
  const std::uint8_t no_colour[3] = {0, 0, 0};
  auto fail = [&](Status status) {
    out.reset();
    if (!to_stdout) std::remove(options.output.c_str());
    return status;
  };
  for (std::uint16_t tile_col = 0; tile_col < grid.tile_cols(); ++tile_col) {
    for (std::uint16_t tile_row = 0; tile_row < grid.tile_rows(); ++tile_row) {
      const TileKey key{scan.id, kPointsLayer, tile_row, tile_col};
      auto blob = snapshot.Get(Db::kTiles, EncodeTileKey(key));
      if (!blob.ok()) return fail(blob.status());
      band[tile_row] = PointTile{};
      const std::uint32_t cells =
          grid.TileWidth({tile_row, tile_col}) * grid.TileHeight({tile_row, tile_col});
      index[tile_row].assign(cells, -1);
      if (!*blob) continue;  // a tile with no returns at all is not stored
      auto tile = DecodePointTile(**blob);
      if (!tile.ok()) return fail(tile.status().WithContext(DescribeTileKey(key)));
      for (std::size_t i = 0; i < tile->size(); ++i)
        index[tile_row][tile->cells[i]] = static_cast<std::int32_t>(i);
      if (source.channel) {
        const TileKey layer_key{scan.id, source.id, tile_row, tile_col};
        auto layer_blob = snapshot.Get(Db::kTiles, EncodeTileKey(layer_key));
        if (!layer_blob.ok()) return fail(layer_blob.status());
        if (!*layer_blob)
          return fail(Status::NotFound("layer '" + options.layer + "' has no " +
                                       DescribeTileKey(layer_key) + " (rerun its command)"));
        auto layer = DecodeLayerTile(**layer_blob);
        if (!layer.ok()) return fail(layer.status().WithContext(DescribeTileKey(layer_key)));
        const LayerChannel* channel = layer->Find(source.channel);
        const LayerChannel* confidence = layer->Find("confidence");
        if (layer->count != tile->size() || !channel || channel->components != 3 ||
            channel->type() != ChannelType::kFloat32 ||
            (source.normals && (!confidence || confidence->components != 1 ||
                                confidence->type() != ChannelType::kFloat32)))
          return fail(Status::Corruption(DescribeTileKey(layer_key) + " does not hold the " +
                                         options.layer + " of its " + std::to_string(tile->size()) +
                                         " points"));
        const auto& values = std::get<std::vector<float>>(channel->values);
        auto& values_out = extra[tile_row];
        values_out.clear();
        for (std::size_t i = 0; i < tile->size(); ++i) {
          values_out.insert(values_out.end(), values.begin() + 3 * i, values.begin() + 3 * i + 3);
          if (source.normals)
            values_out.push_back(std::get<std::vector<float>>(confidence->values)[i]);
        }
      }
      band[tile_row] = std::move(tile).value();
    }
    const std::uint32_t width = grid.TileWidth({0, tile_col});
    for (std::uint32_t c = 0; c < width; ++c) {
      for (std::uint32_t row = 0; row < scan.rows; ++row) {
        const std::uint16_t tile_row = static_cast<std::uint16_t>(row / scan.tile_size);
        const std::uint32_t cell = (row - std::uint32_t{tile_row} * scan.tile_size) * width + c;
        const std::int32_t i = index[tile_row][cell];
        if (i < 0) continue;
        const PointTile& tile = band[tile_row];
        auto s = tile.Position(static_cast<std::size_t>(i));
        const std::size_t at = static_cast<std::size_t>(i);
        float normal[4] = {0, 0, 0, 0};
        if (source.smoothed)
          for (int k = 0; k < 3; ++k)
            s[k] += extra[tile_row][3 * at + k];
        if (source.normals)
          for (int k = 0; k < 4; ++k)
            normal[k] = extra[tile_row][4 * at + k];
        double p[3] = {s[0], s[1], s[2]};
        if (options.frame == CoordinateFrame::kWorld) {
          for (int r = 0; r < 3; ++r)
            p[r] = m[4 * r] * s[0] + m[4 * r + 1] * s[1] + m[4 * r + 2] * s[2] + m[4 * r + 3];
          const float n[3] = {normal[0], normal[1], normal[2]};  // directions: rotation only
          for (int r = 0; r < 3; ++r)
            normal[r] =
                static_cast<float>(m[4 * r] * n[0] + m[4 * r + 1] * n[1] + m[4 * r + 2] * n[2]);
        }
        const float intensity =
            static_cast<float>(tile.intensity[static_cast<std::size_t>(i)]) / 65535.0f;
        writer.Point(p, intensity,
                     tile.rgb.empty() ? no_colour : &tile.rgb[3 * static_cast<std::size_t>(i)],
                     normal);
        ++written;
      }
    }
    if (progress) progress->Advance(grid.tile_rows(), 0);
  }
  if (written != scan.stats.points)
    return fail(Status::Corruption("scan " + std::to_string(scan.id) + " records " +
                                   std::to_string(scan.stats.points) +
                                   " points but its tiles hold " + std::to_string(written)));
  if (std::fflush(out.get()) != 0 || std::ferror(out.get()))
    return fail(Status::IoError(options.output + ": write failed: " + std::strerror(errno)));
  return written;
}

}  // namespace asbuilt
