#include "engine/api/client.hpp"

// Cap'n Proto's generated Server classes have a protected non-virtual destructor (they are
// destroyed through Capability::Server).
#pragma GCC diagnostic ignored "-Wnon-virtual-dtor"

#include <capnp/any.h>
#include <capnp/ez-rpc.h>
#include <kj/async.h>
#include <kj/debug.h>

#include <bit>
#include <cstring>
#include <exception>

#include "engine/api/asbuilt.capnp.h"
#include "engine/api/client_impl.hpp"

namespace asbuilt::client {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the wire's little-endian lists are copied as they are");

struct CodeName {
  ErrorCode code;
  std::string_view name;
};
constexpr CodeName kCodes[] = {
    {ErrorCode::kInvalidArgument, "invalidArgument"},
    {ErrorCode::kBadInput, "badInput"},
    {ErrorCode::kNotFound, "notFound"},
    {ErrorCode::kCorruption, "corruption"},
    {ErrorCode::kIoError, "ioError"},
    {ErrorCode::kUnsupported, "unsupported"},
    {ErrorCode::kCancelled, "cancelled"},
    {ErrorCode::kInternal, "internal"},
    {ErrorCode::kPermissionDenied, "permissionDenied"},
    {ErrorCode::kTooLarge, "tooLarge"},
    {ErrorCode::kOverloaded, "overloaded"},
    {ErrorCode::kUnimplemented, "unimplemented"},
    {ErrorCode::kDisconnected, "disconnected"},
    {ErrorCode::kFailed, "failed"},
};

}  // namespace

Error Translate(const kj::Exception& exception) {
  const std::string text = exception.getDescription().cStr();
  const std::size_t open = text.find('[');
  const std::size_t close = open == std::string::npos ? open : text.find("] ", open);
  if (close != std::string::npos) {
    const std::string_view name(text.data() + open + 1, close - open - 1);
    for (const CodeName& entry : kCodes)
      if (entry.name == name) return Error(entry.code, text.substr(close + 2));
  }
  switch (exception.getType()) {
    case kj::Exception::Type::DISCONNECTED:
      return Error(ErrorCode::kDisconnected, text);
    case kj::Exception::Type::OVERLOADED:
      return Error(ErrorCode::kOverloaded, text);
    case kj::Exception::Type::UNIMPLEMENTED:
      return Error(ErrorCode::kUnimplemented, text);
    default:
      return Error(ErrorCode::kFailed, text);
  }
}

