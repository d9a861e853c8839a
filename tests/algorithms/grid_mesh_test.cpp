// The `mesh` visitor (seed 000 §4.2), MeshView traversal and stitched export on analytic scans
// with truth: a closed environment (cylinder wall all around, floor, a pipe across the azimuth
// wrap) whose only depth breaks are the pipe's silhouette.
#include "algorithms/grid_mesh.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <tuple>

#include "engine/ingest/ingest.hpp"
#include "engine/mesh/mesh_export.hpp"
#include "engine/mesh/mesh_view.hpp"
#include "engine/visit/visitor_job.hpp"
#include "index/angular_grid.hpp"
#include "tests/support/analytic_scan.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using Position = std::array<double, 3>;
using PositionTriangle = std::array<Position, 3>;

void BuildMesh(const std::string& archive) {
  GridMeshVisitor visitor{MeshFilterOptions{}};
  VisitorJobOptions job;
  job.archive = archive;
  job.progress = ProgressMode::kNone;
  job.memory_bytes = 64u << 20;
  const auto report = RunVisitorJob(job, {&visitor}, nullptr);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
}

struct OpenedMesh {
  std::unique_ptr<TileStore> store;
  std::unique_ptr<MeshView> view;
};

OpenedMesh OpenMesh(const std::string& archive) {
  OpenedMesh opened;
  StoreOptions options;
  options.read_only = true;
  opened.store = OpenArchive(archive, options).value();
  const auto scans = ReadScans(*opened.store).value();
  opened.view = MeshView::Open(*opened.store, scans.at(0), "mesh", 32u << 20).value();
  return opened;
}

// The analytic scan ingested at tile size `tile` into dir/a, meshed, and opened.
OpenedMesh MeshAnalyticScan(const testing::TempDir& dir, const testing::AnalyticScanSpec& spec,
                            const std::vector<testing::AnalyticCell>& truth, std::uint32_t tile) {
  testing::IngestAnalyticScan(dir.Sub("s.ptx"), dir.Sub("a"), spec, truth, tile);
  BuildMesh(dir.Sub("a"));
  return OpenMesh(dir.Sub("a"));
}

// The triangles of the whole scan as position triples, each rotated to start at its smallest
// corner (orientation kept), so that meshes from different tilings compare as sets.
std::set<PositionTriangle> TriangleSet(MeshView& view, std::size_t* count) {
  auto mesh = CollectMesh(view, {}, CoordinateFrame::kScanner, UINT64_MAX);
  EXPECT_TRUE(mesh.ok()) << mesh.status().ToString();
  std::set<PositionTriangle> set;
  for (const auto& t : mesh->triangles) {
    PositionTriangle p = {mesh->vertices[t[0]], mesh->vertices[t[1]], mesh->vertices[t[2]]};
    std::rotate(p.begin(), std::min_element(p.begin(), p.end()), p.end());
    set.insert(p);
  }
  *count = mesh->triangles.size();
  return set;
}

TEST(GridMesh, SameTrianglesWhateverTheTileSize) {
  testing::TempDir dir;
  testing::AnalyticScanSpec spec;
  spec.outlier_probability = 0.01;
  spec.mixed_probability = 0.5;
  const auto truth = testing::MakeAnalyticScan(spec);
  std::set<PositionTriangle> reference;
  for (const std::uint32_t tile : {360u, 64u, 32u, 16u}) {  // 360: the whole scan in one tile
    const std::string archive = dir.Sub("a" + std::to_string(tile));
    testing::IngestAnalyticScan(dir.Sub("s.ptx"), archive, spec, truth, tile);
    BuildMesh(archive);
    auto opened = OpenMesh(archive);
    std::size_t count = 0;
    const auto set = TriangleSet(*opened.view, &count);
    EXPECT_EQ(set.size(), count) << "a triangle is stored twice at tile size " << tile;
    if (reference.empty()) {
      reference = set;
      // Two triangles per quad at most; most quads of this closed scene are meshed.
      EXPECT_GT(set.size(), std::size_t{spec.columns} * (spec.rows - 1) * 3 / 2);
    } else {
      EXPECT_EQ(set, reference) << "tile size " << tile;
    }
  }
}

