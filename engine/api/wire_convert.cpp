#include "engine/api/wire_convert.hpp"

#include <capnp/any.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <numbers>
#include <type_traits>

#include "index/tile_grid.hpp"

namespace asbuilt::api {
namespace {

constexpr double kRadian = std::numbers::pi / 180;

void FillVec(const Vec3& v, wire::Vec3::Builder out) {
  out.setX(v[0]);
  out.setY(v[1]);
  out.setZ(v[2]);
}

Vec3 ReadVec(wire::Vec3::Reader v) {
  return {v.getX(), v.getY(), v.getZ()};
}

void FillBox(const std::array<double, 6>& box, wire::Box::Builder out) {
  FillVec({box[0], box[1], box[2]}, out.initMin());
  FillVec({box[3], box[4], box[5]}, out.initMax());
}

capnp::Data::Reader Bytes(const std::vector<std::uint8_t>& bytes) {
  return {bytes.data(), bytes.size()};
}

// A freshly initialised primitive list is its elements, little-endian, in the builder's own
// memory: one copy instead of a loop of set() (decoded tiles are most of what a server sends).
template <typename T, typename List>
void FillList(const std::vector<T>& values, List list) {
  static_assert(std::endian::native == std::endian::little);
  const auto bytes = capnp::AnyList::Reader(list.asReader()).getRawBytes();
  if (!values.empty() && bytes.size() == values.size() * sizeof(T)) {
    std::memcpy(const_cast<kj::byte*>(bytes.begin()), values.data(), bytes.size());
    return;
  }
  for (unsigned i = 0; i < values.size(); ++i)
    list.set(i, values[i]);
}

bool Finite(double v) {
  return std::isfinite(v);
}

Status Field(const char* name, const std::string& problem) {
  return Status::InvalidArgument(std::string(name) + ": " + problem);
}

Result<ImageKind> ReadKind(wire::ImageKind kind) {
  switch (kind) {
    case wire::ImageKind::REFLECTANCE:
      return ImageKind::kReflectance;
    case wire::ImageKind::RANGE:
      return ImageKind::kRange;
    case wire::ImageKind::NORMALS:
      return ImageKind::kNormals;
    case wire::ImageKind::CONFIDENCE:
      return ImageKind::kConfidence;
    case wire::ImageKind::COLOUR:
      return ImageKind::kColour;
    case wire::ImageKind::LABELS:
      return ImageKind::kLabels;
    case wire::ImageKind::DISTANCE:
      return ImageKind::kDistance;
    case wire::ImageKind::REGIONS:
      return ImageKind::kRegions;
  }
  return Field("kind", "unknown image kind " + std::to_string(static_cast<int>(kind)));
}

Result<Sampling> ReadSampling(wire::Sampling sampling) {
  switch (sampling) {
    case wire::Sampling::NEAREST:
      return Sampling::kNearest;
    case wire::Sampling::BILINEAR:
      return Sampling::kBilinear;
  }
  return Field("sampling", "unknown sampling " + std::to_string(static_cast<int>(sampling)));
}

Result<Percentiles> ReadPercentiles(wire::Percentiles::Reader p) {
  if (!(p.getLow() >= 0 && p.getLow() < p.getHigh() && p.getHigh() <= 100))
    return Field("percentiles", "need 0 <= low < high <= 100");
  return Percentiles{p.getLow(), p.getHigh()};
}

Result<std::string> ReadText(capnp::Text::Reader text, const char* name, std::size_t max_bytes) {
  if (text.size() > max_bytes)
    return Field(name, "longer than " + std::to_string(max_bytes) + " bytes");
  return std::string(text.cStr(), text.size());
}

constexpr std::size_t kMaxNameBytes = 4096;

}  // namespace

// ------------------------------------------------------------------ answers

void FillScan(const ScanInfo& scan, wire::ScanInfo::Builder out) {
  out.setId(scan.id);
  out.setName(scan.name);
  out.setSource(scan.source);
  out.setColumns(scan.columns);
  out.setRows(scan.rows);
  out.setTileSize(scan.tile_size);
  if (auto grid = TileGrid::Create(scan.columns, scan.rows, scan.tile_size, scan.azimuth_wraps);
      grid.ok()) {
    out.setTileRows(grid->tile_rows());
    out.setTileCols(grid->tile_cols());
  }
  out.setAzimuthWraps(scan.azimuth_wraps);
  out.setStructured(scan.structured);
  out.setHasColour(scan.has_colour);
  auto pose = out.initPose(16);
  for (unsigned i = 0; i < 16; ++i)
    pose.set(i, scan.pose[i]);
  out.setAzimuthStart(scan.azimuth_start);
  out.setAzimuthStep(scan.azimuth_step);
  out.setZenithStart(scan.zenith_start);
  out.setZenithStep(scan.zenith_step);
  out.setPoints(scan.stats.points);
  out.setNoReturn(scan.stats.no_return);
  out.setDroppedCollisions(scan.stats.dropped_collisions);
  out.setStacked(scan.stats.stacked);
  out.setRecords(scan.stats.records);
  auto invalid = out.initInvalid(static_cast<unsigned>(scan.stats.invalid.size()));
  for (unsigned i = 0; i < invalid.size(); ++i) {
    invalid[i].setReason(scan.stats.invalid[i].reason);
    invalid[i].setCount(scan.stats.invalid[i].count);
  }
  out.setHasBbox(scan.stats.has_bbox);
  FillBox(scan.stats.bbox_scanner, out.initBboxScanner());
  FillBox(scan.stats.bbox_world, out.initBboxWorld());
  out.setIntensityMin(scan.stats.intensity_min);
  out.setIntensityMax(scan.stats.intensity_max);
  auto attributes = out.initAttributes(static_cast<unsigned>(scan.attributes.size()));
  for (unsigned i = 0; i < attributes.size(); ++i) {
    const ScanAttribute& a = scan.attributes[i];
    attributes[i].setName(a.name);
    attributes[i].setType(static_cast<wire::ChannelType>(a.type));
    attributes[i].setComponents(a.components);
    attributes[i].setSource(a.source);
  }
}

void FillLayer(const LayerInfo& layer, wire::LayerInfo::Builder out) {
  out.setId(layer.id);
  out.setName(layer.name);
  out.setKind(layer.kind == LayerKind::kPoints ? wire::LayerKind::POINTS
              : layer.kind == LayerKind::kMesh ? wire::LayerKind::MESH
                                               : wire::LayerKind::VALUES);
}

void FillSummary(const ArchiveSummary& summary, wire::ArchiveSummary::Builder out) {
  out.setSnapshot(summary.snapshot);
  out.setFormatVersion(summary.settings.format_version);
  out.setQuantum(summary.settings.quantum);
  out.setCreatedBy(summary.settings.created_by);
  auto scans = out.initScans(static_cast<unsigned>(summary.scans.size()));
  for (unsigned i = 0; i < summary.scans.size(); ++i)
    FillScan(summary.scans[i], scans[i]);
  auto layers = out.initLayers(static_cast<unsigned>(summary.layers.size()));
  for (unsigned i = 0; i < summary.layers.size(); ++i)
    FillLayer(summary.layers[i], layers[i]);
  auto usage = out.initUsage(static_cast<unsigned>(summary.usage.size()));
  for (unsigned i = 0; i < summary.usage.size(); ++i) {
    const LayerUsage& u = summary.usage[i];
    usage[i].setScan(u.scan);
    usage[i].setLayer(u.layer);
    usage[i].setName(u.name);
    usage[i].setTiles(u.tiles);
    usage[i].setBytes(u.bytes);
    usage[i].setRawBytes(u.raw_bytes);
  }
  out.setPoints(summary.points);
  out.setTileBytes(summary.tile_bytes);
  out.setTileRawBytes(summary.tile_raw_bytes);
  out.setDiskBytes(summary.disk_bytes);
  out.setPointLayerBytes(summary.point_layer_bytes);
  out.setModelVersion(summary.model_version);
  auto features = out.initModelFeatures(static_cast<unsigned>(summary.model_features.size()));
  unsigned i = 0;
  for (const auto& [type, count] : summary.model_features) {
    features[i].setType(type);
    features[i++].setCount(count);
  }
}

void FillPointTile(const PointTile& tile, wire::PointTile::Builder out) {
  const auto n = static_cast<unsigned>(tile.size());
  out.setWidth(tile.header.width);
  out.setHeight(tile.header.height);
  out.setQuantum(tile.quantum);
  out.setOriginX(tile.origin[0]);
  out.setOriginY(tile.origin[1]);
  out.setOriginZ(tile.origin[2]);
  FillList(tile.cells, out.initCells(n));
  FillList(tile.x, out.initX(n));
  FillList(tile.y, out.initY(n));
  FillList(tile.z, out.initZ(n));
  FillList(tile.intensity, out.initIntensity(n));
  out.setFlags(Bytes(tile.flags));
  out.setRgb(Bytes(tile.rgb));
  FillList(tile.range, out.initRange(static_cast<unsigned>(tile.range.size())));
}

void FillLayerTile(const LayerTile& tile, wire::LayerTile::Builder out) {
  out.setWidth(tile.header.width);
  out.setHeight(tile.header.height);
  out.setCount(tile.count);
  auto channels = out.initChannels(static_cast<unsigned>(tile.channels.size()));
  for (unsigned i = 0; i < tile.channels.size(); ++i) {
    const LayerChannel& channel = tile.channels[i];
    channels[i].setName(channel.name);
    channels[i].setType(static_cast<wire::ChannelType>(channel.type()));
    channels[i].setComponents(channel.components);
    std::visit(
        [&](const auto& values) {
          using T = typename std::decay_t<decltype(values)>::value_type;
          static_assert(std::endian::native == std::endian::little);
          const auto* bytes = reinterpret_cast<const std::uint8_t*>(values.data());
          channels[i].setValues(capnp::Data::Reader(bytes, values.size() * sizeof(T)));
        },
        channel.values);
  }
}

std::uint64_t ColumnBytes(const PointTile& tile) {
  // cells, x, y, z (4 bytes each), intensity 2, flags 1, then colour and range when present.
  return tile.size() * 19 + tile.rgb.size() + tile.range.size() * 4;
}

std::uint64_t ColumnBytes(const LayerTile& tile) {
  std::uint64_t bytes = 0;
  for (const LayerChannel& channel : tile.channels)
    bytes += channel.size() * ChannelTypeBytes(channel.type());
  return bytes;
}

std::uint64_t WireBytes(const PointTile& tile) {
  return ColumnBytes(tile) + 256;
}

std::uint64_t WireBytes(const LayerTile& tile) {
  return ColumnBytes(tile) + 128 + tile.channels.size() * 96;
}

void FillPoints(const PointQueryResult& result, wire::PointsResult::Builder out) {
  out.setSnapshot(result.snapshot);
  out.setTruncated(result.truncated);
  out.setTilesRead(result.tiles_read);
  auto scans = out.initScans(static_cast<unsigned>(result.scans.size()));
  for (unsigned i = 0; i < result.scans.size(); ++i) {
    const ScanPointSet& set = result.scans[i];
    const auto n = static_cast<unsigned>(set.size());
    scans[i].setScan(set.scan);
    FillList(set.x, scans[i].initX(n));
    FillList(set.y, scans[i].initY(n));
    FillList(set.z, scans[i].initZ(n));
    FillList(set.intensity, scans[i].initIntensity(n));
    scans[i].setRgb(Bytes(set.rgb));
  }
}

void FillPick(const PickResult& pick, wire::PickResult::Builder out) {
  FillVec(pick.ray, out.initRay());
  out.setAzimuthDeg(pick.angles.azimuth / kRadian);
  out.setZenithDeg(pick.angles.zenith / kRadian);
  out.setFound(pick.point.has_value());
  if (pick.point) {
    FillVec(pick.point->position, out.initScanner());
    FillVec(pick.world, out.initWorld());
    out.setRange(pick.point->range);
    out.setIntensity(pick.point->intensity);
    out.setCellColumn(pick.point->cell.column);
    out.setCellRow(pick.point->cell.row);
  }
  out.setSurfaceHit(pick.surface_distance.has_value());
  if (pick.surface_distance) {
    out.setSurfaceDistance(*pick.surface_distance);
    FillVec(pick.surface_scanner, out.initSurfaceScanner());
    FillVec(pick.surface_world, out.initSurfaceWorld());
  }
}

void FillMesh(const StitchedMesh& mesh, wire::Mesh::Builder out) {
  auto vertices = out.initVertices(static_cast<unsigned>(3 * mesh.vertices.size()));
  for (unsigned i = 0; i < mesh.vertices.size(); ++i)
    for (unsigned k = 0; k < 3; ++k)
      vertices.set(3 * i + k, mesh.vertices[i][k]);
  FillList(mesh.intensity, out.initIntensity(static_cast<unsigned>(mesh.intensity.size())));
  auto triangles = out.initTriangles(static_cast<unsigned>(3 * mesh.triangles.size()));
  for (unsigned i = 0; i < mesh.triangles.size(); ++i)
    for (unsigned k = 0; k < 3; ++k)
      triangles.set(3 * i + k, mesh.triangles[i][k]);
}

void FillVisitorReport(const VisitorJobReport& report, const std::string& output_layer,
                       capnp::List<wire::VisitorScanReport>::Builder out) {
  for (unsigned i = 0; i < report.scans.size() && i < out.size(); ++i) {
    const VisitorJobScan& done = report.scans[i];
    out[i].setScan(done.scan.id);
    out[i].setName(done.scan.name);
    out[i].setOutputLayer(output_layer);
    out[i].setTiles(done.stats.tiles);
    out[i].setTilesDoneBefore(done.stats.tiles_done_before);
    out[i].setTilesVisited(done.stats.tiles_visited);
    out[i].setPointsVisited(done.stats.points_visited);
    out[i].setRestarted(done.stats.restarted);
    out[i].setSeconds(done.seconds);
  }
}

void FillParameters(std::span<const ParameterSpec> specs,
                    capnp::List<wire::ParameterDeclaration>::Builder out) {
  for (unsigned i = 0; i < specs.size() && i < out.size(); ++i) {
    const ParameterSpec& spec = specs[i];
    auto d = out[i];
    d.setName(std::string(spec.name));
    switch (spec.type) {
      case ParameterType::kInteger:
        d.setType(wire::ParameterType::INTEGER);
        break;
      case ParameterType::kNumber:
        d.setType(wire::ParameterType::NUMBER);
        break;
      case ParameterType::kChoice:
        d.setType(wire::ParameterType::CHOICE);
        break;
      case ParameterType::kFlag:
        d.setType(wire::ParameterType::FLAG);
        break;
    }
    d.setDefaultValue(std::string(spec.default_text));
    d.setHelp(std::string(spec.help));
    d.setMin(spec.min);
    d.setMax(spec.max);
    const std::vector<std::string_view> names = ChoiceNames(spec);
    auto choices = d.initChoices(static_cast<unsigned>(names.size()));
    for (unsigned k = 0; k < names.size(); ++k)
      choices.set(k, std::string(names[k]));
    d.setCount(spec.count);
  }
}

void FillVisitorDescription(const VisitorEntry& entry, wire::VisitorDescription::Builder out) {
  out.setName(std::string(entry.name));
  out.setDescription(std::string(entry.description));
  FillParameters(entry.parameters,
                 out.initParameters(static_cast<unsigned>(entry.parameters.size())));
}

void FillJobDescription(const JobEntry& entry, wire::JobDescription::Builder out) {
  out.setName(std::string(entry.name));
  out.setDescription(std::string(entry.description));
  out.setWrites(entry.writes);
  FillParameters(entry.parameters,
                 out.initParameters(static_cast<unsigned>(entry.parameters.size())));
}

// ------------------------------------------------------------------ requests

Result<TilesQuery> ReadTilesRequest(wire::TilesRequest::Reader request) {
  TilesQuery query;
  ASBUILT_ASSIGN_OR_RETURN(query.scan, ReadText(request.getScan(), "scan", kMaxNameBytes));
  ASBUILT_ASSIGN_OR_RETURN(query.layer, ReadText(request.getLayer(), "layer", kMaxNameBytes));
  const auto rect = request.getRect();
  query.row_begin = rect.getRowBegin();
  query.row_end = rect.getRowEnd();
  query.col_begin = rect.getColBegin();
  query.col_end = rect.getColEnd();
  if (query.row_begin > query.row_end || query.col_begin > query.col_end)
    return Field("rect", "begin past end");
  switch (request.getForm()) {
    case wire::TileForm::DECODED:
      query.raw = false;
      break;
    case wire::TileForm::RAW:
      query.raw = true;
      break;
    default:
      return Field("form", "unknown tile form");
  }
  return query;
}

Result<PointQuery> ReadPointsRequest(wire::PointsRequest::Reader request) {
  PointQuery query;
  const auto box = request.getBox();
  query.box.min = ReadVec(box.getMin());
  query.box.max = ReadVec(box.getMax());
  for (int r = 0; r < 3; ++r)
    if (!Finite(query.box.min[r]) || !Finite(query.box.max[r]) ||
        query.box.min[r] > query.box.max[r])
      return Field("box", "needs finite corners with min <= max on each axis");
  const auto scans = request.getScans();
  if (scans.size() > 65536) return Field("scans", "more than 65536 entries");
  for (auto scan : scans) {
    ASBUILT_ASSIGN_OR_RETURN(std::string name, ReadText(scan, "scans", kMaxNameBytes));
    query.scans.push_back(std::move(name));
  }
  query.limit = request.getLimit();
  query.step = request.getStep();
  if (query.limit == 0) return Field("limit", "must be at least 1");
  if (query.step == 0) return Field("step", "must be at least 1");
  return query;
}

Result<ImageQuery> ReadImageRequest(wire::ImageRequest::Reader request) {
  ImageQuery query;
  ASBUILT_ASSIGN_OR_RETURN(query.scan, ReadText(request.getScan(), "scan", kMaxNameBytes));
  ASBUILT_ASSIGN_OR_RETURN(query.options.kind, ReadKind(request.getKind()));
  switch (request.getProjection()) {
    case wire::Projection::EQUIRECT:
      query.options.projection = ImageProjection::kEquirect;
      break;
    case wire::Projection::MERCATOR:
      query.options.projection = ImageProjection::kMercator;
      break;
    default:
      return Field("projection", "unknown projection");
  }
  const std::uint32_t width = request.getWidth(), height = request.getHeight();
  if ((width == 0) != (height == 0)) return Field("width, height", "give both or neither");
  if (width > 65536 || height > 65536) return Field("width, height", "at most 65536");
  query.options.size = {width, height};
  ASBUILT_ASSIGN_OR_RETURN(query.options.sampling, ReadSampling(request.getSampling()));
  if (request.getStretch().isPercentiles()) {
    ASBUILT_ASSIGN_OR_RETURN(query.options.percentiles,
                             ReadPercentiles(request.getStretch().getPercentiles()));
  }
  query.options.max_latitude_deg = request.getMaxLatitudeDeg();
  if (!(query.options.max_latitude_deg > 0 && query.options.max_latitude_deg <= 89.9))
    return Field("maxLatitudeDeg", "must lie in (0, 89.9]");
  return query;
}

Result<ViewQuery> ReadViewRequest(wire::ViewRequest::Reader request) {
  ViewQuery query;
  ASBUILT_ASSIGN_OR_RETURN(query.scan, ReadText(request.getScan(), "scan", kMaxNameBytes));
  ASBUILT_ASSIGN_OR_RETURN(query.options.kind, ReadKind(request.getKind()));
  ASBUILT_ASSIGN_OR_RETURN(query.options.sampling, ReadSampling(request.getSampling()));
  if (request.getStretch().isPercentiles()) {
    ASBUILT_ASSIGN_OR_RETURN(query.options.percentiles,
                             ReadPercentiles(request.getStretch().getPercentiles()));
  }
  const auto camera = request.getCamera();
  if (camera.isAngles()) {
    const auto a = camera.getAngles();
    query.by_angles = true;
    query.yaw_deg = a.getYawDeg();
    query.pitch_deg = a.getPitchDeg();
    query.fov_deg = a.getFovDeg();
    query.width = a.getWidth();
    query.height = a.getHeight();
    if (query.width == 0 || query.height == 0)
      return Field("camera.angles", "a view by angles needs its width and height");
  } else {
    const auto r = camera.getRect();
    query.by_angles = false;
    query.corner0 = {r.getU0(), r.getV0()};
    query.corner1 = {r.getU1(), r.getV1()};
    query.image_width = r.getImageWidth();
    query.image_height = r.getImageHeight();
    query.width = r.getWidth();
    query.height = r.getHeight();
    if ((query.image_width == 0) != (query.image_height == 0))
      return Field("camera.rect", "give both imageWidth and imageHeight or neither");
    if ((query.width == 0) != (query.height == 0))
      return Field("camera.rect", "give both width and height or neither");
  }
  if (query.width > 65536 || query.height > 65536)
    return Field("camera", "width and height are at most 65536");
  // The region form derives its size from these: bound them too, so the derived size stays
  // small and the conversions in PerspectiveCamera::FitRegion stay defined.
  if (query.image_width > 65536 || query.image_height > 65536)
    return Field("camera.rect", "imageWidth and imageHeight are at most 65536");
  for (const double v : {query.corner0.x, query.corner0.y, query.corner1.x, query.corner1.y})
    if (!std::isfinite(v) || std::abs(v) > 1048576.0)
      return Field("camera.rect", "corner coordinates must be finite and within 2^20 pixels");
  query.pick_map = request.getPickMap();
  return query;
}

Result<PickQuery> ReadPickRequest(wire::PickRequest::Reader request) {
  PickQuery query;
  ASBUILT_ASSIGN_OR_RETURN(query.scan, ReadText(request.getScan(), "scan", kMaxNameBytes));
  const auto ray = request.getRay();
  if (ray.isDirection()) {
    query.by_pixel = false;
    query.direction = {ray.getDirection().getAzimuthDeg() * kRadian,
                       ray.getDirection().getZenithDeg() * kRadian};
    if (!Finite(query.direction.azimuth) || !Finite(query.direction.zenith))
      return Field("ray.direction", "angles must be finite");
  } else {
    const auto p = ray.getPixel();
    query.by_pixel = true;
    query.pixel.u = p.getU();
    query.pixel.v = p.getV();
    switch (p.getImage()) {
      case wire::PickImage::EQUIRECT:
        query.pixel.image = PickImage::kEquirect;
        break;
      case wire::PickImage::MERCATOR:
        query.pixel.image = PickImage::kMercator;
        break;
      case wire::PickImage::VIEW:
        query.pixel.image = PickImage::kView;
        break;
      default:
        return Field("ray.pixel.image", "unknown image");
    }
    query.pixel.width = p.getWidth();
    query.pixel.height = p.getHeight();
    query.pixel.yaw_deg = p.getYawDeg();
    query.pixel.pitch_deg = p.getPitchDeg();
    query.pixel.fov_deg = p.getFovDeg();
  }
  query.window = request.getWindow();
  if (query.window > kMaxPickWindow)
    return Field("window", "at most " + std::to_string(kMaxPickWindow) + " cells");
  const auto surface = request.getSurface();
  if (surface.isPlane()) {
    const auto plane = surface.getPlane();
    const Vec3 n = ReadVec(plane.getNormal());
    const double length = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(length > 0) || !Finite(length) || !Finite(plane.getD()))
      return Field("surface.plane", "needs a finite, non-zero normal and a finite d");
    BaseSurface s;
    s.type = BaseSurface::Type::kPlane;
    s.normal = {n[0] / length, n[1] / length, n[2] / length};
    s.d = plane.getD() / length;
    query.surface = s;
  } else if (surface.isCylinder()) {
    const auto cylinder = surface.getCylinder();
    const Vec3 p = ReadVec(cylinder.getPoint()), a = ReadVec(cylinder.getAxis());
    const double length = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    if (!(length > 0) || !Finite(length) || !Finite(p[0]) || !Finite(p[1]) || !Finite(p[2]))
      return Field("surface.cylinder", "needs a finite point and a non-zero axis");
    if (!(cylinder.getRadius() > 0) || !Finite(cylinder.getRadius()))
      return Field("surface.cylinder", "needs a positive radius");
    BaseSurface s;
    s.type = BaseSurface::Type::kCylinder;
    s.point = p;
    s.axis = {a[0] / length, a[1] / length, a[2] / length};
    s.radius = cylinder.getRadius();
    query.surface = s;
  }
  return query;
}