namespace {

std::vector<std::uint8_t> ToBytes(capnp::Data::Reader data) {
  return {data.begin(), data.end()};
}

Vec3 ToVec(wire::Vec3::Reader v) {
  return {v.getX(), v.getY(), v.getZ()};
}

Box ToBox(wire::Box::Reader box) {
  return {ToVec(box.getMin()), ToVec(box.getMax())};
}

void SetVec(const Vec3& v, wire::Vec3::Builder out) {
  out.setX(v[0]);
  out.setY(v[1]);
  out.setZ(v[2]);
}

ScanInfo ToScan(wire::ScanInfo::Reader s) {
  ScanInfo scan;
  scan.id = s.getId();
  scan.name = ToString(s.getName());
  scan.source = ToString(s.getSource());
  scan.columns = s.getColumns();
  scan.rows = s.getRows();
  scan.tile_size = s.getTileSize();
  scan.tile_rows = s.getTileRows();
  scan.tile_cols = s.getTileCols();
  scan.azimuth_wraps = s.getAzimuthWraps();
  scan.structured = s.getStructured();
  scan.has_colour = s.getHasColour();
  const auto pose = s.getPose();
  for (unsigned i = 0; i < 16 && i < pose.size(); ++i)
    scan.pose[i] = pose[i];
  scan.azimuth_start = s.getAzimuthStart();
  scan.azimuth_step = s.getAzimuthStep();
  scan.zenith_start = s.getZenithStart();
  scan.zenith_step = s.getZenithStep();
  scan.points = s.getPoints();
  scan.no_return = s.getNoReturn();
  scan.dropped_collisions = s.getDroppedCollisions();
  scan.stacked = s.getStacked();
  scan.records = s.getRecords();
  for (const auto invalid : s.getInvalid())
    scan.invalid.emplace_back(invalid.getReason().cStr(), invalid.getCount());
  scan.has_bbox = s.getHasBbox();
  scan.bbox_scanner = ToBox(s.getBboxScanner());
  scan.bbox_world = ToBox(s.getBboxWorld());
  scan.intensity_min = s.getIntensityMin();
  scan.intensity_max = s.getIntensityMax();
  for (const auto a : s.getAttributes())
    scan.attributes.push_back({ToString(a.getName()), static_cast<ChannelType>(a.getType()),
                               a.getComponents(), ToString(a.getSource())});
  return scan;
}

LayerInfo ToLayer(wire::LayerInfo::Reader l) {
  LayerInfo layer;
  layer.id = l.getId();
  layer.name = ToString(l.getName());
  layer.kind = l.getKind() == wire::LayerKind::MESH     ? LayerKind::kMesh
               : l.getKind() == wire::LayerKind::VALUES ? LayerKind::kValues
                                                        : LayerKind::kPoints;
  return layer;
}

Tile ToTile(wire::Tile::Reader t) {
  Tile tile;
  const auto key = t.getKey();
  tile.key = {key.getScan(), key.getLayer(), key.getRow(), key.getCol()};
  switch (t.which()) {
    case wire::Tile::RAW:
      tile.raw = ToBytes(t.getRaw());
      break;
    case wire::Tile::POINTS: {
      const auto p = t.getPoints();
      PointTile points;
      points.width = p.getWidth();
      points.height = p.getHeight();
      points.quantum = p.getQuantum();
      points.origin = {p.getOriginX(), p.getOriginY(), p.getOriginZ()};
      points.cells = ToVector<std::uint32_t>(p.getCells());
      points.x = ToVector<std::int32_t>(p.getX());
      points.y = ToVector<std::int32_t>(p.getY());
      points.z = ToVector<std::int32_t>(p.getZ());
      points.intensity = ToVector<std::uint16_t>(p.getIntensity());
      points.flags = ToBytes(p.getFlags());
      points.rgb = ToBytes(p.getRgb());
      points.range = ToVector<float>(p.getRange());
      tile.points = std::move(points);
      break;
    }
    case wire::Tile::VALUES: {
      const auto v = t.getValues();
      LayerTile values;
      values.width = v.getWidth();
      values.height = v.getHeight();
      values.count = v.getCount();
      for (auto c : v.getChannels()) {
        Channel channel;
        channel.name = ToString(c.getName());
        channel.type = static_cast<ChannelType>(c.getType());
        channel.components = c.getComponents();
        channel.values = ToBytes(c.getValues());
        values.channels.push_back(std::move(channel));
      }
      tile.values = std::move(values);
      break;
    }
    default:
      throw Error(ErrorCode::kFailed, "a tile of an unknown form (a newer server?)");
  }
  return tile;
}

// What the tile sink and the tiles() call share; the sink may be released after the call.
struct TileReception {
  TileCallback on_tile;
  std::uint64_t received = 0;
  std::exception_ptr error;  // thrown by on_tile
};

class TileSinkImpl final : public wire::TileSink::Server {
 public:
  explicit TileSinkImpl(std::shared_ptr<TileReception> reception)
      : reception_(std::move(reception)) {}

  kj::Promise<void> put(PutContext context) override {
    if (reception_->error) return KJ_EXCEPTION(FAILED, "[cancelled] the client stopped the stream");
    for (auto tile : context.getParams().getTiles()) {
      try {
        reception_->on_tile(ToTile(tile));
      } catch (...) {
        reception_->error = std::current_exception();
        return KJ_EXCEPTION(FAILED, "[cancelled] the client stopped the stream");
      }
      ++reception_->received;
    }
    return kj::READY_NOW;
  }
  kj::Promise<void> done(DoneContext) override { return kj::READY_NOW; }

