// Every query kind through a real server process on loopback equals the in-process API.
#include <gtest/gtest.h>

#include <cmath>
#include <csignal>
#include <cstring>
#include <fstream>
#include <numbers>

#include "engine/api/client.hpp"
#include "engine/archive/archive_summary.hpp"
#include "engine/imaging/image_render.hpp"
#include "engine/imaging/pick.hpp"
#include "engine/imaging/pick_ray.hpp"
#include "engine/imaging/view_render.hpp"
#include "engine/mesh/mesh_export.hpp"
#include "engine/points/point_query.hpp"
#include "index/perspective.hpp"
#include "index/tile_grid.hpp"
#include "storage/layer_tile.hpp"
#include "storage/point_tile.hpp"
#include "storage/tile_key.hpp"
#include "tests/engine/api/api_fixture.hpp"

namespace asbuilt {
namespace {

using testing::ServerProcess;
using testing::TempDir;

constexpr double kDeg = std::numbers::pi / 180;

std::vector<std::uint8_t> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

class ApiQuery : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    archive_ = dir_->Sub("archive");
    testing::BuildTestArchive(archive_);
    server_ = testing::StartTestServer(archive_, {}, dir_->Sub("server.err")).release();
  }
  static void TearDownTestSuite() {
    if (server_) {
      EXPECT_EQ(server_->Stop(SIGTERM), 0) << server_->Stderr();
    }
    delete server_;
    delete dir_;
  }

  std::unique_ptr<TileStore> Open() {
    StoreOptions options;
    options.read_only = true;
    auto store = OpenArchive(archive_, options);
    EXPECT_TRUE(store.ok()) << store.status().ToString();
    return std::move(store).value();
  }
  ScanInfo Scan(const TileStore& store, std::uint32_t id) {
    return FindScan(ReadScans(store).value(), std::to_string(id)).value();
  }
  client::Client Connect() { return client::Client(server_->address()); }

  static TempDir* dir_;
  static std::string archive_;
  static ServerProcess* server_;
};

TempDir* ApiQuery::dir_ = nullptr;
std::string ApiQuery::archive_;
ServerProcess* ApiQuery::server_ = nullptr;

void ExpectBoxEq(const client::Box& box, const std::array<double, 6>& expected) {
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(box.min[i], expected[i]);
    EXPECT_EQ(box.max[i], expected[3 + i]);
  }
}

void ExpectScanEq(const client::ScanInfo& got, const ScanInfo& want) {
  EXPECT_EQ(got.id, want.id);
  EXPECT_EQ(got.name, want.name);
  EXPECT_EQ(got.source, want.source);
  EXPECT_EQ(got.columns, want.columns);
  EXPECT_EQ(got.rows, want.rows);
  EXPECT_EQ(got.tile_size, want.tile_size);
  const TileGrid grid =
      TileGrid::Create(want.columns, want.rows, want.tile_size, want.azimuth_wraps).value();
  EXPECT_EQ(got.tile_rows, grid.tile_rows());
  EXPECT_EQ(got.tile_cols, grid.tile_cols());
  EXPECT_EQ(got.azimuth_wraps, want.azimuth_wraps);
  EXPECT_EQ(got.structured, want.structured);
  EXPECT_EQ(got.has_colour, want.has_colour);
  EXPECT_EQ(got.pose, want.pose);
  EXPECT_EQ(got.azimuth_start, want.azimuth_start);
  EXPECT_EQ(got.azimuth_step, want.azimuth_step);
  EXPECT_EQ(got.zenith_start, want.zenith_start);
  EXPECT_EQ(got.zenith_step, want.zenith_step);
  EXPECT_EQ(got.points, want.stats.points);
  EXPECT_EQ(got.no_return, want.stats.no_return);
  EXPECT_EQ(got.stacked, want.stats.stacked);
  EXPECT_EQ(got.has_bbox, want.stats.has_bbox);
  ExpectBoxEq(got.bbox_scanner, want.stats.bbox_scanner);
  ExpectBoxEq(got.bbox_world, want.stats.bbox_world);
  EXPECT_EQ(got.intensity_min, want.stats.intensity_min);
  EXPECT_EQ(got.intensity_max, want.stats.intensity_max);
}

