#include "tools/studio/studio_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "engine/api/render_calls.hpp"
#include "engine/mesh/mesh_export.hpp"

namespace asbuilt::studio {
namespace {

// The default and the most triangles of one block (a grid tile of 64² cells holds ~8 k).
constexpr std::uint64_t kDefaultTriangles = 400000, kMostTriangles = 4000000;

Result<std::string> Param(const ApiRequest& r, const std::string& key) {
  const auto it = r.query.find(key);
  if (it == r.query.end() || it->second.empty())
    return Status::InvalidArgument("parameter " + key + " is missing");
  return it->second;
}

Result<std::uint64_t> Whole(const std::string& key, const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !(v >= 0) || v != std::floor(v) || v > 4e9)
    return Status::InvalidArgument("parameter " + key + ": '" + text + "' is not a whole number");
  return static_cast<std::uint64_t>(v);
}

Result<CellRect> Rect(const ApiRequest& r, const ScanInfo& scan) {
  ASBUILT_ASSIGN_OR_RETURN(const std::string text, Param(r, "rect"));
  std::uint64_t v[4];
  std::size_t at = 0;
  for (int i = 0; i < 4; ++i) {
    const std::size_t comma = i < 3 ? text.find(',', at) : text.size();
    if (comma == std::string::npos)
      return Status::InvalidArgument("parameter rect: '" + text + "' is not u0,v0,u1,v1");
    ASBUILT_ASSIGN_OR_RETURN(v[i], Whole("rect", text.substr(at, comma - at)));
    at = comma + 1;
  }
  if (v[2] <= v[0] || v[3] <= v[1] || v[2] > scan.columns || v[3] > scan.rows)
    return Status::InvalidArgument(
        "parameter rect: '" + text +
        "' is not u0,v0,u1,v1 with 0 <= u0 < u1 <= " + std::to_string(scan.columns) +
        " and 0 <= v0 < v1 <= " + std::to_string(scan.rows) + " (grid cells)");
  return CellRect{static_cast<std::uint32_t>(v[0]), static_cast<std::uint32_t>(v[1]),
                  static_cast<std::uint32_t>(v[2]), static_cast<std::uint32_t>(v[3])};
}

}  // namespace

Result<ApiAnswer> MeshCall(const FederatedArchive& archive, const StudioApiOptions& options,
                           const ApiRequest& r, bool& too_large) {
  too_large = false;
  ASBUILT_ASSIGN_OR_RETURN(const std::string scan_name, Param(r, "scan"));
  ASBUILT_ASSIGN_OR_RETURN(const FederatedArchive::Located found, archive.FindScan(scan_name));
  const ScanInfo& scan = found.scan;
  MeshRegion region;
  ASBUILT_ASSIGN_OR_RETURN(region.rect, Rect(r, scan));
  std::uint64_t most = kDefaultTriangles;
  if (const auto it = r.query.find("max_triangles"); it != r.query.end()) {
    ASBUILT_ASSIGN_OR_RETURN(most, Whole("max_triangles", it->second));
    if (most < 1 || most > kMostTriangles)
      return Status::InvalidArgument("parameter max_triangles: 1.." +
                                     std::to_string(kMostTriangles));
  }
  constexpr std::uint64_t kHeader = 40, kVertex = 13, kTriangle = 12;
  // A grid mesh has at most one vertex per cell and about two triangles per vertex.
  if (kHeader + most * (kTriangle + kVertex) > options.budget.max_result_bytes) {
    too_large = true;
    return Status::InvalidArgument(std::to_string(most) +
                                   " triangles may be over the per-call limit; ask for fewer");
  }
  const auto layer = r.query.count("layer") ? r.query.at("layer") : std::string("mesh");
  ASBUILT_ASSIGN_OR_RETURN(
      auto view, MeshView::Open(*found.store, scan, layer, options.budget.memory_bytes / 2));
  auto mesh = CollectMesh(*view, region, CoordinateFrame::kWorld, most);
  if (!mesh.ok()) {
    too_large = mesh.status().code() == StatusCode::kInvalidArgument;
    return mesh.status();
  }
  const std::uint64_t nv = mesh->vertices.size(), nt = mesh->triangles.size();
  std::array<double, 3> lo{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (const auto& p : mesh->vertices)
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  const double origin[3] = {nv ? (lo[0] + hi[0]) / 2 : 0, nv ? (lo[1] + hi[1]) / 2 : 0,
                            nv ? (lo[2] + hi[2]) / 2 : 0};
  std::string bytes(kHeader + nv * kVertex + nt * kTriangle, '\0');
  const std::uint32_t head[4] = {0x534d5341u /* "ASMS" */, static_cast<std::uint32_t>(nv),
                                 static_cast<std::uint32_t>(nt), 0u};
  std::memcpy(bytes.data(), head, sizeof head);
  std::memcpy(bytes.data() + 16, origin, 24);
  for (std::uint64_t i = 0; i < nv; ++i) {
    const float xyz[3] = {static_cast<float>(mesh->vertices[i][0] - origin[0]),
                          static_cast<float>(mesh->vertices[i][1] - origin[1]),
                          static_cast<float>(mesh->vertices[i][2] - origin[2])};
    std::memcpy(bytes.data() + kHeader + i * 12, xyz, 12);
    bytes[kHeader + nv * 12 + i] = static_cast<char>(
        static_cast<std::uint8_t>(std::lround(255 * std::clamp(mesh->intensity[i], 0.0f, 1.0f))));
  }
  std::memcpy(bytes.data() + kHeader + nv * kVertex, mesh->triangles.data(), nt * kTriangle);
  return ApiAnswer{200, "application/octet-stream", std::move(bytes)};
}

}  // namespace asbuilt::studio