 private:
  std::shared_ptr<TileReception> reception_;
};

// What the progress sink and the runVisitor() call share.
struct ProgressReception {
  ProgressCallback on_progress;
  std::exception_ptr error;  // thrown by on_progress
};

class ProgressSinkImpl final : public wire::ProgressSink::Server {
 public:
  explicit ProgressSinkImpl(std::shared_ptr<ProgressReception> reception)
      : reception_(std::move(reception)) {}

  kj::Promise<void> update(UpdateContext context) override {
    if (reception_->error) return KJ_EXCEPTION(FAILED, "[cancelled] the client stopped the job");
    const auto p = context.getParams().getProgress();
    if (!reception_->on_progress) return kj::READY_NOW;
    try {
      reception_->on_progress({p.getScan(), p.getScanIndex(), p.getScans(), p.getTilesDone(),
                               p.getTilesTotal(), p.getPoints()});
    } catch (...) {
      reception_->error = std::current_exception();
      return KJ_EXCEPTION(FAILED, "[cancelled] the client stopped the job");
    }
    return kj::READY_NOW;
  }

 private:
  std::shared_ptr<ProgressReception> reception_;
};

wire::ImageKind WireKind(ImageKind kind) {
  switch (kind) {
    case ImageKind::kReflectance:
      return wire::ImageKind::REFLECTANCE;
    case ImageKind::kRange:
      return wire::ImageKind::RANGE;
    case ImageKind::kNormals:
      return wire::ImageKind::NORMALS;
    case ImageKind::kConfidence:
      return wire::ImageKind::CONFIDENCE;
    case ImageKind::kColour:
      return wire::ImageKind::COLOUR;
    case ImageKind::kLabels:
      return wire::ImageKind::LABELS;
    case ImageKind::kDistance:
      return wire::ImageKind::DISTANCE;
  }
  return wire::ImageKind::REFLECTANCE;
}

wire::Sampling WireSampling(Sampling sampling) {
  return sampling == Sampling::kBilinear ? wire::Sampling::BILINEAR : wire::Sampling::NEAREST;
}

void SetRect(const TileRect& rect, wire::TileRect::Builder out) {
  out.setRowBegin(rect.row_begin);
  out.setRowEnd(rect.row_end);
  out.setColBegin(rect.col_begin);
  out.setColEnd(rect.col_end);
}

std::vector<ParameterInfo> ToParameters(capnp::List<wire::ParameterDeclaration>::Reader list) {
  std::vector<ParameterInfo> parameters;
  for (auto d : list) {
    ParameterInfo p;
    p.name = ToString(d.getName());
    p.default_value = ToString(d.getDefaultValue());
    p.help = ToString(d.getHelp());
    switch (d.getType()) {
      case wire::ParameterType::INTEGER:
        p.type = ParameterType::kInteger;
        break;
      case wire::ParameterType::NUMBER:
        p.type = ParameterType::kNumber;
        break;
      case wire::ParameterType::CHOICE:
        p.type = ParameterType::kChoice;
        break;
      case wire::ParameterType::FLAG:
        p.type = ParameterType::kFlag;
        break;
    }
    p.min = d.getMin();
    p.max = d.getMax();
    for (auto choice : d.getChoices())
      p.choices.push_back(ToString(choice));
    p.count = d.getCount();
    parameters.push_back(std::move(p));
  }
  return parameters;
}

void SetJobRequest(const JobQuery& query, wire::JobRequest::Builder r) {
  r.setJob(query.job);
  r.setScan(query.scan);
  auto parameters = r.initParameters(static_cast<unsigned>(query.parameters.size()));
  for (unsigned i = 0; i < query.parameters.size(); ++i) {
    parameters[i].setKey(query.parameters[i].first);
    parameters[i].setValue(query.parameters[i].second);
  }
}

// Runs a call that reports progress to a sink of ours. What `on_progress` throws fails the
// sink, which makes the server cancel the job; it is rethrown once the call has ended.
void WithProgress(const ProgressCallback& on_progress,
                  const std::function<void(wire::ProgressSink::Client sink)>& call) {
  auto reception = std::make_shared<ProgressReception>();
  reception->on_progress = on_progress;
  try {
    call(kj::heap<ProgressSinkImpl>(reception));
  } catch (const kj::Exception& exception) {
    if (reception->error) std::rethrow_exception(reception->error);
    throw Translate(exception);
  }
  if (reception->error) std::rethrow_exception(reception->error);
}

JobReport ToJobReport(wire::JobResult::Reader result) {
  return {ToString(result.getJson()), ToString(result.getSummary())};
}

}  // namespace