Result<MeshQuery> ReadMeshRequest(wire::MeshRequest::Reader request) {
  MeshQuery query;
  ASBUILT_ASSIGN_OR_RETURN(query.scan, ReadText(request.getScan(), "scan", kMaxNameBytes));
  ASBUILT_ASSIGN_OR_RETURN(query.layer, ReadText(request.getLayer(), "layer", kMaxNameBytes));
  const auto region = request.getRegion();
  if (region.isCells()) {
    const auto c = region.getCells();
    query.region.rect = CellRect{c.getColumn0(), c.getRow0(), c.getColumn1(), c.getRow1()};
  } else if (region.isBox()) {
    const Vec3 lo = ReadVec(region.getBox().getMin()), hi = ReadVec(region.getBox().getMax());
    for (int r = 0; r < 3; ++r)
      if (!Finite(lo[r]) || !Finite(hi[r]) || lo[r] > hi[r])
        return Field("region.box", "needs finite corners with min <= max on each axis");
    query.region.box = std::array<double, 6>{lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]};
  }
  query.frame = request.getWorld() ? CoordinateFrame::kWorld : CoordinateFrame::kScanner;
  return query;
}

namespace {

// Key = value pairs as text; what they mean is checked against the declaration later.
Result<ParameterTexts> ReadParameters(capnp::List<wire::Parameter>::Reader parameters) {
  if (parameters.size() > 256) return Field("parameters", "more than 256 entries");
  ParameterTexts texts;
  for (auto parameter : parameters) {
    ASBUILT_ASSIGN_OR_RETURN(std::string key,
                             ReadText(parameter.getKey(), "parameters.key", kMaxNameBytes));
    ASBUILT_ASSIGN_OR_RETURN(std::string value,
                             ReadText(parameter.getValue(), "parameters.value", kMaxNameBytes));
    texts.Set(std::move(key), std::move(value));
  }
  return texts;
}

}  // namespace

Result<VisitorQuery> ReadVisitorRequest(wire::VisitorRequest::Reader request) {
  VisitorQuery query;
  ASBUILT_ASSIGN_OR_RETURN(query.visitor, ReadText(request.getVisitor(), "visitor", kMaxNameBytes));
  ASBUILT_ASSIGN_OR_RETURN(query.scan, ReadText(request.getScan(), "scan", kMaxNameBytes));
  ASBUILT_ASSIGN_OR_RETURN(query.parameters, ReadParameters(request.getParameters()));
  return query;
}

Result<JobQuery> ReadJobRequest(wire::JobRequest::Reader request) {
  JobQuery query;
  ASBUILT_ASSIGN_OR_RETURN(query.job, ReadText(request.getJob(), "job", kMaxNameBytes));
  ASBUILT_ASSIGN_OR_RETURN(query.scan, ReadText(request.getScan(), "scan", kMaxNameBytes));
  ASBUILT_ASSIGN_OR_RETURN(query.parameters, ReadParameters(request.getParameters()));
  return query;
}

}  // namespace asbuilt::api
