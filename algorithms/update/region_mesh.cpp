#include "algorithms/update/region_mesh.hpp"

#include <cmath>
#include <map>
#include <string>

#include "algorithms/update/mesh_measures.hpp"

namespace asbuilt {

Result<std::vector<RegionPatch>> ExtractRegionMesh(const SectorMesh& sector,
                                                   const std::vector<std::uint32_t>& region) {
  if (region.size() != sector.size())
    return Status::InvalidArgument("region ids for " + std::to_string(region.size()) +
                                   " vertices, the sector has " + std::to_string(sector.size()));
  std::map<std::uint32_t, RegionPatch> patches;
  std::map<std::uint32_t, double> sum;
  for (std::uint32_t v = 0; v < region.size(); ++v) {
    if (region[v] == 0) continue;
    RegionPatch& p = patches[region[v]];
    p.id = region[v];
    p.scan = sector.scan[v];
    ++p.vertices;
    sum[region[v]] += sector.k[v];
    if (std::abs(sector.k[v]) > std::abs(p.peak_k)) p.peak_k = sector.k[v];
  }
  if (patches.empty()) return Status::BadInput("the segmentation holds no region");
  // Output vertex numbers per region, assigned as triangles reach them.
  std::vector<std::uint32_t> number(sector.size(), UINT32_MAX);
  for (const auto& t : sector.mesh.triangles) {
    const std::uint32_t id = region[t[0]];
    if (id == 0 || region[t[1]] != id || region[t[2]] != id) continue;
    RegionPatch& p = patches[id];
    std::array<std::uint32_t, 3> out{};
    for (int c = 0; c < 3; ++c) {
      if (number[t[c]] == UINT32_MAX) {
        number[t[c]] = static_cast<std::uint32_t>(p.mesh.vertices.size());
        p.mesh.vertices.push_back(sector.mesh.vertices[t[c]]);
      }
      out[c] = number[t[c]];
    }
    p.mesh.triangles.push_back(out);
  }
  std::vector<RegionPatch> result;
  for (auto& [id, p] : patches) {
    if (p.mesh.triangles.empty())
      return Status::BadInput("region " + std::to_string(id) + " (" + std::to_string(p.vertices) +
                              " vertices) spans no triangle of the sector mesh");
    p.mean_k = sum[id] / static_cast<double>(p.vertices);
    p.side = p.mean_k < 0 ? RegionSide::kRemoved : RegionSide::kAdded;
    p.area = SurfaceArea(p.mesh);
    result.push_back(std::move(p));
  }
  return result;
}

}  // namespace asbuilt