TEST_F(ApiQuery, ServerReportsItsVersionsLimitsAndVisitors) {
  client::Client c = Connect();
  const client::ServerInfo info = c.Server();
  EXPECT_EQ(info.api_version, 1u);
  EXPECT_EQ(info.format_version, kFormatVersion);
  EXPECT_EQ(info.blob_codec_version, kBlobCodecVersion);
  EXPECT_EQ(info.archive, "archive");
  EXPECT_FALSE(info.writable);
  EXPECT_EQ(info.limits.max_message_bytes, 1u << 20);
  EXPECT_EQ(info.limits.max_result_bytes, 64u << 20);
  EXPECT_EQ(info.limits.max_calls_per_connection, 8u);
  const auto visitors = c.Visitors();
  ASSERT_EQ(visitors.size(), 2u);
  EXPECT_EQ(visitors[0].name, "copy_intensity");
  EXPECT_EQ(visitors[1].name, "quad_mesh");
}

TEST_F(ApiQuery, InfoEqualsTheInProcessSummary) {
  auto store = Open();
  const ArchiveSummary want = SummarizeArchive(*store).value();
  client::Client c = Connect();
  const client::ArchiveSummary got = c.Info();
  EXPECT_EQ(got.snapshot, want.snapshot);
  EXPECT_EQ(got.format_version, want.settings.format_version);
  EXPECT_EQ(got.quantum, want.settings.quantum);
  EXPECT_EQ(got.created_by, want.settings.created_by);
  ASSERT_EQ(got.scans.size(), 2u);
  ASSERT_EQ(got.scans.size(), want.scans.size());
  for (std::size_t i = 0; i < want.scans.size(); ++i)
    ExpectScanEq(got.scans[i], want.scans[i]);
  ASSERT_EQ(got.layers.size(), want.layers.size());
  for (std::size_t i = 0; i < want.layers.size(); ++i) {
    EXPECT_EQ(got.layers[i].id, want.layers[i].id);
    EXPECT_EQ(got.layers[i].name, want.layers[i].name);
  }
  ASSERT_EQ(got.usage.size(), want.usage.size());
  ASSERT_EQ(got.usage.size(), 6u);  // points, intensity_copy and mesh of both scans
  for (std::size_t i = 0; i < want.usage.size(); ++i) {
    EXPECT_EQ(got.usage[i].scan, want.usage[i].scan);
    EXPECT_EQ(got.usage[i].layer, want.usage[i].layer);
    EXPECT_EQ(got.usage[i].name, want.usage[i].name);
    EXPECT_EQ(got.usage[i].tiles, want.usage[i].tiles);
    EXPECT_EQ(got.usage[i].bytes, want.usage[i].bytes);
    EXPECT_EQ(got.usage[i].raw_bytes, want.usage[i].raw_bytes);
  }
  EXPECT_EQ(got.points, want.points);
  EXPECT_EQ(got.tile_bytes, want.tile_bytes);
  EXPECT_EQ(got.tile_raw_bytes, want.tile_raw_bytes);
  EXPECT_EQ(got.point_layer_bytes, want.point_layer_bytes);
  const client::ScanList list = c.Scans();
  EXPECT_EQ(list.snapshot, want.snapshot);
  ASSERT_EQ(list.scans.size(), want.scans.size());
  for (std::size_t i = 0; i < want.scans.size(); ++i)
    ExpectScanEq(list.scans[i], want.scans[i]);
  ASSERT_EQ(list.layers.size(), want.layers.size());
}

