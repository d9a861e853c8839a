# The scan pose history (storage/pose_history.hpp), stored Zstd-compressed and checksummed by
# storage/blob_codec in the archive's `meta` database. Every record carries `schemaVersion`: a
# reader refuses a record newer than it knows (kPoseSchemaVersion). Poses are row-major 4 × 4
# world ← scanner (ScanInfo::pose); boxes xmin ymin zmin xmax ymax zmax, metres.
@0x834b2b481ef8c61d;

using Cxx = import "/capnp/c++.capnp";
$Cxx.namespace("asbuilt::schema");

struct PoseHead {
  schemaVersion @0 :UInt16;
  head @1 :UInt64;
  nextVersion @2 :UInt64;
}

struct PoseChange {
  scan @0 :UInt32;
  before @1 :List(Float64);
  after @2 :List(Float64);
  hasBox @3 :Bool;
  boxBefore @4 :List(Float64);
  boxAfter @5 :List(Float64);
}

struct PoseVersion {
  schemaVersion @0 :UInt16;
  id @1 :UInt64;
  parent @2 :UInt64;
  description @3 :Text;
  timeUnixMs @4 :Int64;
  changes @5 :List(PoseChange);
}