// Lattice facts of a cell pair, for the boundary rule below.
struct Lattice {
  const std::vector<testing::AnalyticCell>& truth;
  std::uint32_t columns, rows;
  const testing::AnalyticCell& At(std::int64_t c, std::int64_t r) const {
    return truth[std::size_t((c % columns + columns) % columns) * rows + std::size_t(r)];
  }
  // A quad (TL at c, r) that may legitimately lack triangles: it leaves the grid, has a cell
  // without a return, an outlier or a mixed pixel, or spans the pipe's silhouette (pipe and
  // background cells), or lies on the pipe at grazing incidence.
  bool MayBeOpen(std::int64_t c, std::int64_t r) const {
    if (r < 0 || r + 1 >= rows) return true;
    std::set<int> surfaces;
    for (int dc = 0; dc < 2; ++dc)
      for (int dr = 0; dr < 2; ++dr) {
        const auto& cell = At(c + dc, r + dr);
        if (!cell.returned || cell.outlier || cell.mixed) return true;
        surfaces.insert(cell.surface);
      }
    return surfaces.count(testing::kPipe) > 0;
  }
};

TEST(GridMesh, ClosedSceneIsEdgeManifoldWithBoundariesOnlyAtDepthBreaks) {
  testing::TempDir dir;
  testing::AnalyticScanSpec spec;
  spec.mixed_probability = 0.3;
  const auto truth = testing::MakeAnalyticScan(spec);
  auto opened = MeshAnalyticScan(dir, spec, truth, 32);
  MeshView& view = *opened.view;
  const CellRect whole{0, 0, spec.columns, spec.rows};
  std::vector<TriangleHandle> triangles;
  ASSERT_TRUE(view.TrianglesIn(whole, triangles).ok());
  // Directed edges: each at most once (consistent orientation), each undirected edge in at most
  // two triangles (edge-manifold).
  std::map<std::pair<std::uint64_t, std::uint64_t>, int> directed;
  std::size_t wrap_triangles = 0;
  for (const TriangleHandle& t : triangles) {
    std::array<VertexHandle, 3> corners;
    std::array<CellCoord, 3> cells;
    ASSERT_TRUE(view.CornersWithCells(t, corners, cells).ok());
    for (int k = 0; k < 3; ++k)
      ++directed[{corners[k].Key(), corners[(k + 1) % 3].Key()}];
    // Counter-clockwise seen from the scanner: the normal faces it (what viewers light).
    std::array<Position, 3> p;
    for (int k = 0; k < 3; ++k)
      p[k] = view.Position(corners[k]).value();
    const Position u{p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]};
    const Position w{p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]};
    const Position n{u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                     u[0] * w[1] - u[1] * w[0]};
    ASSERT_LT(n[0] * p[0][0] + n[1] * p[0][1] + n[2] * p[0][2], 0.0) << "a triangle faces away";
    const auto [lo, hi] = std::minmax({cells[0].column, cells[1].column, cells[2].column});
    if (lo == 0 && hi == spec.columns - 1) ++wrap_triangles;
  }
  for (const auto& [edge, count] : directed)
    ASSERT_EQ(count, 1) << "directed edge used twice: orientation or duplication broken";
  EXPECT_GE(wrap_triangles, std::size_t{spec.rows});  // the seam is meshed, not left open

  auto boundary = view.BoundaryEdges(whole);
  ASSERT_TRUE(boundary.ok());
  const Lattice lattice{truth, spec.columns, spec.rows};
  std::size_t top_bottom = 0, at_breaks = 0;
  for (const auto& [a, b] : *boundary) {
    ASSERT_FALSE(directed.count({b.Key(), a.Key()})) << "a boundary edge has a twin";
    const CellCoord ca = view.CellOf(a).value(), cb = view.CellOf(b).value();
    // The two quads beside the edge; at least one must be allowed to be open.
    std::int64_t c0 = std::min(ca.column, cb.column), r0 = std::min(ca.row, cb.row);
    if (std::max(ca.column, cb.column) - c0 > 1) c0 = std::max(ca.column, cb.column);  // wrap
    std::vector<std::pair<std::int64_t, std::int64_t>> quads;
    if (ca.row == cb.row) {
      quads = {{c0, r0 - 1}, {c0, r0}};
    } else if (ca.column == cb.column) {
      quads = {{std::int64_t{ca.column} - 1, r0}, {ca.column, r0}};
    } else {
      quads = {{c0, r0}};  // a diagonal lies inside one quad
    }
    bool explained = false;
    for (const auto& [qc, qr] : quads)
      explained = explained || lattice.MayBeOpen(qc, qr);
    ASSERT_TRUE(explained) << "boundary edge between cells (" << ca.column << "," << ca.row
                           << ") and (" << cb.column << "," << cb.row
                           << ") lies inside a continuous surface";
    if (ca.row == cb.row && (ca.row == 0 || ca.row == spec.rows - 1))
      ++top_bottom;
    else
      ++at_breaks;
  }
  EXPECT_GE(top_bottom, std::size_t{2} * spec.columns - 4);  // first and last rows are open
  EXPECT_GT(at_breaks, 0u);                                  // the pipe's silhouette
  // And conversely: every quad on the wall or the floor (creases included) is closed.
  std::size_t closed = 0;
  for (std::uint32_t c = 0; c < spec.columns; ++c)
    for (std::uint32_t r = 0; r + 1 < spec.rows; ++r) {
      if (lattice.MayBeOpen(c, r)) continue;
      // Both triangles of either split touch TL or TR.
      std::vector<TriangleHandle> incident;
      for (const CellCoord corner : {CellCoord{c, r}, CellCoord{(c + 1) % spec.columns, r}}) {
        const auto v = view.VertexAt(corner).value();
        ASSERT_TRUE(v.has_value());
        ASSERT_TRUE(view.IncidentTriangles(*v, incident).ok());
      }
      std::sort(incident.begin(), incident.end(), [](const auto& x, const auto& y) {
        return std::tie(x.owner.row, x.owner.col, x.slot) <
               std::tie(y.owner.row, y.owner.col, y.slot);
      });
      incident.erase(std::unique(incident.begin(), incident.end()), incident.end());
      std::size_t in_quad = 0;
      for (const TriangleHandle& t : incident) {
        std::array<VertexHandle, 3> corners;
        std::array<CellCoord, 3> cells;
        ASSERT_TRUE(view.CornersWithCells(t, corners, cells).ok());
        bool inside = true;
        for (const CellCoord& cell : cells)
          inside = inside && (cell.column == c || cell.column == (c + 1) % spec.columns) &&
                   (cell.row == r || cell.row == r + 1);
        in_quad += inside;
      }
      EXPECT_EQ(in_quad, 2u) << "quad at (" << c << "," << r << ") on one continuous surface";
      ++closed;
    }
  EXPECT_GT(closed, std::size_t{spec.columns} * (spec.rows - 1) * 3 / 4);
}

