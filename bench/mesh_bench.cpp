// asbuilt_bench_mesh ARCHIVE [--threads N]: the grid mesh (issue 7) on a copy of ARCHIVE (the
// original is not touched), scan 0. Prints JSON lines:
//   - mesh_pass: the `mesh` visitor through the scheduler (read, decode, triangulate, encode,
//     commit) on N threads: triangles/s and points/s;
//   - pcl_organized_fast_mesh: PCL's OrganizedFastMesh (TRIANGLE_ADAPTIVE_CUT, one thread, in
//     memory, the cloud already built) on the same organized cloud, triangles/s, and the ratio
//     asbuilt / PCL (when PCL was found at build time);
//   - bytes: mesh layer bytes per vertex (connectivity), points layer bytes per point, and both
//     together per vertex (target <= 8);
//   - export: whole-scan binary PLY export MB/s against writing the same number of bytes with
//     fwrite to the same directory (ratio).
// All figures come from the same run on the same machine.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "algorithms/grid_mesh.hpp"
#include "bench/fresh_run.hpp"
#include "engine/mesh/mesh_export.hpp"
#include "engine/visit/scheduler.hpp"
#include "storage/archive_meta.hpp"
#include "storage/mesh_tile.hpp"
#include "storage/point_tile.hpp"

#ifdef ASBUILT_HAVE_PCL
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/surface/organized_fast_mesh.h>
#endif

namespace {

using namespace asbuilt;
namespace fs = std::filesystem;

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

struct LayerBytes {
  std::uint64_t points_bytes = 0, mesh_bytes = 0, triangles = 0, points = 0;
};

Result<LayerBytes> MeasureLayers(const TileStore& store, std::uint32_t scan,
                                 std::uint16_t mesh_layer) {
  LayerBytes bytes;
  ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store.Snapshot());
  ASBUILT_RETURN_IF_ERROR(snapshot.ForEach(Db::kTiles, {}, [&](auto key, auto value) {
    ASBUILT_ASSIGN_OR_RETURN(const TileKey k, DecodeTileKey(key));
    if (k.scan != scan) return Status::Ok();
    if (k.layer == kPointsLayer) {
      bytes.points_bytes += value.size();
      ASBUILT_ASSIGN_OR_RETURN(const PointTile tile, DecodePointTile(value));
      bytes.points += tile.size();
    } else if (k.layer == mesh_layer) {
      bytes.mesh_bytes += value.size();
      ASBUILT_ASSIGN_OR_RETURN(const MeshTile tile, DecodeMeshTile(value));
      bytes.triangles += tile.TriangleCount();
    }
    return Status::Ok();
  }));
  return bytes;
}

#ifdef ASBUILT_HAVE_PCL
// The scan as an organized PCL cloud (NaN where no return), then OrganizedFastMesh; triangles/s.
Result<std::pair<double, std::size_t>> PclOrganizedFastMesh(const TileStore& store,
                                                            const ScanInfo& scan) {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->width = scan.columns;
  cloud->height = scan.rows;
  cloud->is_dense = false;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cloud->points.assign(std::size_t{scan.columns} * scan.rows, pcl::PointXYZ(nan, nan, nan));
  ASBUILT_ASSIGN_OR_RETURN(
      const TileGrid grid,
      TileGrid::Create(scan.columns, scan.rows, scan.tile_size, scan.azimuth_wraps));
  {
    ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store.Snapshot());
    for (std::uint16_t r = 0; r < grid.tile_rows(); ++r)
      for (std::uint16_t c = 0; c < grid.tile_cols(); ++c) {
        ASBUILT_ASSIGN_OR_RETURN(
            const auto blob,
            snapshot.Get(Db::kTiles, EncodeTileKey({scan.id, kPointsLayer, r, c})));
        if (!blob) continue;
        ASBUILT_ASSIGN_OR_RETURN(const PointTile tile, DecodePointTile(*blob));
        for (std::size_t i = 0; i < tile.size(); ++i) {
          const CellCoord cell = grid.CellAt({r, c}, tile.cells[i]);
          const auto p = tile.Position(i);
          (*cloud)(cell.column, cell.row) = pcl::PointXYZ(
              static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2]));
        }
      }
  }
  pcl::OrganizedFastMesh<pcl::PointXYZ> mesher;
  mesher.setInputCloud(cloud);
  mesher.setTriangulationType(pcl::OrganizedFastMesh<pcl::PointXYZ>::TRIANGLE_ADAPTIVE_CUT);
  mesher.setTrianglePixelSize(1);
  mesher.storeShadowedFaces(false);
  std::vector<pcl::Vertices> polygons;
  const auto start = std::chrono::steady_clock::now();
  mesher.reconstruct(polygons);
  const double seconds = Seconds(start);
  return std::make_pair(static_cast<double>(polygons.size()) / seconds, polygons.size());
}
#endif

// Writes `bytes` bytes with fwrite in 1 MiB blocks; MB/s.
double RawWrite(const fs::path& path, std::uint64_t bytes) {
  std::vector<char> block(1u << 20, 'x');
  const auto start = std::chrono::steady_clock::now();
  std::FILE* out = std::fopen(path.c_str(), "wb");
  if (!out) return 0;
  for (std::uint64_t left = bytes; left > 0;) {
    const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(left, block.size()));
    std::fwrite(block.data(), 1, n, out);
    left -= n;
  }
  std::fclose(out);
  const double seconds = Seconds(start);
  fs::remove(path);
  return static_cast<double>(bytes) / 1e6 / seconds;
}