std::string_view ErrorCodeName(ErrorCode code) {
  for (const CodeName& entry : kCodes)
    if (entry.code == code) return entry.name;
  return "failed";
}

Client::Client(const std::string& address, const ClientOptions& options) {
  try {
    impl_ = std::make_unique<Impl>(address, options);
  } catch (const kj::Exception& exception) {
    throw Translate(exception);
  }
}

Client::~Client() = default;

ServerInfo Client::Server() {
  return impl_->Call([&] {
    auto response = impl_->archive.serverRequest().send().wait(impl_->rpc.getWaitScope());
    const auto s = response.getInfo();
    ServerInfo info;
    info.api_version = s.getApiVersion();
    info.format_version = s.getFormatVersion();
    info.blob_codec_version = s.getBlobCodecVersion();
    info.server_version = ToString(s.getServerVersion());
    info.archive = ToString(s.getArchive());
    info.writable = s.getWritable();
    info.token_required = s.getTokenRequired();
    const auto l = s.getLimits();
    info.limits = {l.getMaxMessageBytes(),   l.getMaxResultBytes(),        l.getStreamChunkBytes(),
                   l.getNestingLimit(),      l.getMaxCallsPerConnection(), l.getMaxConnections(),
                   l.getStreamStallSeconds()};
    return info;
  });
}

ArchiveSummary Client::Info() {
  return impl_->Call([&] {
    auto response = impl_->archive.infoRequest().send().wait(impl_->rpc.getWaitScope());
    const auto s = response.getSummary();
    ArchiveSummary summary;
    summary.snapshot = s.getSnapshot();
    summary.format_version = s.getFormatVersion();
    summary.quantum = s.getQuantum();
    summary.created_by = ToString(s.getCreatedBy());
    for (auto scan : s.getScans())
      summary.scans.push_back(ToScan(scan));
    for (auto layer : s.getLayers())
      summary.layers.push_back(ToLayer(layer));
    for (auto u : s.getUsage())
      summary.usage.push_back({u.getScan(), u.getLayer(), ToString(u.getName()), u.getTiles(),
                               u.getBytes(), u.getRawBytes()});
    summary.points = s.getPoints();
    summary.tile_bytes = s.getTileBytes();
    summary.tile_raw_bytes = s.getTileRawBytes();
    summary.disk_bytes = s.getDiskBytes();
    summary.point_layer_bytes = s.getPointLayerBytes();
    summary.model_version = s.getModelVersion();
    for (auto f : s.getModelFeatures())
      summary.model_features.emplace_back(ToString(f.getType()), f.getCount());
    return summary;
  });
}

ScanList Client::Scans() {
  return impl_->Call([&] {
    auto response = impl_->archive.scansRequest().send().wait(impl_->rpc.getWaitScope());
    ScanList list;
    list.snapshot = response.getSnapshot();
    for (auto scan : response.getScans())
      list.scans.push_back(ToScan(scan));
    for (auto layer : response.getLayers())
      list.layers.push_back(ToLayer(layer));
    return list;
  });
}