TEST_F(ApiQuery, RawTilesAreTheStoredBlobsInKeyOrder) {
  auto store = Open();
  const ScanInfo scan = Scan(*store, 1);
  client::Client c = Connect();
  client::TileQuery query;
  query.scan = "1";
  query.form = client::TileForm::kRaw;
  std::vector<client::Tile> tiles;
  const auto summary = c.Tiles(query, [&](client::Tile&& t) { tiles.push_back(std::move(t)); });
  const ReadSnapshot snapshot = store->Snapshot().value();
  EXPECT_EQ(summary.snapshot, snapshot.txn_id());
  const TileGrid grid =
      TileGrid::Create(scan.columns, scan.rows, scan.tile_size, scan.azimuth_wraps).value();
  std::size_t next = 0;
  std::uint64_t bytes = 0;
  for (std::uint16_t row = 0; row < grid.tile_rows(); ++row)
    for (std::uint16_t col = 0; col < grid.tile_cols(); ++col) {
      const auto blob =
          snapshot.Get(Db::kTiles, EncodeTileKey({scan.id, kPointsLayer, row, col})).value();
      if (!blob) continue;
      ASSERT_LT(next, tiles.size());
      EXPECT_EQ(tiles[next].key.row, row);
      EXPECT_EQ(tiles[next].key.col, col);
      EXPECT_EQ(tiles[next].key.scan, 1u);
      EXPECT_TRUE(
          std::equal(blob->begin(), blob->end(), tiles[next].raw.begin(), tiles[next].raw.end()));
      bytes += blob->size();
      ++next;
    }
  EXPECT_EQ(next, tiles.size());
  EXPECT_EQ(summary.tiles, tiles.size());
  EXPECT_EQ(summary.bytes, bytes);
  EXPECT_EQ(tiles.size(), std::size_t{grid.tile_count()});
}

TEST_F(ApiQuery, DecodedTilesEqualTheDecodedBlobsOfARectangle) {
  auto store = Open();
  const ReadSnapshot snapshot = store->Snapshot().value();
  client::Client c = Connect();
  client::TileQuery query;
  query.scan = "1";
  query.rect = {1, 3, 2, 65535};  // rows 1..2, columns 2 to the end (clipped)
  std::vector<client::Tile> tiles;
  c.Tiles(query, [&](client::Tile&& t) { tiles.push_back(std::move(t)); });
  ASSERT_EQ(tiles.size(), 2u * 3u);  // 80 × 48 cells in 16² tiles: 5 columns, 3 rows
  for (const client::Tile& t : tiles) {
    EXPECT_GE(t.key.row, 1);
    EXPECT_LT(t.key.row, 3);
    EXPECT_GE(t.key.col, 2);
    ASSERT_TRUE(t.points.has_value());
    const auto blob = snapshot.Get(Db::kTiles, EncodeTileKey({1, 0, t.key.row, t.key.col}));
    const PointTile want = DecodePointTile(**blob).value();
    const client::PointTile& got = *t.points;
    EXPECT_EQ(got.width, want.header.width);
    EXPECT_EQ(got.height, want.header.height);
    EXPECT_EQ(got.quantum, want.quantum);
    EXPECT_EQ(got.origin, want.origin);
    EXPECT_EQ(got.cells, want.cells);
    EXPECT_EQ(got.x, want.x);
    EXPECT_EQ(got.y, want.y);
    EXPECT_EQ(got.z, want.z);
    EXPECT_EQ(got.intensity, want.intensity);
    EXPECT_EQ(got.flags, want.flags);
    EXPECT_EQ(got.rgb, want.rgb);
    EXPECT_FALSE(got.rgb.empty());
    EXPECT_EQ(got.range, want.range);
  }
  // A value layer's tiles: the channel bytes of the stored LayerTile.
  query.layer = "intensity_copy";
  query.rect = {};
  std::size_t values = 0;
  const auto layers = ReadLayers(snapshot).value();
  const auto layer = std::find_if(layers.begin(), layers.end(),
                                  [](const LayerInfo& l) { return l.name == "intensity_copy"; });
  ASSERT_NE(layer, layers.end());
  c.Tiles(query, [&](client::Tile&& t) {
    ++values;
    ASSERT_TRUE(t.values.has_value());
    EXPECT_EQ(t.key.layer, layer->id);
    const auto blob = snapshot.Get(Db::kTiles, EncodeTileKey({1, layer->id, t.key.row, t.key.col}));
    const LayerTile want = DecodeLayerTile(**blob).value();
    EXPECT_EQ(t.values->count, want.count);
    ASSERT_EQ(t.values->channels.size(), 1u);
    EXPECT_EQ(t.values->channels[0].name, "intensity");
    EXPECT_EQ(t.values->channels[0].type, client::ChannelType::kFloat32);
    const auto& floats = std::get<std::vector<float>>(want.channels[0].values);
    ASSERT_EQ(t.values->channels[0].values.size(), floats.size() * 4);
    EXPECT_EQ(std::memcmp(t.values->channels[0].values.data(), floats.data(), floats.size() * 4),
              0);
  });
  EXPECT_EQ(values, 15u);
}

