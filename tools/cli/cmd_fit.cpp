// `asbuilt fit ARCHIVE --scan ID (--seed-rect | --seed-pixel | --seed-direction) --type T`: fit a
// base surface to a seed region and grow it over the mesh (seed 000 §4.3, §5.2).
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numbers>

#include "algorithms/lattice_growth.hpp"
#include "algorithms/region_growing.hpp"
#include "engine/region_file.hpp"
#include "index/projection.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/primitive_json.hpp"

namespace asbuilt::cli {
namespace {

struct FitCliOptions {
  std::string archive, scan, seed_rect, seed_pixel, seed_direction, type = "auto",
                                                                    standard = "none";
  double radius_px = 5, radius_deg = 0.5, angle = 20, tolerance = 0;
  bool no_grow = false, json = false;
  std::string save_region, over = "mesh";
};

constexpr double kDegree = std::numbers::pi / 180;

// The seed cells the options name.
Result<std::vector<CellCoord>> SeedCells(const FitCliOptions& o, const ScanInfo& scan) {
  const int given = !o.seed_rect.empty() + !o.seed_pixel.empty() + !o.seed_direction.empty();
  if (given != 1)
    return Status::InvalidArgument(
        "give one of --seed-rect u0,v0,u1,v1, --seed-pixel U,V or --seed-direction AZ,ZEN");
  std::vector<CellCoord> cells;
  char tail = 0;
  if (!o.seed_rect.empty()) {
    long v[4];
    if (std::sscanf(o.seed_rect.c_str(), "%ld,%ld,%ld,%ld%c", &v[0], &v[1], &v[2], &v[3], &tail) !=
            4 ||
        v[0] < 0 || v[1] < 0 || v[2] <= v[0] || v[3] <= v[1] || v[2] > long{scan.columns} ||
        v[3] > long{scan.rows})
      return Status::InvalidArgument(
          "--seed-rect '" + o.seed_rect + "' is not u0,v0,u1,v1 inside the " +
          std::to_string(scan.columns) + " x " + std::to_string(scan.rows) + " grid");
    for (long c = v[0]; c < v[2]; ++c)
      for (long r = v[1]; r < v[3]; ++r)
        cells.push_back({static_cast<std::uint32_t>(c), static_cast<std::uint32_t>(r)});
    return cells;
  }
  ASBUILT_ASSIGN_OR_RETURN(const ScanLattice lattice, ScanLattice::FromScan(scan));
  CellPos centre;
  double radius_cells = o.radius_px;
  if (!o.seed_pixel.empty()) {
    if (std::sscanf(o.seed_pixel.c_str(), "%lf,%lf%c", &centre.column, &centre.row, &tail) != 2)
      return Status::InvalidArgument("--seed-pixel '" + o.seed_pixel + "' is not U,V");
  } else {
    Angles angles;
    if (std::sscanf(o.seed_direction.c_str(), "%lf,%lf%c", &angles.azimuth, &angles.zenith,
                    &tail) != 2)
      return Status::InvalidArgument("--seed-direction '" + o.seed_direction +
                                     "' is not AZ,ZEN (degrees)");
    angles.azimuth *= kDegree;
    angles.zenith *= kDegree;
    centre = lattice.CellAt(angles);
    radius_cells =
        o.radius_deg * kDegree / std::max(std::abs(scan.azimuth_step), std::abs(scan.zenith_step));
  }
  if (!lattice.Contains(centre))
    return Status::InvalidArgument("the seed lies outside the scan's grid");
  const auto r = static_cast<long>(std::ceil(radius_cells));
  for (long dc = -r; dc <= r; ++dc)
    for (long dr = -r; dr <= r; ++dr) {
      if (double(dc * dc + dr * dr) > radius_cells * radius_cells) continue;
      const auto cell = lattice.Cell(std::lround(centre.column) + dc, std::lround(centre.row) + dr);
      if (cell) cells.push_back(*cell);
    }
  return cells;
}

// `--over lattice`: the seed grown over the scan lattice with the stored normals
// (algorithms/lattice_growth.hpp, as detection grows), reported as the mesh growth is.
Result<GrowResult> GrowOverLattice(const TileStore& store, const ScanInfo& scan,
                                   const std::vector<CellCoord>& seed, const GrowOptions& grow,
                                   const CommonOptions& common) {
  if (!grow.type)
    return Status::InvalidArgument("--over lattice needs --type (auto grows over the mesh)");
  ASBUILT_ASSIGN_OR_RETURN(auto tiles, SurfaceTiles::Open(store, scan, common.memory_bytes / 2));
  LatticeGrowOptions options;
  options.angle_tolerance_degrees = grow.angle_tolerance_degrees;
  if (grow.distance_tolerance) options.distance_tolerance = *grow.distance_tolerance;
  ASBUILT_ASSIGN_OR_RETURN(
      const LatticeFit fit,
      GrowSurfaceFromSeed(*tiles, seed, *grow.type, options, grow.grow ? grow.max_vertices : 0));
  GrowResult result;
  result.seed_fit = fit.seed_fit;
  result.fit = fit.fit;
  result.refits = fit.refits;
  result.drifted = fit.drifted;
  result.distance_tolerance = fit.distance_tolerance;
  const std::uint16_t cols = tiles->grid().tile_cols();
  auto coord = [cols](std::uint32_t index) {
    return TileCoord{static_cast<std::uint16_t>(index / cols),
                     static_cast<std::uint16_t>(index % cols)};
  };
  for (const SurfacePoint& p : fit.points)
    result.vertices.push_back({coord(p.tile), p.point});
  for (std::uint32_t t : fit.tiles)
    result.tiles.push_back(coord(t));
  if (grow.snap && *grow.type == PrimitiveType::kCylinder) {
    // The snap refits on an even subset of the region (at most 20 000 points).
    std::vector<Vec3> points, normals;
    const std::size_t step = std::max<std::size_t>(1, fit.points.size() / 20000);
    for (std::size_t i = 0; i < fit.points.size(); i += step) {
      ASBUILT_ASSIGN_OR_RETURN(const auto tile, tiles->Tile(fit.points[i].tile));
      const auto& n = tile->normals[fit.points[i].point];
      points.push_back(tile->positions[fit.points[i].point]);
      normals.push_back({n[0], n[1], n[2]});
    }
    ASBUILT_ASSIGN_OR_RETURN(result.snapped, FitSnappedCylinder(points, normals, *grow.snap));
  }
  return result;
}

Status RunFit(const FitCliOptions& o, const CommonOptions& common) {
  GrowOptions grow;
  if (o.type != "auto") {
    ASBUILT_ASSIGN_OR_RETURN(grow.type, ParsePrimitiveType(o.type));
  }
  if (o.standard != "none") {
    SnapOptions snap;
    ASBUILT_ASSIGN_OR_RETURN(snap.family, ParsePipeFamily(o.standard));
    grow.snap = snap;
  }
  grow.grow = !o.no_grow;
  grow.angle_tolerance_degrees = o.angle;
  if (o.tolerance > 0) grow.distance_tolerance = o.tolerance;
  StoreOptions store_options;
  store_options.read_only = true;
  ASBUILT_ASSIGN_OR_RETURN(auto store, OpenArchive(o.archive, store_options));
  ASBUILT_ASSIGN_OR_RETURN(auto scans, ReadScans(*store));
  ASBUILT_ASSIGN_OR_RETURN(const ScanInfo scan, FindScan(scans, o.scan));
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<CellCoord> seed, SeedCells(o, scan));
  GrowResult grown;
  if (o.over == "lattice") {
    ASBUILT_ASSIGN_OR_RETURN(grown, GrowOverLattice(*store, scan, seed, grow, common));
  } else {
    ASBUILT_ASSIGN_OR_RETURN(auto view,
                             MeshView::Open(*store, scan, "mesh", common.memory_bytes / 2));
    ASBUILT_ASSIGN_OR_RETURN(grown, GrowRegion(*view, seed, grow));
  }
  if (!o.save_region.empty())
    ASBUILT_RETURN_IF_ERROR(WriteRegionFile(o.save_region, {scan.id, grown.vertices}));
  const FitResult& final_fit =
      grown.snapped && grown.snapped->snapped ? *grown.snapped->snapped : grown.fit;
  nlohmann::json j = FitJson(final_fit);
  j["scan"] = scan.id;
  j["frame"] = "scanner";
  j["seed_cells"] = seed.size();
  j["vertices"] = grown.vertices.size();
  j["tiles_loaded"] = grown.tiles.size();
  j["refits"] = grown.refits;
  j["distance_tolerance"] = grown.distance_tolerance;
  j["seed_fit"] = FitJson(grown.seed_fit);
  if (grown.snapped && grown.snapped->standard) {
    j["standard"] = {{"name", grown.snapped->standard->name},
                     {"standard", grown.snapped->standard->standard},
                     {"outer_diameter", grown.snapped->standard->outer_diameter},
                     {"wall_thickness", grown.snapped->standard->wall_thickness}};
    j["free"] = FitJson(grown.snapped->free);
  }
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else if (!common.quiet) {
    std::printf(
        "%s over %zu vertices (seed %zu cells, %zu tiles loaded, %d refits): rms %.2f mm, "
        "%llu inliers\n",
        std::string(PrimitiveTypeName(final_fit.primitive.type)).c_str(), grown.vertices.size(),
        seed.size(), grown.tiles.size(), grown.refits, final_fit.rms * 1000,
        static_cast<unsigned long long>(final_fit.inliers));
    std::printf("%s\n", FitJson(final_fit).dump().c_str());
    if (j.contains("standard"))
      std::printf("standard: %s %s, outer diameter %.1f mm (free fit %.1f mm)\n",
                  grown.snapped->standard->standard.c_str(), grown.snapped->standard->name.c_str(),
                  grown.snapped->standard->outer_diameter * 1000,
                  grown.snapped->free.primitive.radius * 2000);
  }
  return Status::Ok();
}

}  // namespace

