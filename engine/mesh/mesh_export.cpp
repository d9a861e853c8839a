#include "engine/mesh/mesh_export.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>

#include "engine/points/point_query.hpp"
#include "storage/archive_meta.hpp"

namespace asbuilt {
namespace {

using Corners = std::array<VertexHandle, 3>;

// The triangles of a region, pass after pass in the same order.
class Selection {
 public:
  Selection(MeshView& view, const MeshRegion& region, CoordinateFrame frame)
      : view_(view), region_(region), frame_(frame) {}

  Status Init() {
    const CellRect whole{0, 0, view_.grid().columns(), view_.grid().rows()};
    CellRect rect = region_.rect.value_or(whole);
    if (region_.vertices) {
      // Owners lie in the cell rectangle around the set (and the column left of it).
      keys_.clear();
      CellRect bounds{view_.grid().columns(), view_.grid().rows(), 0, 0};
      for (const VertexHandle& v : *region_.vertices) {
        ASBUILT_ASSIGN_OR_RETURN(const CellCoord cell, view_.CellOf(v));
        bounds.column0 = std::min(bounds.column0, cell.column);
        bounds.row0 = std::min(bounds.row0, cell.row);
        bounds.column1 = std::max(bounds.column1, cell.column + 1);
        bounds.row1 = std::max(bounds.row1, cell.row + 1);
        keys_.push_back(v.Key());
      }
      std::sort(keys_.begin(), keys_.end());
      if (region_.vertices->empty()) return Status::InvalidArgument("the region holds no vertices");
      rect = bounds;
    }
    if (rect.column0 >= rect.column1 || rect.row0 >= rect.row1)
      return Status::InvalidArgument(
          "the rectangle " + std::to_string(rect.column0) + "," + std::to_string(rect.row0) + "," +
          std::to_string(rect.column1) + "," + std::to_string(rect.row1) + " holds no cells");
    ASBUILT_ASSIGN_OR_RETURN(owners_, view_.OwnerTiles(rect));
    if (region_.box) PruneToBox();
    return Status::Ok();
  }
  std::size_t owner_count() const { return owners_.size(); }

  std::array<double, 3> ToFrame(const std::array<double, 3>& p) const {
    if (frame_ == CoordinateFrame::kScanner) return p;
    const auto& m = view_.scan().pose;
    return {m[0] * p[0] + m[1] * p[1] + m[2] * p[2] + m[3],
            m[4] * p[0] + m[5] * p[1] + m[6] * p[2] + m[7],
            m[8] * p[0] + m[9] * p[1] + m[10] * p[2] + m[11]};
  }

  Status ForEach(const std::function<Status(const Corners&)>& visit, ProgressReporter* progress) {
    std::vector<TriangleHandle> owned;
    Corners corners;
    std::array<CellCoord, 3> cells;
    for (const TileCoord owner : owners_) {
      owned.clear();
      ASBUILT_RETURN_IF_ERROR(view_.OwnedTriangles(owner, owned));
      for (const TriangleHandle& t : owned) {
        ASBUILT_RETURN_IF_ERROR(view_.CornersWithCells(t, corners, cells));
        if (region_.rect && !(region_.rect->Contains(cells[0]) &&
                              region_.rect->Contains(cells[1]) && region_.rect->Contains(cells[2])))
          continue;
        if (region_.vertices && !(InSet(corners[0]) && InSet(corners[1]) && InSet(corners[2])))
          continue;
        if (region_.box) {
          bool inside = true;
          for (int k = 0; k < 3 && inside; ++k) {
            ASBUILT_ASSIGN_OR_RETURN(const auto p, view_.Position(corners[k]));
            const auto q = ToFrame(p);
            const auto& b = *region_.box;
            for (int a = 0; a < 3; ++a)
              inside = inside && q[a] >= b[a] && q[a] <= b[3 + a];
          }
          if (!inside) continue;
        }
        ASBUILT_RETURN_IF_ERROR(visit(corners));
      }
      if (progress) progress->Advance(1, owned.size());
    }
    return Status::Ok();
  }

 private:
  // A triangle is owned by a tile holding one of its corners (storage/mesh_tile.hpp), and a
  // corner inside the box lies in a tile near it (TilesNearBox): only those tiles can own a
  // triangle with all three corners inside, so the others are never decoded.
  void PruneToBox() {
    ScanInfo scan = view_.scan();
    if (frame_ == CoordinateFrame::kScanner)
      scan.pose = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    const auto& b = *region_.box;
    const BoxTiles near =
        TilesNearBox(scan, view_.grid(), {{b[0], b[1], b[2]}, {b[3], b[4], b[5]}});
    std::erase_if(owners_, [&](const TileCoord tile) { return !near.Contains(tile); });
  }