TEST_F(ApiQuery, PointsInABoxEqualTheInProcessQueryAcrossScans) {
  auto store = Open();
  client::Client c = Connect();
  struct Case {
    WorldBox box;
    std::uint64_t limit;
    std::uint32_t step;
  };
  const Case cases[] = {
      {{{-2, -2, -1}, {3, 1, 2}}, 1000000, 1},     // around both scanners
      {{{1, 0.5, -5}, {6, 4, 5}}, 1000000, 3},     // off the axes, decimated
      {{{-10, -10, -10}, {10, 10, 10}}, 500, 1},   // everything, cut by the limit
      {{{50, 50, 50}, {60, 60, 60}}, 1000000, 1},  // nothing
  };
  for (const Case& test : cases) {
    PointQuery query;
    query.box = test.box;
    query.limit = test.limit;
    query.step = test.step;
    const PointQueryResult want = QueryPointsInBox(*store, query).value();
    client::PointQuery q;
    q.box = {test.box.min, test.box.max};
    q.limit = test.limit;
    q.step = test.step;
    const client::PointSet got = c.Points(q);
    EXPECT_EQ(got.snapshot, want.snapshot);
    EXPECT_EQ(got.truncated, want.truncated);
    EXPECT_EQ(got.tiles_read, want.tiles_read);
    ASSERT_EQ(got.scans.size(), want.scans.size());
    for (std::size_t s = 0; s < want.scans.size(); ++s) {
      EXPECT_EQ(got.scans[s].scan, want.scans[s].scan);
      EXPECT_EQ(got.scans[s].x, want.scans[s].x);
      EXPECT_EQ(got.scans[s].y, want.scans[s].y);
      EXPECT_EQ(got.scans[s].z, want.scans[s].z);
      EXPECT_EQ(got.scans[s].intensity, want.scans[s].intensity);
      EXPECT_EQ(got.scans[s].rgb, want.scans[s].rgb);
    }
  }
  // The first case holds points of both scans; the limit case stops at 500.
  client::PointQuery all;
  all.box = {{-10, -10, -10}, {10, 10, 10}};
  all.limit = 500;
  const client::PointSet cut = c.Points(all);
  std::size_t n = 0;
  for (const auto& s : cut.scans)
    n += s.x.size();
  EXPECT_EQ(n, 500u);
  EXPECT_TRUE(cut.truncated);
  // Only the named scan.
  all.limit = 1000000;
  all.scans = {"1"};
  const client::PointSet one = c.Points(all);
  ASSERT_EQ(one.scans.size(), 1u);
  EXPECT_EQ(one.scans[0].scan, 1u);
  EXPECT_EQ(one.scans[0].x.size(), Scan(*store, 1).stats.points);
  EXPECT_EQ(one.scans[0].rgb.size(), 3 * one.scans[0].x.size());
}