void AddFitCommand(CLI::App& app, Invocation& invocation) {
  auto options = std::make_shared<FitCliOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "fit",
      "Fit a base surface to a seed region and grow it over the mesh (needs 'asbuilt mesh')",
      [options, &invocation]() -> Status { return RunFit(*options, invocation.common); });
  command->add_option("archive", options->archive, "Archive directory")->required();
  command->add_option("--scan", options->scan, "Scan id or name")->required();
  command->add_option("--seed-rect", options->seed_rect,
                      "u0,v0,u1,v1: grid cells [u0,u1) x [v0,v1)");
  command->add_option("--seed-pixel", options->seed_pixel, "U,V: a cell of the scan image");
  command->add_option("--radius", options->radius_px, "Seed radius around --seed-pixel, cells")
      ->capture_default_str();
  command->add_option("--seed-direction", options->seed_direction,
                      "AZ,ZEN: a direction in degrees in the scanner frame (as pick takes it)");
  command->add_option("--radius-deg", options->radius_deg, "Seed radius around --seed-direction")
      ->capture_default_str();
  command->add_option("--type", options->type, "auto, plane, cylinder, cone, sphere or torus")
      ->capture_default_str();
  command
      ->add_option("--standard", options->standard,
                   "Snap a cylinder to a standard pipe size: ansi, jis or none")
      ->capture_default_str();
  command->add_option("--angle", options->angle, "Normal-angle tolerance of growth, degrees")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 90.0));
  command->add_option("--tolerance", options->tolerance,
                      "Distance tolerance of growth, metres (default: from the seed fit)");
  command->add_flag("--no-grow", options->no_grow, "Fit the seed only");
  command->add_option("--save-region", options->save_region,
                      "Write the region's vertices (for export-mesh --region)");
  command->add_flag("--json", options->json, "Print the result as JSON");
  command
      ->add_option("--over", options->over,
                   "Grow over the mesh (one-ring normals) or the lattice (the 'normals' layer, "
                   "as detection grows; needs --type)")
      ->capture_default_str()
      ->check(CLI::IsMember({"mesh", "lattice"}));
}

}  // namespace asbuilt::cli