TEST(MeshView, TraversalAcrossThreeTilesLoadsOnlyThoseTiles) {
  testing::TempDir dir;
  testing::AnalyticScanSpec spec;
  const auto truth = testing::MakeAnalyticScan(spec);
  auto opened = MeshAnalyticScan(dir, spec, truth, 16);
  MeshView& view = *opened.view;
  // Along row 56 (mid tile row 3, on the wall) from column 88 (tile column 5) to 120 (7).
  const std::uint32_t row = 56;
  auto v = view.VertexAt({88, row}).value();
  ASSERT_TRUE(v.has_value());
  std::vector<VertexHandle> neighbours;
  for (std::uint32_t c = 88; c < 120; ++c) {
    ASSERT_TRUE(view.Neighbours(*v, neighbours).ok());
    // Four to eight: the split of each quad around it follows its shorter diagonal.
    EXPECT_GE(neighbours.size(), 4u);
    EXPECT_LE(neighbours.size(), 8u);
    const auto next = view.VertexAt({c + 1, row}).value();
    ASSERT_TRUE(next.has_value());
    ASSERT_TRUE(std::binary_search(neighbours.begin(), neighbours.end(), *next))
        << "column " << c << ": the next vertex along the row is not a neighbour";
    v = next;
  }
  const std::vector<TileCoord> expected{{3, 5}, {3, 6}, {3, 7}};
  EXPECT_EQ(view.TouchedTiles(), expected);
  const MeshViewCounters counters = view.counters();
  EXPECT_EQ(counters.point_tiles_loaded, 3u);
  EXPECT_EQ(counters.mesh_tiles_loaded, 3u);
}