TEST_F(ApiQuery, ImagesAreTheBytesTheRendererWrites) {
  auto store = Open();
  const ScanInfo scan = Scan(*store, 0);
  client::Client c = Connect();
  for (const bool mercator : {false, true}) {
    ImageOptions options;
    options.projection = mercator ? ImageProjection::kMercator : ImageProjection::kEquirect;
    options.size = {150, 90};
    options.sampling = Sampling::kBilinear;
    options.percentiles = Percentiles{2, 98};
    options.output = dir_->Sub(mercator ? "m.png" : "e.png");
    ASSERT_TRUE(RenderImage(*store, scan, options, nullptr).ok());
    client::ImageQuery query;
    query.scan = "0";
    query.projection = mercator ? client::Projection::kMercator : client::Projection::kEquirect;
    query.width = 150;
    query.height = 90;
    query.sampling = client::Sampling::kBilinear;
    query.percentiles = client::Percentiles{2, 98};
    const client::Image image = c.RenderImage(query);
    EXPECT_EQ(image.width, 150u);
    EXPECT_EQ(image.height, 90u);
    EXPECT_EQ(image.png, ReadFile(options.output));
  }
  // The default size is the renderer's: a pixel per column, rows keeping the angular aspect.
  client::ImageQuery grid;
  grid.scan = "0";
  const client::Image full = c.RenderImage(grid);
  EXPECT_EQ(full.width, DefaultImageSize(scan).width);
  EXPECT_EQ(full.height, DefaultImageSize(scan).height);
  // A colour image where the scan has colour; refused (a clear error) where it has none.
  client::ImageQuery colour;
  colour.scan = "0";
  colour.kind = client::ImageKind::kColour;
  if (scan.has_colour) {
    EXPECT_EQ(c.RenderImage(colour).width, DefaultImageSize(scan).width);
  } else {
    EXPECT_THROW(c.RenderImage(colour), std::exception);
  }
}

TEST_F(ApiQuery, ViewsAndPickMapsAreTheBytesTheRendererWrites) {
  auto store = Open();
  const ScanInfo scan = Scan(*store, 1);
  const auto camera = PerspectiveCamera::Create(40 * kDeg, 5 * kDeg, 70 * kDeg, 64, 48).value();
  ViewOptions options;
  options.output = dir_->Sub("v.png");
  options.pick_map = dir_->Sub("v.bin");
  const ViewSummary want = RenderView(*store, scan, camera, options, nullptr).value();
  client::Client c = Connect();
  client::ViewQuery query;
  query.scan = "1";
  query.yaw_deg = 40;
  query.pitch_deg = 5;
  query.fov_deg = 70;
  query.width = 64;
  query.height = 48;
  query.pick_map = true;
  const client::View view = c.RenderView(query);
  EXPECT_EQ(view.png, ReadFile(options.output));
  EXPECT_EQ(view.pick_map, ReadFile(options.pick_map));
  EXPECT_EQ(view.pixels_with_point, want.pixels_with_point);
  EXPECT_GT(view.pixels_with_point, 0u);
  EXPECT_NEAR(view.yaw_deg, 40, 1e-12);
  // A region of the equirect image, without a pick map.
  query.by_angles = false;
  query.u0 = 10;
  query.v0 = 5;
  query.u1 = 40;
  query.v1 = 30;
  query.width = query.height = 0;
  query.pick_map = false;
  const client::View region = c.RenderView(query);
  EXPECT_TRUE(region.pick_map.empty());
  const ScanLattice lattice = ScanLattice::FromScan(scan).value();
  const auto image = EquirectProjection::Create(lattice, scan.columns, scan.rows).value();
  const auto fitted = PerspectiveCamera::FitRegion(image, {10, 5}, {40, 30}, 0, 0).value();
  ViewOptions plain;
  plain.output = dir_->Sub("r.png");
  ASSERT_TRUE(RenderView(*store, scan, fitted, plain, nullptr).ok());
  EXPECT_EQ(region.png, ReadFile(plain.output));
  EXPECT_EQ(region.width, fitted.width());
}

