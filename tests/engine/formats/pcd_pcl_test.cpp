// Exported PCD files read by PCL's own loader, as a user's PCL program (or Open3D, which reads
// the same layout) opens them: pcl::io::loadPCDFile into PointXYZRGB must give the archive's
// positions to float precision and its colours exactly, PCLPointCloud2 must see float32 x y z
// and the packed float rgb, PointXYZL the labels of a `labels` layer. PCL headers live in this
// file only (tests/engine/CMakeLists.txt builds it as its own binary).
#include <gtest/gtest.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "engine/ingest/ingest.hpp"
#include "engine/points/point_export.hpp"
#include "engine/tiles/layer_writer.hpp"
#include "engine/tiles/scan_reader.hpp"
#include "engine/tiles/well_known_layers.hpp"
#include "tests/support/ptx_fixture.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::TempDir;

// A coloured PTX scan (40 × 30, some cells without a return) with `pose`, ingested at tile 16.
ScanInfo IngestColouredScan(const TempDir& dir, const std::array<double, 16>& pose) {
  testing::PtxScanSpec spec;
  spec.colour = true;
  spec.pose = pose;
  testing::WritePtxFile(dir.Sub("s.ptx"), {spec});
  IngestOptions options;
  options.archive = dir.Sub("a");
  options.files = {dir.Sub("s.ptx")};
  options.tile_size = 16;
  options.progress = ProgressMode::kNone;
  options.memory_bytes = 64u << 20;
  auto report = Ingest(options, nullptr);
  EXPECT_TRUE(report.ok()) << report.status().ToString();
  return report->files.at(0).scans.at(0);
}

PointExportReport Export(const TempDir& dir, const ScanInfo& scan, PointExportOptions options) {
  auto store = std::move(OpenArchive(dir.Sub("a"), {.read_only = true}).value());
  PointExportReport report;
  const auto written = ExportPoints(*store, scan, options, nullptr, &report);
  EXPECT_TRUE(written.ok()) << written.status().ToString();
  return report;
}

// The archive's own positions (double, as stored) and colours: the binary PLY export, which
// writes them unconverted (double x y z, float intensity, uchar r g b).
struct Stored {
  std::vector<std::array<double, 3>> positions;
  std::vector<std::array<std::uint8_t, 3>> colours;
};
Stored ReadPly(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  const std::string file = bytes.str();
  const std::size_t body = file.find("end_header\n") + std::strlen("end_header\n");
  Stored stored;
  for (std::size_t at = body; at + 31 <= file.size(); at += 31) {
    std::array<double, 3> p;
    std::memcpy(p.data(), file.data() + at, 24);
    stored.positions.push_back(p);
    stored.colours.push_back({static_cast<std::uint8_t>(file[at + 28]),
                              static_cast<std::uint8_t>(file[at + 29]),
                              static_cast<std::uint8_t>(file[at + 30])});
  }
  return stored;
}

void ExpectPclReadsTheArchive(CoordinateFrame frame, const std::array<double, 16>& pose) {
  TempDir dir;
  const ScanInfo scan = IngestColouredScan(dir, pose);
  Export(dir, scan, {PointFileFormat::kPly, frame, dir.Sub("s.ply"), "points"});
  const PointExportReport report =
      Export(dir, scan, {PointFileFormat::kPcd, frame, dir.Sub("s.pcd"), "points"});
  const Stored stored = ReadPly(dir.Sub("s.ply"));
  ASSERT_EQ(stored.positions.size(), scan.stats.points);

  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  ASSERT_EQ(pcl::io::loadPCDFile<pcl::PointXYZRGB>(dir.Sub("s.pcd"), cloud), 0);
  ASSERT_EQ(cloud.size(), stored.positions.size());
  double worst = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const pcl::PointXYZRGB& p = cloud[i];
    const float xyz[3] = {p.x, p.y, p.z};
    for (int k = 0; k < 3; ++k) {
      // float precision: the nearest float to the stored double, no other.
      ASSERT_EQ(xyz[k], static_cast<float>(stored.positions[i][k])) << i << " axis " << k;
      worst = std::max(worst, std::abs(stored.positions[i][k] - double{xyz[k]}));
    }
    ASSERT_EQ(p.r, stored.colours[i][0]) << i;
    ASSERT_EQ(p.g, stored.colours[i][1]) << i;
    ASSERT_EQ(p.b, stored.colours[i][2]) << i;
  }
  EXPECT_EQ(report.float32_error, worst) << "the export measures what float32 cost";
  // The viewpoint PCL reads as sensor_origin_: the identity (the scanner, in the scanner frame).
  EXPECT_EQ(cloud.sensor_origin_, Eigen::Vector4f(0, 0, 0, 0));
  EXPECT_TRUE(cloud.sensor_orientation_.isApprox(Eigen::Quaternionf::Identity()));
}