  MeshView& view_;
  const MeshRegion& region_;
  CoordinateFrame frame_;
  bool InSet(const VertexHandle& v) const {
    return std::binary_search(keys_.begin(), keys_.end(), v.Key());
  }
  std::vector<TileCoord> owners_;
  std::vector<std::uint64_t> keys_;  // the vertex set's keys, sorted
};

// Output numbers of the vertices in use: one bit per cell of each tile touched, and the count of
// set bits before each 64-bit word, so a number costs a popcount, not a map entry.
class VertexNumbering {
 public:
  explicit VertexNumbering(const TileGrid& grid) : grid_(grid), tiles_(grid.tile_count()) {}

  // A vertex id is its point's index in the tile: one per cell on a lattice, but a binned cloud
  // keeps every point of a cell, so a tile can hold more vertices than cells and the bits grow.
  void Mark(const VertexHandle& v) {
    Use& use = tiles_[Index(v.tile)];
    const std::size_t words = std::max<std::size_t>(
        v.id / 64 + 1, (std::size_t{grid_.TileWidth(v.tile)} * grid_.TileHeight(v.tile) + 63) / 64);
    if (use.bits.size() < words) use.bits.resize(words, 0);
    use.bits[v.id / 64] |= std::uint64_t{1} << (v.id % 64);
  }
  // After the last Mark(): assigns numbers in tile order; returns the number of vertices.
  std::uint64_t Finish() {
    std::uint64_t next = 0;
    for (Use& use : tiles_) {
      use.base = next;
      use.before.resize(use.bits.size());
      std::uint32_t count = 0;
      for (std::size_t w = 0; w < use.bits.size(); ++w) {
        use.before[w] = count;
        count += static_cast<std::uint32_t>(std::popcount(use.bits[w]));
      }
      next += count;
    }
    return next;
  }
  std::uint64_t Number(const VertexHandle& v) const {
    const Use& use = tiles_[Index(v.tile)];
    const std::uint64_t word = use.bits[v.id / 64];
    const std::uint64_t below = word & ((std::uint64_t{1} << (v.id % 64)) - 1);
    return use.base + use.before[v.id / 64] + static_cast<std::uint64_t>(std::popcount(below));
  }
  // Every vertex in use, in number order.
  Status ForEachUsed(const std::function<Status(const VertexHandle&)>& visit) const {
    for (std::uint32_t t = 0; t < tiles_.size(); ++t) {
      const TileCoord tile{static_cast<std::uint16_t>(t / grid_.tile_cols()),
                           static_cast<std::uint16_t>(t % grid_.tile_cols())};
      const Use& use = tiles_[t];
      for (std::size_t w = 0; w < use.bits.size(); ++w)
        for (std::uint64_t bits = use.bits[w]; bits != 0; bits &= bits - 1)
          ASBUILT_RETURN_IF_ERROR(
              visit({tile, static_cast<std::uint32_t>(w * 64 + std::countr_zero(bits))}));
    }
    return Status::Ok();
  }

 private:
  struct Use {
    std::vector<std::uint64_t> bits;
    std::vector<std::uint32_t> before;
    std::uint64_t base = 0;
  };
  std::size_t Index(TileCoord tile) const {
    return std::size_t{tile.row} * grid_.tile_cols() + tile.col;
  }
  const TileGrid& grid_;
  std::vector<Use> tiles_;
};

// Where vertices and faces go.
class MeshSink {
 public:
  virtual ~MeshSink() = default;
  virtual Status Begin(std::uint64_t vertices, std::uint64_t triangles) = 0;
  virtual Status Vertex(const VertexHandle& v, const std::array<double, 3>& p, float intensity) = 0;
  virtual Status Face(std::uint64_t a, std::uint64_t b, std::uint64_t c) = 0;
};

class MemorySink final : public MeshSink {
 public:
  explicit MemorySink(StitchedMesh& mesh) : mesh_(mesh) {}
  Status Begin(std::uint64_t vertices, std::uint64_t triangles) override {
    mesh_.vertices.reserve(vertices);
    mesh_.intensity.reserve(vertices);
    mesh_.handles.reserve(vertices);
    mesh_.triangles.reserve(triangles);
    return Status::Ok();
  }
  Status Vertex(const VertexHandle& v, const std::array<double, 3>& p, float intensity) override {
    mesh_.vertices.push_back(p);
    mesh_.intensity.push_back(intensity);
    mesh_.handles.push_back(v);
    return Status::Ok();
  }
  Status Face(std::uint64_t a, std::uint64_t b, std::uint64_t c) override {
    mesh_.triangles.push_back({static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b),
                               static_cast<std::uint32_t>(c)});
    return Status::Ok();
  }