TileSummary Client::Tiles(const TileQuery& query, const TileCallback& on_tile) {
  auto reception = std::make_shared<TileReception>();
  reception->on_tile = on_tile;
  TileSummary summary;
  try {
    auto request = impl_->archive.tilesRequest();
    auto r = request.initRequest();
    r.setScan(query.scan);
    r.setLayer(query.layer);
    SetRect(query.rect, r.initRect());
    r.setForm(query.form == TileForm::kRaw ? wire::TileForm::RAW : wire::TileForm::DECODED);
    request.setSink(kj::heap<TileSinkImpl>(reception));
    auto response = request.send().wait(impl_->rpc.getWaitScope());
    const auto s = response.getSummary();
    summary = {s.getSnapshot(), s.getTiles(), s.getBytes(), s.getScan(), s.getLayer()};
  } catch (const kj::Exception& exception) {
    if (reception->error) std::rethrow_exception(reception->error);
    throw Translate(exception);
  }
  if (reception->error) std::rethrow_exception(reception->error);
  if (reception->received != summary.tiles)
    throw Error(ErrorCode::kFailed, "the server sent " + std::to_string(summary.tiles) +
                                        " tiles, " + std::to_string(reception->received) +
                                        " arrived");
  return summary;
}

PointSet Client::Points(const PointQuery& query) {
  return impl_->Call([&] {
    auto request = impl_->archive.pointsRequest();
    auto r = request.initRequest();
    auto box = r.initBox();
    SetVec(query.box.min, box.initMin());
    SetVec(query.box.max, box.initMax());
    auto scans = r.initScans(static_cast<unsigned>(query.scans.size()));
    for (unsigned i = 0; i < query.scans.size(); ++i)
      scans.set(i, query.scans[i]);
    r.setLimit(query.limit);
    r.setStep(query.step);
    auto response = request.send().wait(impl_->rpc.getWaitScope());
    const auto result = response.getResult();
    PointSet set;
    set.snapshot = result.getSnapshot();
    set.truncated = result.getTruncated();
    set.tiles_read = result.getTilesRead();
    for (auto s : result.getScans()) {
      ScanPoints points;
      points.scan = s.getScan();
      points.x = ToVector<double>(s.getX());
      points.y = ToVector<double>(s.getY());
      points.z = ToVector<double>(s.getZ());
      points.intensity = ToVector<float>(s.getIntensity());
      points.rgb = ToBytes(s.getRgb());
      set.scans.push_back(std::move(points));
    }
    return set;
  });
}

Mesh Client::MeshRegion(const MeshQuery& query) {
  return impl_->Call([&] {
    auto request = impl_->archive.meshRequest();
    auto r = request.initRequest();
    r.setScan(query.scan);
    r.setLayer(query.layer);
    if (query.region == MeshQuery::Region::kCells) {
      auto cells = r.getRegion().initCells();
      cells.setColumn0(query.cells.column0);
      cells.setRow0(query.cells.row0);
      cells.setColumn1(query.cells.column1);
      cells.setRow1(query.cells.row1);
    } else if (query.region == MeshQuery::Region::kBox) {
      auto box = r.getRegion().initBox();
      SetVec(query.box.min, box.initMin());
      SetVec(query.box.max, box.initMax());
    }
    r.setWorld(query.world);
    auto response = request.send().wait(impl_->rpc.getWaitScope());
    const auto m = response.getMesh();
    Mesh mesh;
    mesh.vertices = ToVector<double>(m.getVertices());
    mesh.intensity = ToVector<float>(m.getIntensity());
    mesh.triangles = ToVector<std::uint32_t>(m.getTriangles());
    return mesh;
  });
}

Image Client::RenderImage(const ImageQuery& query) {
  return impl_->Call([&] {
    auto request = impl_->archive.imageRequest();
    auto r = request.initRequest();
    r.setScan(query.scan);
    r.setKind(WireKind(query.kind));
    r.setProjection(query.projection == Projection::kMercator ? wire::Projection::MERCATOR
                                                              : wire::Projection::EQUIRECT);
    r.setWidth(query.width);
    r.setHeight(query.height);
    r.setSampling(WireSampling(query.sampling));
    if (query.percentiles) {
      auto p = r.getStretch().initPercentiles();
      p.setLow(query.percentiles->low);
      p.setHigh(query.percentiles->high);
    }
    r.setMaxLatitudeDeg(query.max_latitude_deg);
    auto response = request.send().wait(impl_->rpc.getWaitScope());
    const auto i = response.getImage();
    return Image{ToBytes(i.getPng()), i.getWidth(), i.getHeight()};
  });
}