TEST_F(ApiQuery, PicksEqualTheInProcessPick) {
  auto store = Open();
  const ScanInfo scan = Scan(*store, 1);
  client::Client c = Connect();
  BaseSurface plane;
  plane.normal = {0, 0, 1};
  plane.d = 1.5;
  // By direction, with a plane.
  const PickResult want =
      Pick(*store, scan, UnitDirection({35 * kDeg, 100 * kDeg}), 3, plane).value();
  client::PickQuery query;
  query.scan = "1";
  query.azimuth_deg = 35;
  query.zenith_deg = 100;
  query.window = 3;
  query.surface = client::PickQuery::Surface::kPlane;
  query.plane_normal = {0, 0, 2};  // normalised by the server as by ParsePlane
  query.plane_d = 3;
  const client::PickResult got = c.Pick(query);
  ASSERT_TRUE(want.point.has_value());
  EXPECT_TRUE(got.found);
  EXPECT_EQ(got.scanner, want.point->position);
  EXPECT_EQ(got.world, want.world);
  EXPECT_EQ(got.range, want.point->range);
  EXPECT_EQ(got.intensity, want.point->intensity);
  EXPECT_EQ(got.cell_column, want.point->cell.column);
  EXPECT_EQ(got.cell_row, want.point->cell.row);
  EXPECT_EQ(got.ray, want.ray);
  ASSERT_TRUE(want.surface_distance.has_value());
  EXPECT_TRUE(got.surface_hit);
  EXPECT_EQ(got.surface_distance, *want.surface_distance);
  EXPECT_EQ(got.surface_world, want.surface_world);
  // By a pixel of a view.
  PixelRaySpec spec;
  spec.u = 20;
  spec.v = 17;
  spec.image = PickImage::kView;
  spec.width = 64;
  spec.height = 48;
  spec.yaw_deg = 40;
  spec.pitch_deg = 5;
  spec.fov_deg = 70;
  const PickResult by_pixel =
      Pick(*store, scan, PixelRay(scan, spec).value(), 2, std::nullopt).value();
  client::PickQuery pixel;
  pixel.scan = "1";
  pixel.by_pixel = true;
  pixel.u = 20;
  pixel.v = 17;
  pixel.image = client::PickImage::kView;
  pixel.width = 64;
  pixel.height = 48;
  pixel.yaw_deg = 40;
  pixel.pitch_deg = 5;
  pixel.fov_deg = 70;
  const client::PickResult got_pixel = c.Pick(pixel);
  ASSERT_TRUE(by_pixel.point.has_value());
  EXPECT_EQ(got_pixel.world, by_pixel.world);
  EXPECT_EQ(got_pixel.ray, by_pixel.ray);
  EXPECT_FALSE(got_pixel.surface_hit);
}