 private:
  StitchedMesh& mesh_;
};

// Writes the mesh through the format's one writer.
class FileSink final : public MeshSink {
 public:
  explicit FileSink(MeshFileWriter& writer) : writer_(writer) {}
  Status Begin(std::uint64_t vertices, std::uint64_t triangles) override {
    return writer_.Begin(vertices, triangles);
  }
  Status Vertex(const VertexHandle&, const std::array<double, 3>& p, float intensity) override {
    return writer_.Vertex(p, intensity);
  }
  Status Face(std::uint64_t a, std::uint64_t b, std::uint64_t c) override {
    return writer_.Face(a, b, c);
  }

 private:
  MeshFileWriter& writer_;
};

// The three passes into `sink`.
Result<MeshExportReport> Export(MeshView& view, const MeshRegion& region, CoordinateFrame frame,
                                MeshSink& sink, std::uint64_t max_triangles,
                                ProgressReporter* progress) {
  Selection selection(view, region, frame);
  ASBUILT_RETURN_IF_ERROR(selection.Init());
  VertexNumbering numbering(view.grid());
  MeshExportReport report;
  ASBUILT_RETURN_IF_ERROR(selection.ForEach(
      [&](const Corners& c) {
        if (++report.triangles > max_triangles)
          return Status::InvalidArgument("the region holds more than " +
                                         std::to_string(max_triangles) + " triangles");
        for (const VertexHandle& v : c)
          numbering.Mark(v);
        return Status::Ok();
      },
      progress));
  report.vertices = numbering.Finish();
  ASBUILT_RETURN_IF_ERROR(sink.Begin(report.vertices, report.triangles));
  ASBUILT_RETURN_IF_ERROR(numbering.ForEachUsed([&](const VertexHandle& v) -> Status {
    ASBUILT_ASSIGN_OR_RETURN(const auto p, view.Position(v));
    ASBUILT_ASSIGN_OR_RETURN(const float intensity, view.Intensity(v));
    return sink.Vertex(v, selection.ToFrame(p), intensity);
  }));
  if (progress) progress->Advance(selection.owner_count(), 0);
  ASBUILT_RETURN_IF_ERROR(selection.ForEach(
      [&](const Corners& c) {
        return sink.Face(numbering.Number(c[0]), numbering.Number(c[1]), numbering.Number(c[2]));
      },
      progress));
  return report;
}

}  // namespace

Result<StitchedMesh> CollectMesh(MeshView& view, const MeshRegion& region, CoordinateFrame frame,
                                 std::uint64_t max_triangles) {
  StitchedMesh mesh;
  MemorySink sink(mesh);
  ASBUILT_RETURN_IF_ERROR(Export(view, region, frame, sink, max_triangles, nullptr).status());
  return mesh;
}

Result<MeshExportReport> ExportMesh(MeshView& view, const MeshRegion& region, CoordinateFrame frame,
                                    MeshFileFormat format, const std::string& output,
                                    ProgressReporter* progress) {
  ASBUILT_ASSIGN_OR_RETURN(const std::unique_ptr<OutputFile> out, OutputFile::Open(output));
  // Text coordinates carry one decimal more than the archive's quantum needs.
  const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(view.quantum())))) + 1;
  MeshFileWriter writer(*out, format,
                        "asbuilt mesh of scan " + view.scan().name + " (" +
                            (frame == CoordinateFrame::kWorld ? "world" : "scanner") + " frame)",
                        decimals);
  FileSink sink(writer);
  auto report = Export(view, region, frame, sink, UINT64_MAX, progress);
  if (!report.ok()) return report.status().WithContext(output);
  ASBUILT_RETURN_IF_ERROR(out->Commit());
  report->bytes = out->bytes();
  return report;
}

}  // namespace asbuilt