View Client::RenderView(const ViewQuery& query) {
  return impl_->Call([&] {
    auto request = impl_->archive.viewRequest();
    auto r = request.initRequest();
    r.setScan(query.scan);
    r.setKind(WireKind(query.kind));
    r.setSampling(WireSampling(query.sampling));
    if (query.percentiles) {
      auto p = r.getStretch().initPercentiles();
      p.setLow(query.percentiles->low);
      p.setHigh(query.percentiles->high);
    }
    if (query.by_angles) {
      auto a = r.getCamera().initAngles();
      a.setYawDeg(query.yaw_deg);
      a.setPitchDeg(query.pitch_deg);
      a.setFovDeg(query.fov_deg);
      a.setWidth(query.width);
      a.setHeight(query.height);
    } else {
      auto rect = r.getCamera().initRect();
      rect.setU0(query.u0);
      rect.setV0(query.v0);
      rect.setU1(query.u1);
      rect.setV1(query.v1);
      rect.setImageWidth(query.image_width);
      rect.setImageHeight(query.image_height);
      rect.setWidth(query.width);
      rect.setHeight(query.height);
    }
    r.setPickMap(query.pick_map);
    auto response = request.send().wait(impl_->rpc.getWaitScope());
    const auto v = response.getView();
    View view;
    view.png = ToBytes(v.getPng());
    view.pick_map = ToBytes(v.getPickMap());
    view.width = v.getWidth();
    view.height = v.getHeight();
    view.yaw_deg = v.getYawDeg();
    view.pitch_deg = v.getPitchDeg();
    view.fov_deg = v.getFovDeg();
    view.pixels_with_point = v.getPixelsWithPoint();
    return view;
  });
}

PickResult Client::Pick(const PickQuery& query) {
  return impl_->Call([&] {
    auto request = impl_->archive.pickRequest();
    auto r = request.initRequest();
    r.setScan(query.scan);
    if (query.by_pixel) {
      auto p = r.getRay().initPixel();
      p.setU(query.u);
      p.setV(query.v);
      p.setImage(query.image == PickImage::kView       ? wire::PickImage::VIEW
                 : query.image == PickImage::kMercator ? wire::PickImage::MERCATOR
                                                       : wire::PickImage::EQUIRECT);
      p.setWidth(query.width);
      p.setHeight(query.height);
      p.setYawDeg(query.yaw_deg);
      p.setPitchDeg(query.pitch_deg);
      p.setFovDeg(query.fov_deg);
    } else {
      auto d = r.getRay().initDirection();
      d.setAzimuthDeg(query.azimuth_deg);
      d.setZenithDeg(query.zenith_deg);
    }
    r.setWindow(query.window);
    if (query.surface == PickQuery::Surface::kPlane) {
      auto plane = r.getSurface().initPlane();
      SetVec(query.plane_normal, plane.initNormal());
      plane.setD(query.plane_d);
    } else if (query.surface == PickQuery::Surface::kCylinder) {
      auto cylinder = r.getSurface().initCylinder();
      SetVec(query.cylinder_point, cylinder.initPoint());
      SetVec(query.cylinder_axis, cylinder.initAxis());
      cylinder.setRadius(query.cylinder_radius);
    }
    auto response = request.send().wait(impl_->rpc.getWaitScope());
    const auto p = response.getPick();
    PickResult pick;
    pick.ray = ToVec(p.getRay());
    pick.azimuth_deg = p.getAzimuthDeg();
    pick.zenith_deg = p.getZenithDeg();
    pick.found = p.getFound();
    pick.scanner = ToVec(p.getScanner());
    pick.world = ToVec(p.getWorld());
    pick.range = p.getRange();
    pick.intensity = p.getIntensity();
    pick.cell_column = p.getCellColumn();
    pick.cell_row = p.getCellRow();
    pick.surface_hit = p.getSurfaceHit();
    pick.surface_distance = p.getSurfaceDistance();
    pick.surface_scanner = ToVec(p.getSurfaceScanner());
    pick.surface_world = ToVec(p.getSurfaceWorld());
    return pick;
  });
}

