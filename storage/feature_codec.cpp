#include "storage/feature_codec.hpp"

#include "storage/capnp_support.hpp"
#include "storage/schema/model.capnp.h"

namespace asbuilt {
namespace {

constexpr int kModelZstdLevel = 3;

// As bytes: a name may hold any bytes, NULs too.
::capnp::Text::Reader AsText(const std::string& text) {
  return {text.data(), text.size()};
}

void SetPoint(schema::Point3::Builder out, const Vec3& v) {
  out.setX(v[0]);
  out.setY(v[1]);
  out.setZ(v[2]);
}

Vec3 GetPoint(schema::Point3::Reader in) {
  return {in.getX(), in.getY(), in.getZ()};
}

// Text of at most kMaxFeatureText bytes, embedded NULs kept.
Status GetText(::capnp::Text::Reader in, const char* what, std::string& out) {
  if (in.size() > kMaxFeatureText)
    return Status::Corruption(std::string(what) + " holds " + std::to_string(in.size()) +
                              " bytes, at most " + std::to_string(kMaxFeatureText) + " allowed");
  out.assign(in.begin(), in.size());
  return Status::Ok();
}

Status CheckCount(std::size_t count, std::size_t limit, const char* what) {
  if (count <= limit) return Status::Ok();
  return Status::Corruption(std::string(what) + " holds " + std::to_string(count) +
                            " entries, at most " + std::to_string(limit) + " allowed");
}

template <typename Enum>
Status CheckEnum(Enum value, Enum last, const char* what) {
  if (static_cast<std::uint16_t>(value) <= static_cast<std::uint16_t>(last)) return Status::Ok();
  return Status::Corruption(std::string(what) + " has the unknown value " +
                            std::to_string(static_cast<std::uint16_t>(value)));
}

// One builder per geometry type, chosen by overload from std::visit.
struct GeometryWriter {
  schema::Feature::Geometry::Builder out;
  void operator()(const PipeFeature& g) {
    auto b = out.initPipe();
    SetPoint(b.initStart(), g.start);
    SetPoint(b.initEnd(), g.end);
    b.setOuterDiameter(g.outer_diameter);
    b.setWallThickness(g.wall_thickness);
  }
  void operator()(const ElbowFeature& g) {
    auto b = out.initElbow();
    SetPoint(b.initCentre(), g.centre);
    SetPoint(b.initNormal(), g.normal);
    SetPoint(b.initStartDir(), g.start_dir);
    b.setBendRadius(g.bend_radius);
    b.setAngle(g.angle);
    b.setOuterDiameter(g.outer_diameter);
  }
  void operator()(const TeeFeature& g) {
    auto b = out.initTee();
    SetPoint(b.initRunStart(), g.run_start);
    SetPoint(b.initRunEnd(), g.run_end);
    SetPoint(b.initBranchOrigin(), g.branch_origin);
    SetPoint(b.initBranchEnd(), g.branch_end);
    b.setRunDiameter(g.run_diameter);
    b.setBranchDiameter(g.branch_diameter);
  }
  void operator()(const ReducerFeature& g) {
    auto b = out.initReducer();
    SetPoint(b.initStart(), g.start);
    SetPoint(b.initEnd(), g.end);
    b.setStartDiameter(g.start_diameter);
    b.setEndDiameter(g.end_diameter);
    SetPoint(b.initOffsetDir(), g.offset_dir);
    b.setEccentricOffset(g.eccentric_offset);
  }
  void operator()(const CapFeature& g) {
    auto b = out.initCap();
    SetPoint(b.initBase(), g.base);
    SetPoint(b.initDirection(), g.direction);
    b.setOuterDiameter(g.outer_diameter);
    b.setHeight(g.height);
  }
  void operator()(const FlangeFeature& g) {
    auto b = out.initFlange();
    SetPoint(b.initFace(), g.face);
    SetPoint(b.initDirection(), g.direction);
    b.setKind(static_cast<schema::FlangeKind>(g.kind));
    b.setOuterDiameter(g.outer_diameter);
    b.setThickness(g.thickness);
    b.setBoreDiameter(g.bore_diameter);
    b.setHubDiameter(g.hub_diameter);
    b.setHubLength(g.hub_length);
  }
  void operator()(const SteelFeature& g) {
    auto b = out.initSteel();
    SetPoint(b.initStart(), g.start);
    SetPoint(b.initEnd(), g.end);
    SetPoint(b.initUp(), g.up);
    b.setKind(static_cast<schema::SectionKind>(g.kind));
    b.setDepth(g.depth);
    b.setWidth(g.width);
    b.setWebThickness(g.web_thickness);
    b.setFlangeThickness(g.flange_thickness);
  }
  void operator()(const BallFeature& g) {
    auto b = out.initBall();
    SetPoint(b.initCentre(), g.centre);
    b.setRadius(g.radius);
  }
  void operator()(const PrismFeature& g) {
    auto b = out.initPrism();
    SetPoint(b.initOrigin(), g.origin);
    SetPoint(b.initNormal(), g.normal);
    SetPoint(b.initUAxis(), g.u_axis);
    auto polygon = b.initPolygon(static_cast<unsigned>(g.polygon.size()));
    for (unsigned i = 0; i < polygon.size(); ++i) {
      polygon[i].setU(g.polygon[i][0]);
      polygon[i].setV(g.polygon[i][1]);
    }
    b.setThickness(g.thickness);
  }
  void operator()(const BoxFeature& g) {
    auto b = out.initBox();
    SetPoint(b.initCentre(), g.centre);
    SetPoint(b.initXAxis(), g.x_axis);
    SetPoint(b.initYAxis(), g.y_axis);
    SetPoint(b.initSize(), g.size);
  }
  void operator()(const BooleanFeature& g) {
    auto b = out.initBoolean();
    b.setOp(static_cast<schema::BooleanOp>(g.op));
    auto operands = b.initOperands(static_cast<unsigned>(g.operands.size()));
    for (unsigned i = 0; i < operands.size(); ++i)
      operands.set(i, g.operands[i]);
  }
};

void FillFeature(schema::Feature::Builder out, const Feature& f) {
  out.setId(f.id);
  out.setName(AsText(f.name));
  auto standard = out.initStandard();
  standard.setStandard(AsText(f.standard.standard));
  standard.setSize(AsText(f.standard.size));
  standard.setSchedule(AsText(f.standard.schedule));
  auto sources = out.initSources(static_cast<unsigned>(f.sources.size()));
  for (unsigned i = 0; i < sources.size(); ++i) {
    sources[i].setScanId(f.sources[i].scan_id);
    sources[i].setPrimitiveLabel(f.sources[i].primitive_label);
    sources[i].setPoints(f.sources[i].points);
  }
  auto connections = out.initConnections(static_cast<unsigned>(f.connections.size()));
  for (unsigned i = 0; i < connections.size(); ++i) {
    connections[i].setPort(f.connections[i].port);
    connections[i].setOther(f.connections[i].other);
    connections[i].setOtherPort(f.connections[i].other_port);
  }
  out.setConsumedBy(f.consumed_by);
  std::visit(GeometryWriter{out.initGeometry()}, f.geometry);
}

Status ReadPrism(schema::Prism::Reader in, PrismFeature& g) {
  g.origin = GetPoint(in.getOrigin());
  g.normal = GetPoint(in.getNormal());
  g.u_axis = GetPoint(in.getUAxis());
  const auto polygon = in.getPolygon();
  ASBUILT_RETURN_IF_ERROR(CheckCount(polygon.size(), kMaxPrismVertices, "prism polygon"));
  g.polygon.reserve(polygon.size());
  for (const auto p : polygon)
    g.polygon.push_back({p.getU(), p.getV()});
  g.thickness = in.getThickness();
  return Status::Ok();
}

Status ReadBoolean(schema::Boolean::Reader in, BooleanFeature& g) {
  ASBUILT_RETURN_IF_ERROR(CheckEnum(in.getOp(), schema::BooleanOp::INTERSECTION, "boolean op"));
  g.op = static_cast<BooleanOp>(in.getOp());
  const auto operands = in.getOperands();
  ASBUILT_RETURN_IF_ERROR(CheckCount(operands.size(), kMaxBooleanOperands, "boolean operands"));
  g.operands.reserve(operands.size());
  for (const std::uint64_t operand : operands)
    g.operands.push_back(operand);
  return Status::Ok();
}

Status ReadPipework(schema::Feature::Geometry::Reader in, FeatureGeometry& out) {
  using G = schema::Feature::Geometry;
  switch (in.which()) {
    case G::PIPE: {
      const auto r = in.getPipe();
      out = PipeFeature{GetPoint(r.getStart()), GetPoint(r.getEnd()), r.getOuterDiameter(),
                        r.getWallThickness()};
      return Status::Ok();
    }
    case G::ELBOW: {
      const auto r = in.getElbow();
      out = ElbowFeature{GetPoint(r.getCentre()),
                         GetPoint(r.getNormal()),
                         GetPoint(r.getStartDir()),
                         r.getBendRadius(),
                         r.getAngle(),
                         r.getOuterDiameter()};
      return Status::Ok();
    }
    case G::TEE: {
      const auto r = in.getTee();
      out = TeeFeature{
          GetPoint(r.getRunStart()),  GetPoint(r.getRunEnd()), GetPoint(r.getBranchOrigin()),
          GetPoint(r.getBranchEnd()), r.getRunDiameter(),      r.getBranchDiameter()};
      return Status::Ok();
    }
    case G::REDUCER: {
      const auto r = in.getReducer();
      out = ReducerFeature{GetPoint(r.getStart()),     GetPoint(r.getEnd()),
                           r.getStartDiameter(),       r.getEndDiameter(),
                           GetPoint(r.getOffsetDir()), r.getEccentricOffset()};
      return Status::Ok();
    }
    case G::CAP: {
      const auto r = in.getCap();
      out = CapFeature{GetPoint(r.getBase()), GetPoint(r.getDirection()), r.getOuterDiameter(),
                       r.getHeight()};
      return Status::Ok();
    }
    default:
      return Status::Corruption("feature has the unknown geometry type " +
                                std::to_string(static_cast<unsigned>(in.which())));
  }
}

Status ReadGeometry(schema::Feature::Geometry::Reader in, FeatureGeometry& out) {
  using G = schema::Feature::Geometry;
  switch (in.which()) {
    case G::FLANGE: {
      const auto r = in.getFlange();
      ASBUILT_RETURN_IF_ERROR(CheckEnum(r.getKind(), schema::FlangeKind::BLIND, "flange kind"));
      out = FlangeFeature{GetPoint(r.getFace()),
                          GetPoint(r.getDirection()),
                          static_cast<FlangeKind>(r.getKind()),
                          r.getOuterDiameter(),
                          r.getThickness(),
                          r.getBoreDiameter(),
                          r.getHubDiameter(),
                          r.getHubLength()};
      return Status::Ok();
    }
    case G::STEEL: {
      const auto r = in.getSteel();
      ASBUILT_RETURN_IF_ERROR(CheckEnum(r.getKind(), schema::SectionKind::ROUND_BAR, "steel kind"));
      out = SteelFeature{GetPoint(r.getStart()), GetPoint(r.getEnd()),
                         GetPoint(r.getUp()),    static_cast<SectionKind>(r.getKind()),
                         r.getDepth(),           r.getWidth(),
                         r.getWebThickness(),    r.getFlangeThickness()};
      return Status::Ok();
    }
    case G::BALL:
      out = BallFeature{GetPoint(in.getBall().getCentre()), in.getBall().getRadius()};
      return Status::Ok();
    case G::PRISM:
      return ReadPrism(in.getPrism(), out.emplace<PrismFeature>());
    case G::BOX: {
      const auto r = in.getBox();
      out = BoxFeature{GetPoint(r.getCentre()), GetPoint(r.getXAxis()), GetPoint(r.getYAxis()),
                       GetPoint(r.getSize())};
      return Status::Ok();
    }
    case G::BOOLEAN:
      return ReadBoolean(in.getBoolean(), out.emplace<BooleanFeature>());
    default:
      return ReadPipework(in, out);
  }
}

Status ReadFeature(schema::Feature::Reader in, Feature& f) {
  f.id = in.getId();
  ASBUILT_RETURN_IF_ERROR(GetText(in.getName(), "name", f.name));
  const auto standard = in.getStandard();
  ASBUILT_RETURN_IF_ERROR(GetText(standard.getStandard(), "standard", f.standard.standard));
  ASBUILT_RETURN_IF_ERROR(GetText(standard.getSize(), "standard size", f.standard.size));
  ASBUILT_RETURN_IF_ERROR(GetText(standard.getSchedule(), "schedule", f.standard.schedule));
  const auto sources = in.getSources();
  ASBUILT_RETURN_IF_ERROR(CheckCount(sources.size(), kMaxFeatureSources, "sources"));
  for (const auto s : sources)
    f.sources.push_back({s.getScanId(), s.getPrimitiveLabel(), s.getPoints()});
  const auto connections = in.getConnections();
  ASBUILT_RETURN_IF_ERROR(CheckCount(connections.size(), kMaxFeatureConnections, "connections"));
  for (const auto c : connections)
    f.connections.push_back({c.getPort(), c.getOther(), c.getOtherPort()});
  f.consumed_by = in.getConsumedBy();
  return ReadGeometry(in.getGeometry(), f.geometry);
}

Status ReadRecord(schema::FeatureRecord::Reader in, StoredFeature& out) {
  if (in.getSchemaVersion() > kFeatureSchemaVersion)
    return Status::Unsupported("feature record of schema " + std::to_string(in.getSchemaVersion()) +
                               " is newer than this " + "build reads (" +
                               std::to_string(kFeatureSchemaVersion) + ")");
  out.feature_id = in.getFeatureId();
  out.version = in.getVersion();
  if (in.getRemoved()) return Status::Ok();
  if (!in.hasFeature()) return Status::Corruption("record holds no feature and is no removal");
  Feature& feature = out.feature.emplace();
  ASBUILT_RETURN_IF_ERROR(ReadFeature(in.getFeature(), feature));
  if (feature.id != out.feature_id)
    return Status::Corruption("record of feature " + std::to_string(out.feature_id) +
                              " holds feature " + std::to_string(feature.id));
  return Status::Ok();
}

}  // namespace

std::vector<std::uint8_t> EncodeStoredFeature(const StoredFeature& record) {
  ::capnp::MallocMessageBuilder message;
  auto root = message.initRoot<schema::FeatureRecord>();
  root.setSchemaVersion(kFeatureSchemaVersion);
  root.setFeatureId(record.feature_id);
  root.setVersion(record.version);
  root.setRemoved(!record.feature.has_value());
  if (record.feature) FillFeature(root.initFeature(), *record.feature);
  return capnp_support::EncodeMessage(message, kModelZstdLevel);
}

Result<StoredFeature> DecodeStoredFeature(std::span<const std::uint8_t> blob,
                                          const std::string& what) {
  capnp_support::DecodedMessage message;
  ASBUILT_RETURN_IF_ERROR(
      capnp_support::DecodeMessage(blob, kMaxFeatureRecordBytes, message).WithContext(what));
  StoredFeature record;
  try {
    ASBUILT_RETURN_IF_ERROR(
        ReadRecord(message.reader->getRoot<schema::FeatureRecord>(), record).WithContext(what));
  } catch (const kj::Exception& e) {
    return Status::Corruption(what + ": malformed: " + e.getDescription().cStr());
  }
  return record;
}

std::vector<std::uint8_t> EncodeFeature(const Feature& feature) {
  return EncodeStoredFeature({feature.id, 0, feature});
}

Result<Feature> DecodeFeature(std::span<const std::uint8_t> blob) {
  ASBUILT_ASSIGN_OR_RETURN(StoredFeature record, DecodeStoredFeature(blob, "feature"));
  if (!record.feature) return Status::Corruption("feature: the record is a removal");
  return std::move(*record.feature);
}

}  // namespace asbuilt
