# asbuilt feature model records (storage/feature_codec.hpp, storage/model_store.hpp), stored
# Zstd-compressed and checksummed by storage/blob_codec in the archive's `meta` database.
# Every record carries `schemaVersion`: a reader refuses a record newer than it knows
# (kFeatureSchemaVersion). Adding fields keeps the version; changing a field's meaning bumps it.
# World frame, metres, radians (storage/feature.hpp).
@0xd1a3f0e2b7c45a91;

using Cxx = import "/capnp/c++.capnp";
$Cxx.namespace("asbuilt::schema");

struct Point3 {
  x @0 :Float64;
  y @1 :Float64;
  z @2 :Float64;
}

struct Point2 {
  u @0 :Float64;
  v @1 :Float64;
}

struct Pipe {
  start @0 :Point3;
  end @1 :Point3;
  outerDiameter @2 :Float64;
  wallThickness @3 :Float64;
}

struct Elbow {
  centre @0 :Point3;
  normal @1 :Point3;
  startDir @2 :Point3;
  bendRadius @3 :Float64;
  angle @4 :Float64;
  outerDiameter @5 :Float64;
}

struct Tee {
  runStart @0 :Point3;
  runEnd @1 :Point3;
  branchOrigin @2 :Point3;
  branchEnd @3 :Point3;
  runDiameter @4 :Float64;
  branchDiameter @5 :Float64;
}

struct Reducer {
  start @0 :Point3;
  end @1 :Point3;
  startDiameter @2 :Float64;
  endDiameter @3 :Float64;
  offsetDir @4 :Point3;
  eccentricOffset @5 :Float64;
}

struct Cap {
  base @0 :Point3;
  direction @1 :Point3;
  outerDiameter @2 :Float64;
  height @3 :Float64;
}

enum FlangeKind {
  weldNeck @0;
  slipOn @1;
  blind @2;
}

struct Flange {
  face @0 :Point3;
  direction @1 :Point3;
  kind @2 :FlangeKind;
  outerDiameter @3 :Float64;
  thickness @4 :Float64;
  boreDiameter @5 :Float64;
  hubDiameter @6 :Float64;
  hubLength @7 :Float64;
}

enum SectionKind {
  h @0;
  channel @1;
  angle @2;
  bar @3;
  roundBar @4;
}

struct Steel {
  start @0 :Point3;
  end @1 :Point3;
  up @2 :Point3;
  kind @3 :SectionKind;
  depth @4 :Float64;
  width @5 :Float64;
  webThickness @6 :Float64;
  flangeThickness @7 :Float64;
}

struct Ball {
  centre @0 :Point3;
  radius @1 :Float64;
}

struct Prism {
  origin @0 :Point3;
  normal @1 :Point3;
  uAxis @2 :Point3;
  polygon @3 :List(Point2);
  thickness @4 :Float64;
}

struct Box {
  centre @0 :Point3;
  xAxis @1 :Point3;
  yAxis @2 :Point3;
  size @3 :Point3;
}

enum BooleanOp {
  unionOf @0;
  difference @1;
  intersection @2;
}

struct Boolean {
  op @0 :BooleanOp;
  operands @1 :List(UInt64);
}

struct StandardDesignation {
  standard @0 :Text;
  size @1 :Text;
  schedule @2 :Text;
}

struct FeatureSource {
  scanId @0 :UInt32;
  primitiveLabel @1 :UInt32;
  points @2 :UInt64;
}

struct Connection {
  port @0 :UInt32;
  other @1 :UInt64;
  otherPort @2 :UInt32;
}

struct Feature {
  id @0 :UInt64;
  name @1 :Text;
  standard @2 :StandardDesignation;
  sources @3 :List(FeatureSource);
  connections @4 :List(Connection);
  consumedBy @5 :UInt64;
  geometry :union {
    pipe @6 :Pipe;
    elbow @7 :Elbow;
    tee @8 :Tee;
    reducer @9 :Reducer;
    cap @10 :Cap;
    flange @11 :Flange;
    steel @12 :Steel;
    ball @13 :Ball;
    prism @14 :Prism;
    box @15 :Box;
    boolean @16 :Boolean;
  }
}

# One feature as a model version left it, under "model/feature/" + id + version; `removed`: the
# version deleted it (the record then carries no feature).
struct FeatureRecord {
  schemaVersion @0 :UInt16;
  featureId @1 :UInt64;
  version @2 :UInt64;
  removed @3 :Bool;
  feature @4 :Feature;
}

# One edit of the model, under "model/version/" + id.
struct ModelVersion {
  schemaVersion @0 :UInt16;
  id @1 :UInt64;
  parent @2 :UInt64;          # 0: the empty model before the first edit
  description @3 :Text;       # "add pipe 12", "move 3 features"
  timeUnixMs @4 :Int64;
  added @5 :List(UInt64);     # feature ids
  replaced @6 :List(UInt64);
  removed @7 :List(UInt64);
}

# The model's head, under "model/head".
struct ModelHead {
  schemaVersion @0 :UInt16;
  head @1 :UInt64;            # the current version; 0: the empty model
  nextVersion @2 :UInt64;     # never reused
  nextFeatureId @3 :UInt64;   # never reused (not even after undo)
}