int Run(const fs::path& copy, unsigned threads) {
  auto store = OpenArchive(copy.string(), {});
  if (!store.ok()) {
    std::fprintf(stderr, "%s\n", store.status().ToString().c_str());
    return 2;
  }
  auto scans = ReadScans(**store);
  if (!scans.ok() || scans->empty()) {
    std::fprintf(stderr, "no scans\n");
    return 2;
  }
  const ScanInfo scan = scans->front();
  const GridMeshVisitor visitor{MeshFilterOptions{}};
  const bench::FreshRun fresh(visitor, static_cast<int>(::getpid()));
  SchedulerOptions options;
  options.threads = threads;
  const auto start = std::chrono::steady_clock::now();
  auto pass = RunVisitors(**store, scan, {&fresh}, options);
  const double pass_seconds = Seconds(start);
  if (!pass.ok()) {
    std::fprintf(stderr, "mesh: %s\n", pass.status().ToString().c_str());
    return 3;
  }
  auto bytes = MeasureLayers(**store, scan.id, pass->output_layers.at(0));
  if (!bytes.ok()) {
    std::fprintf(stderr, "bytes: %s\n", bytes.status().ToString().c_str());
    return 3;
  }
  const double triangles_per_s = static_cast<double>(bytes->triangles) / pass_seconds;
  std::printf(
      "{\"bench\":\"mesh_pass\",\"scan\":\"%s\",\"grid\":\"%ux%u\",\"tile\":%u,"
      "\"threads\":%u,\"points\":%llu,\"triangles\":%llu,\"seconds\":%.3f,"
      "\"triangles_per_s\":%.0f,\"points_per_s\":%.0f}\n",
      scan.name.c_str(), scan.columns, scan.rows, scan.tile_size, threads,
      static_cast<unsigned long long>(bytes->points),
      static_cast<unsigned long long>(bytes->triangles), pass_seconds, triangles_per_s,
      static_cast<double>(bytes->points) / pass_seconds);
#ifdef ASBUILT_HAVE_PCL
  if (scan.structured) {
    auto pcl = PclOrganizedFastMesh(**store, scan);
    if (pcl.ok())
      std::printf(
          "{\"bench\":\"pcl_organized_fast_mesh\",\"pcl\":\"%s\",\"triangles\":%zu,"
          "\"triangles_per_s\":%.0f,\"asbuilt_over_pcl\":%.2f}\n",
          PCL_VERSION_PRETTY, pcl->second, pcl->first, triangles_per_s / pcl->first);
  }
#else
  std::printf(
      "{\"bench\":\"pcl_organized_fast_mesh\",\"skipped\":\"PCL not found at build time\"}\n");
#endif
  const double points = static_cast<double>(bytes->points);
  std::printf(
      "{\"bench\":\"bytes\",\"mesh_bytes_per_vertex\":%.3f,\"points_bytes_per_point\":%.3f,"
      "\"points_and_mesh_bytes_per_vertex\":%.3f,\"target\":8}\n",
      static_cast<double>(bytes->mesh_bytes) / points,
      static_cast<double>(bytes->points_bytes) / points,
      static_cast<double>(bytes->mesh_bytes + bytes->points_bytes) / points);
  auto view = MeshView::Open(**store, scan, "mesh", 256u << 20);
  if (!view.ok()) {
    std::fprintf(stderr, "view: %s\n", view.status().ToString().c_str());
    return 3;
  }
  const fs::path ply = copy / "export.ply";
  const auto export_start = std::chrono::steady_clock::now();
  auto exported = ExportMesh(**view, {}, CoordinateFrame::kScanner, MeshFileFormat::kPly,
                             ply.string(), nullptr);
  const double export_seconds = Seconds(export_start);
  if (!exported.ok()) {
    std::fprintf(stderr, "export: %s\n", exported.status().ToString().c_str());
    return 3;
  }
  fs::remove(ply);
  const double export_mb_s = static_cast<double>(exported->bytes) / 1e6 / export_seconds;
  const double raw_mb_s = RawWrite(copy / "raw.bin", exported->bytes);
  std::printf(
      "{\"bench\":\"export\",\"format\":\"ply\",\"bytes\":%llu,\"seconds\":%.3f,"
      "\"mb_per_s\":%.1f,\"raw_write_mb_per_s\":%.1f,\"ratio\":%.2f}\n",
      static_cast<unsigned long long>(exported->bytes), export_seconds, export_mb_s, raw_mb_s,
      export_mb_s / raw_mb_s);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: asbuilt_bench_mesh ARCHIVE [--threads N]\n");
    return 1;
  }
  unsigned threads = 2;
  for (int i = 2; i < argc; ++i)
    if (std::strcmp(argv[i], "--threads") == 0 && i + 1 < argc)
      threads = static_cast<unsigned>(std::stoul(argv[++i]));
  const fs::path copy =
      fs::temp_directory_path() / ("asbuilt_bench_mesh_" + std::to_string(::getpid()));
  std::error_code error;
  fs::copy(argv[1], copy, fs::copy_options::recursive, error);
  if (error) {
    std::fprintf(stderr, "cannot copy %s: %s\n", argv[1], error.message().c_str());
    return 1;
  }
  const int code = Run(copy, threads);
  fs::remove_all(copy);
  return code;
}
