#include "tools/cli/segment_options.hpp"

#include <array>
#include <cstdio>

namespace asbuilt::cli {
namespace {

Result<std::array<long, 4>> ParseInts(const std::string& text, int count, const char* flag) {
  std::array<long, 4> v{};
  char tail = 0;
  const int read = count == 2 ? std::sscanf(text.c_str(), "%ld,%ld%c", &v[0], &v[1], &tail)
                              : std::sscanf(text.c_str(), "%ld,%ld,%ld,%ld%c", &v[0], &v[1], &v[2],
                                            &v[3], &tail);
  if (read != count)
    return Status::InvalidArgument(std::string(flag) + " '" + text + "' is not " +
                                   (count == 2 ? "U,V" : "U0,V0,U1,V1") + " (grid cells)");
  return v;
}

// A rectangle of cells inside the scan's grid, from U0,V0,U1,V1 or a pixel U,V.
Result<CellRect> ParseCellsImpl(const std::string& text, bool pixel, const ScanInfo& scan,
                                const char* flag) {
  ASBUILT_ASSIGN_OR_RETURN(const auto v, ParseInts(text, pixel ? 2 : 4, flag));
  const long u0 = v[0], v0 = v[1], u1 = pixel ? v[0] + 1 : v[2], v1 = pixel ? v[1] + 1 : v[3];
  if (u0 < 0 || v0 < 0 || u1 <= u0 || v1 <= v0 || u1 > long{scan.columns} || v1 > long{scan.rows})
    return Status::InvalidArgument(std::string(flag) + " '" + text + "' lies outside scan " +
                                   scan.name + "'s " + std::to_string(scan.columns) + " × " +
                                   std::to_string(scan.rows) + " cells");
  return CellRect{static_cast<std::uint32_t>(u0), static_cast<std::uint32_t>(v0),
                  static_cast<std::uint32_t>(u1), static_cast<std::uint32_t>(v1)};
}

}  // namespace

Result<SectorMeshOptions> SectorOptions(const SegmentOptions& o, const ScanInfo& first) {
  SectorMeshOptions sector;
  if (!o.rect.empty()) {
    ASBUILT_ASSIGN_OR_RETURN(sector.rect, ParseCellsImpl(o.rect, false, first, "--rect"));
  }
  if (!o.bbox.empty()) {
    std::array<double, 6> b{};
    char tail = 0;
    if (std::sscanf(o.bbox.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf%c", &b[0], &b[1], &b[2], &b[3], &b[4],
                    &b[5], &tail) != 6 ||
        !(b[0] <= b[3] && b[1] <= b[4] && b[2] <= b[5]))
      return Status::InvalidArgument("--bbox '" + o.bbox +
                                     "' is not xmin,ymin,zmin,xmax,ymax,zmax (world, metres)");
    sector.box = b;
  }
  return sector;
}

void AddSegmentOptions(CLI::App* command, SegmentOptions& o) {
  command->add_option("--seed-pixel", o.seed_pixels,
                      "Start a contour at grid cell U,V of the first scan (repeatable)");
  command->add_option("--box", o.boxes,
                      "Start a contour from the cells U0,V0,U1,V1 of the first scan (repeatable)");
  command->add_option("--threshold", o.threshold,
                      "Start a contour from every connected set of |K| > K metres; the "
                      "threshold method's cut (default: where f_ex = 0.5, 0.546 × --band)");
  command->add_option("--method", o.method, "contour (default) or threshold (the baseline)");
  command->add_option("--band", o.band,
                      "The band of K that is error, not change, metres: it maps onto f_ex "
                      "0..0.86 (seed 001 §4.5; default 0.1)");
  command->add_option("--rect", o.rect, "The sector: cells u0,v0,u1,v1 of each scan");
  command->add_option("--bbox", o.bbox,
                      "The sector: a world box xmin,ymin,zmin,xmax,ymax,zmax (metres)");
  command->add_option("--min-vertices", o.min_vertices,
                      "Threshold components smaller than this are dropped (default 20)");
  command->add_option("--max-iterations", o.max_iterations, "Contour steps at most (default 1000)");
}

Result<SegmentRequest> MakeSegmentRequest(const SegmentOptions& o, const ScanInfo& first) {
  if (o.method != "contour" && o.method != "threshold")
    return Status::InvalidArgument("--method '" + o.method + "' is not contour or threshold");
  if (!(o.band > 0)) return Status::InvalidArgument("--band must be > 0 metres");
  SegmentRequest request;
  request.method = o.method == "threshold" ? SegmentMethod::kThreshold : SegmentMethod::kContour;
  request.seed_scan = first.id;
  for (const std::string& pixel : o.seed_pixels) {
    ASBUILT_ASSIGN_OR_RETURN(request.seed_cells.emplace_back(),
                             ParseCellsImpl(pixel, true, first, "--seed-pixel"));
    request.seed_names.push_back("--seed-pixel " + pixel);
  }
  for (const std::string& box : o.boxes) {
    ASBUILT_ASSIGN_OR_RETURN(request.seed_cells.emplace_back(),
                             ParseCellsImpl(box, false, first, "--box"));
    request.seed_names.push_back("--box " + box);
  }
  request.contour.band = o.band;
  request.contour.max_iterations = o.max_iterations;
  // Without --threshold the baseline cuts where the contour's force is half: f_ex = 0.5.
  request.threshold = o.threshold.value_or(DefaultThreshold(request.contour));
  if (o.threshold) request.seed_threshold = *o.threshold;
  request.min_vertices = o.min_vertices;
  return request;
}

}  // namespace asbuilt::cli