TEST(PcdPcl, PointXyzRgbReadsTheArchivePositionsToFloatPrecisionAndColoursExactly) {
  ExpectPclReadsTheArchive(CoordinateFrame::kScanner,
                           {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1});
}

TEST(PcdPcl, WorldFrameCloudsReadTheSameWay) {
  // Rotated 90° about z and moved 120 m: float32 keeps 0.1 mm steps at this extent.
  ExpectPclReadsTheArchive(CoordinateFrame::kWorld,
                           {0, -1, 0, 120.5, 1, 0, 0, -40.25, 0, 0, 1, 3, 0, 0, 0, 1});
}

// The field types PCL's generic reader sees: float32 coordinates and the packed float rgb that
// PointXYZRGB's `rgb` maps (FIELDS ... rgb, SIZE 4, TYPE F, COUNT 1); float64 only on request.
TEST(PcdPcl, FieldsAreFloat32AndRgbIsOnePackedFloat) {
  TempDir dir;
  const ScanInfo scan = IngestColouredScan(dir, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1});
  Export(dir, scan, {PointFileFormat::kPcd, CoordinateFrame::kScanner, dir.Sub("f.pcd")});
  PointExportOptions doubled{PointFileFormat::kPcd, CoordinateFrame::kScanner, dir.Sub("d.pcd")};
  doubled.pcd_double = true;
  const PointExportReport report = Export(dir, scan, doubled);
  EXPECT_EQ(report.float32_error, 0) << "float64 loses nothing";
  for (const auto& [file, coordinates] :
       {std::pair{"f.pcd", pcl::PCLPointField::FLOAT32}, {"d.pcd", pcl::PCLPointField::FLOAT64}}) {
    pcl::PCLPointCloud2 cloud;
    ASSERT_EQ(pcl::io::loadPCDFile(dir.Sub(file), cloud), 0) << file;
    std::map<std::string, pcl::PCLPointField> fields;
    for (const pcl::PCLPointField& f : cloud.fields)
      fields[f.name] = f;
    for (const char* axis : {"x", "y", "z"}) {
      ASSERT_TRUE(fields.count(axis)) << file;
      EXPECT_EQ(fields[axis].datatype, coordinates) << file << " " << axis;
      EXPECT_EQ(fields[axis].count, 1u);
    }
    ASSERT_TRUE(fields.count("rgb")) << file;
    EXPECT_EQ(fields["rgb"].datatype, pcl::PCLPointField::FLOAT32);
    EXPECT_EQ(fields["rgb"].count, 1u);
    EXPECT_EQ(cloud.width * cloud.height, scan.stats.points);
  }
  // Which is why float32 is the default: PCL's point types map no F8 coordinates at all.
  pcl::PointCloud<pcl::PointXYZRGB> twice;
  ASSERT_EQ(pcl::io::loadPCDFile<pcl::PointXYZRGB>(dir.Sub("d.pcd"), twice), 0);
  ASSERT_EQ(twice.size(), scan.stats.points);
  bool any = false;
  for (const auto& p : twice)
    any = any || p.x != 0 || p.y != 0 || p.z != 0;
  EXPECT_FALSE(any) << "PCL learnt to read F8 into PointXYZRGB: the default could change";
}

// A `labels` layer as `detect` leaves it (algorithms/labels_layer.hpp: channel "primitive",
// uint32 per point, producer "detect", complete): label 1 + cell % 5, 0 where cell % 7 == 0.
// Returns the points per label.
std::map<std::uint32_t, std::uint64_t> WriteLabels(const std::string& archive,
                                                   const ScanInfo& scan) {
  std::map<std::uint32_t, std::uint64_t> counts;
  auto store = std::move(OpenArchive(archive, {}).value());
  std::vector<std::pair<TileCoord, std::vector<std::uint32_t>>> tiles;
  {
    auto reader = std::move(ScanReader::Open(*store, scan, {.recent = 0}).value());
    const TileGrid& grid = reader->grid();
    for (std::uint16_t r = 0; r < grid.tile_rows(); ++r)
      for (std::uint16_t c = 0; c < grid.tile_cols(); ++c) {
        const auto points = std::move(reader->ReadPoints({r, c}).value());
        if (!points) continue;
        std::vector<std::uint32_t> labels;
        for (const std::uint32_t cell : points->cells) {
          labels.push_back(cell % 7 == 0 ? 0 : 1 + cell % 5);
          ++counts[labels.back()];
        }
        tiles.push_back({{r, c}, std::move(labels)});
      }
  }
  LayerWriterOptions options;
  options.resume = LayerResume::kStartOver;
  auto writer =
      std::move(LayerWriter::Begin(
                    *store, scan,
                    {{std::string(layers::kLabels), LayerKind::kValues, "detect", "test"}}, options)
                    .value());
  const TileGrid grid =
      TileGrid::Create(scan.columns, scan.rows, scan.tile_size, scan.azimuth_wraps).value();
  for (auto& [coord, labels] : tiles) {
    LayerTile tile;
    tile.header.key = {scan.id, writer->outputs()[0].layer.id, coord.row, coord.col};
    tile.header.width = static_cast<std::uint16_t>(grid.TileWidth(coord));
    tile.header.height = static_cast<std::uint16_t>(grid.TileHeight(coord));
    tile.count = static_cast<std::uint32_t>(labels.size());
    const std::size_t n = labels.size();
    tile.channels.push_back({std::string(channels::kPrimitive), 1, std::move(labels)});
    std::vector<std::vector<std::uint8_t>> blobs;
    blobs.push_back(std::move(EncodeLayerTile(tile).value()));
    EXPECT_TRUE(writer->Put(coord, std::move(blobs), n).ok());
  }
  EXPECT_TRUE(writer->Finish().ok());
  return counts;
}