TEST(MeshView, ComponentsSeparateThePipeFromTheRoom) {
  testing::TempDir dir;
  testing::AnalyticScanSpec spec;
  spec.noise = 0.0005;
  const auto truth = testing::MakeAnalyticScan(spec);
  auto opened = MeshAnalyticScan(dir, spec, truth, 32);
  // Columns 300..360 hold the pipe's end in front of the wall: two components, the larger the
  // wall and floor, the other only pipe points.
  auto components = opened.view->ConnectedComponents({300, 0, spec.columns, spec.rows});
  ASSERT_TRUE(components.ok());
  ASSERT_GE(components->size(), 2u);
  for (std::size_t k = 1; k < components->size(); ++k)
    for (const VertexHandle& v : (*components)[k]) {
      const CellCoord cell = opened.view->CellOf(v).value();
      if ((*components)[k].size() > 50) {
        EXPECT_EQ(truth[std::size_t{cell.column} * spec.rows + cell.row].surface, testing::kPipe);
      }
    }
  const auto& room = (*components)[0];
  std::size_t pipe_in_room = 0;
  for (const VertexHandle& v : room) {
    const CellCoord cell = opened.view->CellOf(v).value();
    pipe_in_room +=
        truth[std::size_t{cell.column} * spec.rows + cell.row].surface == testing::kPipe;
  }
  EXPECT_EQ(pipe_in_room, 0u);
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(MeshExport, FilesHoldTheCollectedMeshWithSharedVertices) {
  testing::TempDir dir;
  testing::AnalyticScanSpec spec;
  spec.columns = 120;
  spec.rows = 40;
  const auto truth = testing::MakeAnalyticScan(spec);
  auto opened = MeshAnalyticScan(dir, spec, truth, 16);
  MeshRegion region;
  region.rect = CellRect{10, 5, 70, 30};
  auto mesh = CollectMesh(*opened.view, region, CoordinateFrame::kWorld, UINT64_MAX);
  ASSERT_TRUE(mesh.ok());
  ASSERT_GT(mesh->triangles.size(), 1000u);
  // Every vertex used, none twice: exactly shared.
  std::vector<int> used(mesh->vertices.size(), 0);
  for (const auto& t : mesh->triangles)
    for (auto i : t)
      used[i] = 1;
  EXPECT_EQ(std::count(used.begin(), used.end(), 1), static_cast<long>(mesh->vertices.size()));
  std::set<Position> distinct(mesh->vertices.begin(), mesh->vertices.end());
  EXPECT_EQ(distinct.size(), mesh->vertices.size());
  // A grid of 60 × 25 cells has 61 · 26 vertices... when only the rectangle's cells are used.
  EXPECT_LE(mesh->vertices.size(), std::size_t{60} * 25);

  const std::string ply = dir.Sub("m.ply");
  auto report =
      ExportMesh(*opened.view, region, CoordinateFrame::kWorld, MeshFileFormat::kPly, ply, nullptr);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  EXPECT_EQ(report->vertices, mesh->vertices.size());
  EXPECT_EQ(report->triangles, mesh->triangles.size());
  const std::string bytes = ReadFile(ply);
  const std::size_t body = bytes.find("end_header\n") + 11;
  EXPECT_NE(bytes.find("element vertex " + std::to_string(mesh->vertices.size()) + "\n"),
            std::string::npos);
  ASSERT_EQ(bytes.size(), body + 28 * mesh->vertices.size() + 13 * mesh->triangles.size());
  for (std::size_t i = 0; i < mesh->vertices.size(); i += 97) {
    double p[3];
    std::memcpy(p, bytes.data() + body + 28 * i, 24);
    EXPECT_EQ(p[0], mesh->vertices[i][0]);
    EXPECT_EQ(p[2], mesh->vertices[i][2]);
  }
  const std::size_t faces = body + 28 * mesh->vertices.size();
  for (std::size_t t = 0; t < mesh->triangles.size(); t += 101) {
    EXPECT_EQ(bytes[faces + 13 * t], 3);
    std::int32_t index[3];
    std::memcpy(index, bytes.data() + faces + 13 * t + 1, 12);
    EXPECT_EQ(static_cast<std::uint32_t>(index[1]), mesh->triangles[t][1]);
  }
  // OBJ (1-based) and OFF (0-based) text.
  ASSERT_TRUE(ExportMesh(*opened.view, region, CoordinateFrame::kWorld, MeshFileFormat::kObj,
                         dir.Sub("m.obj"), nullptr)
                  .ok());
  ASSERT_TRUE(ExportMesh(*opened.view, region, CoordinateFrame::kWorld, MeshFileFormat::kOff,
                         dir.Sub("m.off"), nullptr)
                  .ok());
  std::istringstream obj(ReadFile(dir.Sub("m.obj")));
  std::size_t v_lines = 0, f_lines = 0;
  std::string first_face;
  for (std::string line; std::getline(obj, line);) {
    v_lines += line.starts_with("v ");
    if (line.starts_with("f ") && f_lines++ == 0) first_face = line;
  }
  EXPECT_EQ(v_lines, mesh->vertices.size());
  EXPECT_EQ(f_lines, mesh->triangles.size());
  const auto& t0 = mesh->triangles[0];
  EXPECT_EQ(first_face, "f " + std::to_string(t0[0] + 1) + " " + std::to_string(t0[1] + 1) + " " +
                            std::to_string(t0[2] + 1));
  std::istringstream off(ReadFile(dir.Sub("m.off")));
  std::string magic, comment;
  std::size_t nv = 0, nf = 0;
  std::getline(off, magic);
  std::getline(off, comment);
  off >> nv >> nf;
  EXPECT_EQ(magic, "OFF");
  EXPECT_EQ(nv, mesh->vertices.size());
  EXPECT_EQ(nf, mesh->triangles.size());
}

TEST(MeshExport, BoxSelectsTrianglesInsideAndTooManyIsRefused) {
  testing::TempDir dir;
  testing::AnalyticScanSpec spec;
  spec.columns = 120;
  spec.rows = 40;
  const auto truth = testing::MakeAnalyticScan(spec);
  auto opened = MeshAnalyticScan(dir, spec, truth, 16);
  MeshRegion floor_only;
  floor_only.box = std::array<double, 6>{-10, -10, -1.6, 10, 10, -1.4};
  auto mesh = CollectMesh(*opened.view, floor_only, CoordinateFrame::kScanner, UINT64_MAX);
  ASSERT_TRUE(mesh.ok());
  ASSERT_GT(mesh->triangles.size(), 100u);
  for (const auto& p : mesh->vertices)
    ASSERT_NEAR(p[2], -1.5, 0.1);
  EXPECT_EQ(CollectMesh(*opened.view, {}, CoordinateFrame::kScanner, 10).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace asbuilt

namespace asbuilt {
namespace {

// An unstructured cloud (random directions, no lattice) on the wall and floor of the analytic
// room, over half a turn of azimuth, written as XYZ text.
void WriteRandomCloud(const std::string& path, std::size_t count) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> azimuth(-1.4, 1.4), zenith(0.8, 2.35);
  std::ofstream out(path);
  out.precision(6);
  out << std::fixed;
  for (std::size_t i = 0; i < count; ++i) {
    const double a = azimuth(rng), z = zenith(rng);
    const double d[3] = {std::sin(z) * std::cos(a), std::sin(z) * std::sin(a), std::cos(z)};
    double t = 6.0 / std::hypot(d[0], d[1]);     // wall, radius 6
    if (d[2] < 0) t = std::min(t, -1.5 / d[2]);  // floor, z = -1.5
    out << t * d[0] << ' ' << t * d[1] << ' ' << t * d[2] << " 0.5\n";
  }
}

std::array<double, 2> DirectionUv(const Position& p) {
  const Direction d = DirectionOf(p[0], p[1], p[2]);
  return {d.azimuth, d.zenith};
}

// Whether two triangles in the (azimuth, zenith) plane overlap in more than an edge or a corner
// (separating axis test on the six edge normals, with a small tolerance).
bool InteriorsOverlap(const std::array<std::array<double, 2>, 3>& a,
                      const std::array<std::array<double, 2>, 3>& b) {
  for (const auto* tri : {&a, &b})
    for (int e = 0; e < 3; ++e) {
      const auto& p = (*tri)[e];
      const auto& q = (*tri)[(e + 1) % 3];
      const double nx = q[1] - p[1], ny = p[0] - q[0];
      double a_min = INFINITY, a_max = -INFINITY, b_min = INFINITY, b_max = -INFINITY;
      for (const auto& v : a) {
        a_min = std::min(a_min, nx * v[0] + ny * v[1]);
        a_max = std::max(a_max, nx * v[0] + ny * v[1]);
      }
      for (const auto& v : b) {
        b_min = std::min(b_min, nx * v[0] + ny * v[1]);
        b_max = std::max(b_max, nx * v[0] + ny * v[1]);
      }
      const double scale = std::hypot(nx, ny) * 1e-9;
      if (a_max <= b_min + scale || b_max <= a_min + scale) return false;
    }
  return true;
}

TEST(BinnedMesh, StitchedDelaunayAgreesAcrossTileBordersWithoutOverlaps) {
  testing::TempDir dir;
  const std::string cloud = dir.Sub("cloud.xyz");
  WriteRandomCloud(cloud, 40000);
  std::set<PositionTriangle> single, tiled;
  std::size_t tiled_count = 0;
  for (const std::uint32_t tile : {512u, 16u}) {  // 512: one tile
    const std::string archive = dir.Sub("a" + std::to_string(tile));
    IngestOptions options;
    options.archive = archive;
    options.files = {cloud};
    options.tile_size = tile;
    options.resolution_degrees = 0.5;
    options.progress = ProgressMode::kNone;
    options.memory_bytes = 64u << 20;
    const auto ingested = Ingest(options, nullptr);
    ASSERT_TRUE(ingested.ok()) << ingested.status().ToString();
    BuildMesh(archive);
    auto opened = OpenMesh(archive);
    ASSERT_FALSE(opened.view->scan().structured);
    if (tile == 16) {
      ASSERT_GT(opened.view->grid().tile_count(), 100u);
    }
    std::size_t count = 0;
    (tile == 16 ? tiled : single) = TriangleSet(*opened.view, &count);
    if (tile == 16) tiled_count = count;
  }
  ASSERT_GT(single.size(), 50000u);
  EXPECT_EQ(tiled.size(), tiled_count) << "a triangle is stored twice";
  // Every stitched triangle is a triangle of the one-tile (global) triangulation; only those
  // with circumcircles wider than the halo are missing, a small share.
  std::size_t foreign = 0;
  for (const auto& t : tiled)
    foreign += !single.count(t);
  EXPECT_EQ(foreign, 0u);
  EXPECT_GE(tiled.size(), single.size() * 99 / 100);
  // And directly: no two stitched triangles overlap (buckets of 0.02 rad).
  std::map<std::pair<int, int>, std::vector<std::array<std::array<double, 2>, 3>>> buckets;
  for (const auto& t : tiled) {
    std::array<std::array<double, 2>, 3> uv = {DirectionUv(t[0]), DirectionUv(t[1]),
                                               DirectionUv(t[2])};
    const int bu = static_cast<int>(std::floor((uv[0][0] + uv[1][0] + uv[2][0]) / 3 / 0.02));
    const int bv = static_cast<int>(std::floor((uv[0][1] + uv[1][1] + uv[2][1]) / 3 / 0.02));
    buckets[{bu, bv}].push_back(uv);
  }
  std::size_t overlaps = 0;
  for (const auto& [key, list] : buckets)
    for (int du = -1; du <= 1; ++du)
      for (int dv = -1; dv <= 1; ++dv) {
        const auto other = buckets.find({key.first + du, key.second + dv});
        if (other == buckets.end()) continue;
        for (const auto& a : list)
          for (const auto& b : other->second)
            if (&a != &b && InteriorsOverlap(a, b)) ++overlaps;
      }
  EXPECT_EQ(overlaps, 0u);
}

}  // namespace
}  // namespace asbuilt