std::vector<VisitorInfo> Client::Visitors() {
  return impl_->Call([&] {
    auto response = impl_->archive.visitorsRequest().send().wait(impl_->rpc.getWaitScope());
    std::vector<VisitorInfo> visitors;
    for (auto v : response.getVisitors())
      visitors.push_back(
          {ToString(v.getName()), ToString(v.getDescription()), ToParameters(v.getParameters())});
    return visitors;
  });
}

std::vector<VisitorScanReport> Client::RunVisitor(const VisitorQuery& query,
                                                  const std::string& token,
                                                  const ProgressCallback& on_progress) {
  std::vector<VisitorScanReport> reports;
  WithProgress(on_progress, [&](wire::ProgressSink::Client sink) {
    auto open = impl_->archive.openWriterRequest();
    open.setToken(token);
    auto writer = open.send().getWriter();
    auto request = writer.runVisitorRequest();
    auto r = request.initRequest();
    r.setVisitor(query.visitor);
    r.setScan(query.scan);
    auto parameters = r.initParameters(static_cast<unsigned>(query.parameters.size()));
    for (unsigned i = 0; i < query.parameters.size(); ++i) {
      parameters[i].setKey(query.parameters[i].first);
      parameters[i].setValue(query.parameters[i].second);
    }
    request.setProgress(kj::mv(sink));
    auto response = request.send().wait(impl_->rpc.getWaitScope());
    for (auto s : response.getScans())
      reports.push_back({s.getScan(), ToString(s.getName()), ToString(s.getOutputLayer()),
                         s.getTiles(), s.getTilesDoneBefore(), s.getTilesVisited(),
                         s.getPointsVisited(), s.getRestarted(), s.getSeconds()});
  });
  return reports;
}

std::vector<JobInfo> Client::Jobs() {
  return impl_->Call([&] {
    auto response = impl_->archive.jobsRequest().send().wait(impl_->rpc.getWaitScope());
    std::vector<JobInfo> jobs;
    for (auto j : response.getJobs())
      jobs.push_back({ToString(j.getName()), ToString(j.getDescription()), j.getWrites(),
                      ToParameters(j.getParameters())});
    return jobs;
  });
}

JobReport Client::RunJob(const JobQuery& query, const ProgressCallback& on_progress) {
  JobReport report;
  WithProgress(on_progress, [&](wire::ProgressSink::Client sink) {
    auto request = impl_->archive.runJobRequest();
    SetJobRequest(query, request.initRequest());
    request.setProgress(kj::mv(sink));
    report = ToJobReport(request.send().wait(impl_->rpc.getWaitScope()).getResult());
  });
  return report;
}

JobReport Client::RunJobAsWriter(const JobQuery& query, const std::string& token,
                                 const ProgressCallback& on_progress) {
  JobReport report;
  WithProgress(on_progress, [&](wire::ProgressSink::Client sink) {
    auto open = impl_->archive.openWriterRequest();
    open.setToken(token);
    auto request = open.send().getWriter().runJobRequest();
    SetJobRequest(query, request.initRequest());
    request.setProgress(kj::mv(sink));
    report = ToJobReport(request.send().wait(impl_->rpc.getWaitScope()).getResult());
  });
  return report;
}

ServerStats Client::Stats() {
  return impl_->Call([&] {
    auto response = impl_->archive.statsRequest().send().wait(impl_->rpc.getWaitScope());
    const auto s = response.getStats();
    ServerStats stats;
    stats.connections = s.getConnections();
    stats.calls_in_flight = s.getCallsInFlight();
    stats.readers = s.getReaders();
    stats.buffered_bytes = s.getBufferedBytes();
    stats.calls_served = s.getCallsServed();
    stats.calls_failed = s.getCallsFailed();
    stats.connections_refused = s.getConnectionsRefused();
    stats.connections_aborted = s.getConnectionsAborted();
    stats.resident_bytes = s.getResidentBytes();
    stats.jobs = s.getJobs();
    return stats;
  });
}

}  // namespace asbuilt::client