TEST(PcdPcl, PointXyzlReadsTheLabelsOfTheLabelsLayer) {
  TempDir dir;
  const ScanInfo scan = IngestColouredScan(dir, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1});
  const auto expected = WriteLabels(dir.Sub("a"), scan);
  ASSERT_GE(expected.size(), 6u);
  Export(dir, scan, {PointFileFormat::kPcd, CoordinateFrame::kScanner, dir.Sub("l.pcd"), "labels"});
  pcl::PCLPointCloud2 blob;
  ASSERT_EQ(pcl::io::loadPCDFile(dir.Sub("l.pcd"), blob), 0);
  bool has_label = false;
  for (const pcl::PCLPointField& f : blob.fields)
    if (f.name == "label") {
      has_label = true;
      EXPECT_EQ(f.datatype, pcl::PCLPointField::UINT32);
    }
  EXPECT_TRUE(has_label);
  pcl::PointCloud<pcl::PointXYZRGBL> cloud;
  ASSERT_EQ(pcl::io::loadPCDFile<pcl::PointXYZRGBL>(dir.Sub("l.pcd"), cloud), 0);
  std::map<std::uint32_t, std::uint64_t> counts;
  for (const auto& p : cloud)
    ++counts[p.label];
  EXPECT_EQ(counts, expected);
}

// A scan that already holds an attribute called `label` (a PCD's own labels, kept by ingest)
// keeps it under its name; detect's labels go beside it as `primitive`.
TEST(PcdPcl, AScansOwnLabelAttributeKeepsItsNameAndDetectsLabelsBecomePrimitive) {
  TempDir dir;
  {
    std::ofstream pcd(dir.Sub("c.pcd"));
    pcd << "VERSION 0.7\nFIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n"
           "WIDTH 300\nHEIGHT 1\nPOINTS 300\nDATA ascii\n";
    for (int i = 0; i < 300; ++i)
      pcd << 4 + i % 12 << " " << 0.1 * (i / 12) << " " << 0.02 * (i % 5) << " 7\n";
  }
  IngestOptions options;
  options.archive = dir.Sub("a");
  options.files = {dir.Sub("c.pcd")};
  options.progress = ProgressMode::kNone;
  options.memory_bytes = 64u << 20;
  auto report = Ingest(options, nullptr);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  const ScanInfo scan = report->files.at(0).scans.at(0);
  const auto expected = WriteLabels(dir.Sub("a"), scan);
  Export(dir, scan, {PointFileFormat::kPcd, CoordinateFrame::kScanner, dir.Sub("l.pcd"), "labels"});
  pcl::PCLPointCloud2 blob;
  ASSERT_EQ(pcl::io::loadPCDFile(dir.Sub("l.pcd"), blob), 0);
  std::vector<std::string> names;
  for (const pcl::PCLPointField& f : blob.fields)
    names.push_back(f.name);
  EXPECT_EQ(names, (std::vector<std::string>{"x", "y", "z", "intensity", "label", "primitive"}));
  pcl::PointCloud<pcl::PointXYZL> own;
  ASSERT_EQ(pcl::io::loadPCDFile<pcl::PointXYZL>(dir.Sub("l.pcd"), own), 0);
  ASSERT_EQ(own.size(), 300u);
  for (const auto& p : own)
    ASSERT_EQ(p.label, 7u) << "the file's own labels";
  std::map<std::uint32_t, std::uint64_t> counts;
  const pcl::PCLPointField& primitive = blob.fields.back();
  for (std::size_t i = 0; i < 300; ++i) {
    std::uint32_t id;
    std::memcpy(&id, blob.data.data() + i * blob.point_step + primitive.offset, 4);
    ++counts[id];
  }
  EXPECT_EQ(counts, expected);
}

}  // namespace
}  // namespace asbuilt