TEST_F(ApiQuery, MeshRegionsEqualTheInProcessStitchedMesh) {
  auto store = Open();
  client::Client c = Connect();
  struct Case {
    client::MeshQuery query;
    MeshRegion region;
  };
  std::vector<Case> cases;
  for (const bool world : {false, true}) {
    Case whole;
    whole.query.scan = "1";
    whole.query.world = world;
    cases.push_back(whole);
  }
  Case cells;
  cells.query.scan = "0";
  cells.query.region = client::MeshQuery::Region::kCells;
  cells.query.cells = {10, 5, 60, 40};
  cells.region.rect = CellRect{10, 5, 60, 40};
  cases.push_back(cells);
  Case box;
  box.query.scan = "1";
  box.query.world = true;
  box.query.region = client::MeshQuery::Region::kBox;
  box.query.box = {{2, -4, -1}, {8, 1, 3}};
  box.region.box = std::array<double, 6>{2, -4, -1, 8, 1, 3};
  cases.push_back(box);
  for (const Case& test : cases) {
    const ScanInfo scan = Scan(*store, static_cast<std::uint32_t>(std::stoul(test.query.scan)));
    auto view = MeshView::Open(*store, scan).value();
    const StitchedMesh want =
        CollectMesh(*view, test.region,
                    test.query.world ? CoordinateFrame::kWorld : CoordinateFrame::kScanner,
                    1u << 30)
            .value();
    const client::Mesh got = c.MeshRegion(test.query);
    ASSERT_EQ(got.vertices.size(), 3 * want.vertices.size());
    ASSERT_GT(want.triangles.size(), 100u);
    for (std::size_t v = 0; v < want.vertices.size(); ++v)
      for (int k = 0; k < 3; ++k)
        ASSERT_EQ(got.vertices[3 * v + k], want.vertices[v][k]) << v;
    EXPECT_EQ(got.intensity, want.intensity);
    ASSERT_EQ(got.triangles.size(), 3 * want.triangles.size());
    for (std::size_t t = 0; t < want.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k)
        ASSERT_EQ(got.triangles[3 * t + k], want.triangles[t][k]) << t;
  }
  // Not a mesh layer, a rectangle past the grid, decoded mesh tiles.
  client::MeshQuery points;
  points.scan = "0";
  points.layer = "intensity_copy";
  EXPECT_THROW(c.MeshRegion(points), client::Error);
  client::MeshQuery past;
  past.scan = "0";
  past.region = client::MeshQuery::Region::kCells;
  past.cells = {0, 0, 97, 10};
  try {
    c.MeshRegion(past);
    ADD_FAILURE() << "a rectangle past the grid was taken";
  } catch (const client::Error& e) {
    EXPECT_EQ(e.code(), client::ErrorCode::kInvalidArgument) << e.what();
  }
  client::TileQuery decoded;
  decoded.scan = "0";
  decoded.layer = "mesh";
  try {
    c.Tiles(decoded, [](client::Tile&&) {});
    ADD_FAILURE() << "decoded mesh tiles were sent";
  } catch (const client::Error& e) {
    EXPECT_EQ(e.code(), client::ErrorCode::kUnsupported) << e.what();
  }
  decoded.form = client::TileForm::kRaw;
  EXPECT_EQ(c.Tiles(decoded, [](client::Tile&&) {}).tiles, 24u);
}

TEST_F(ApiQuery, FailuresCarryTheirCodeAndTheConnectionGoesOn) {
  client::Client c = Connect();
  const auto code = [](const std::function<void()>& call) {
    try {
      call();
    } catch (const client::Error& e) {
      return e.code();
    }
    return client::ErrorCode::kFailed;
  };
  client::TileQuery missing;
  missing.scan = "nope";
  EXPECT_EQ(code([&] { c.Tiles(missing, [](client::Tile&&) {}); }), client::ErrorCode::kNotFound);
  client::TileQuery no_layer;
  no_layer.scan = "0";
  no_layer.layer = "normals";
  EXPECT_EQ(code([&] { c.Tiles(no_layer, [](client::Tile&&) {}); }), client::ErrorCode::kNotFound);
  client::TileQuery inverted;
  inverted.scan = "0";
  inverted.rect = {3, 1, 0, 65535};
  EXPECT_EQ(code([&] { c.Tiles(inverted, [](client::Tile&&) {}); }),
            client::ErrorCode::kInvalidArgument);
  client::PointQuery bad_box;
  bad_box.box = {{1, 1, 1}, {0, 0, 0}};
  EXPECT_EQ(code([&] { c.Points(bad_box); }), client::ErrorCode::kInvalidArgument);
  client::PointQuery huge;
  huge.box = {{-1, -1, -1}, {1, 1, 1}};
  huge.limit = 1ull << 40;
  EXPECT_EQ(code([&] { c.Points(huge); }), client::ErrorCode::kTooLarge);
  client::ImageQuery big;
  big.scan = "0";
  big.width = 65536;
  big.height = 65536;
  EXPECT_EQ(code([&] { c.RenderImage(big); }), client::ErrorCode::kTooLarge);
  EXPECT_EQ(code([&] {
              c.RunVisitor({"copy_intensity", "", {}}, "", nullptr);
            }),
            client::ErrorCode::kPermissionDenied);
  // A callback that throws stops the stream; its exception comes back to the caller.
  client::TileQuery all;
  all.scan = "0";
  EXPECT_THROW(c.Tiles(all, [](client::Tile&&) { throw std::runtime_error("enough"); }),
               std::runtime_error);
  // The same connection still answers.
  EXPECT_EQ(c.Scans().scans.size(), 2u);
}

}  // namespace
}  // namespace asbuilt
