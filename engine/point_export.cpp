#include "engine/point_export.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include "index/tile_grid.hpp"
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
  PointWriter(std::FILE* out, PointFileFormat format, bool colour, int decimals)
      : out_(out), format_(format), colour_(colour), decimals_(decimals) {}

  void Header(std::uint64_t count) {
    std::string header;
    if (format_ == PointFileFormat::kPly) {
      header =
          "ply\nformat binary_little_endian 1.0\ncomment written by asbuilt\nelement vertex " +
          std::to_string(count) +
          "\nproperty double x\nproperty double y\nproperty double z\nproperty float intensity\n";
      if (colour_) header += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
      header += "end_header\n";
    } else if (format_ == PointFileFormat::kPcd) {
      header =
          std::string("# .PCD v0.7 - written by asbuilt\nVERSION 0.7\nFIELDS x y z intensity") +
          (colour_ ? " rgb" : "") + "\nSIZE 8 8 8 4" + (colour_ ? " 4" : "") + "\nTYPE F F F F" +
          (colour_ ? " U" : "") + "\nCOUNT 1 1 1 1" + (colour_ ? " 1" : "") + "\nWIDTH " +
          std::to_string(count) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
          std::to_string(count) + "\nDATA binary\n";
    }
    std::fwrite(header.data(), 1, header.size(), out_);
  }

  void Point(const double p[3], float intensity, const std::uint8_t* rgb) {
    if (format_ == PointFileFormat::kXyz) {
      char line[160];
      char* at = line;
      for (int i = 0; i < 3; ++i) {
        at = std::to_chars(at, line + sizeof line, p[i], std::chars_format::fixed, decimals_).ptr;
        *at++ = ' ';
      }
      at = std::to_chars(at, line + sizeof line, intensity, std::chars_format::fixed, 6).ptr;
      *at++ = '\n';
      std::fwrite(line, 1, static_cast<std::size_t>(at - line), out_);
      return;
    }
    std::uint8_t record[36];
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
    std::fwrite(record, 1, size, out_);
  }

 private:
  std::FILE* out_;
  PointFileFormat format_;
  bool colour_;
  int decimals_;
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
  const bool to_stdout = options.output == "-";
  std::unique_ptr<std::FILE, FileCloser> out(to_stdout ? stdout
                                                       : std::fopen(options.output.c_str(), "wb"));
  if (!out) return Status::IoError(options.output + ": cannot create: " + std::strerror(errno));
  std::vector<char> buffer(1u << 20);
  if (!to_stdout) std::setvbuf(out.get(), buffer.data(), _IOFBF, buffer.size());
  const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(settings.quantum)))) + 1;
  PointWriter writer(out.get(), options.format, scan.has_colour, decimals);
  writer.Header(scan.stats.points);

  const auto& m = scan.pose;
  std::uint64_t written = 0;
  std::vector<PointTile> band(grid.tile_rows());
  std::vector<std::vector<std::int32_t>> index(grid.tile_rows());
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
        const auto s = tile.Position(static_cast<std::size_t>(i));
        double p[3] = {s[0], s[1], s[2]};
        if (options.frame == CoordinateFrame::kWorld)
          for (int r = 0; r < 3; ++r)
            p[r] = m[4 * r] * s[0] + m[4 * r + 1] * s[1] + m[4 * r + 2] * s[2] + m[4 * r + 3];
        const float intensity =
            static_cast<float>(tile.intensity[static_cast<std::size_t>(i)]) / 65535.0f;
        writer.Point(p, intensity,
                     tile.rgb.empty() ? no_colour : &tile.rgb[3 * static_cast<std::size_t>(i)]);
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
