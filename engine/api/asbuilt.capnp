# asbuilt query API: what `asbuilt serve ARCHIVE` offers other applications over Cap'n Proto RPC
# (TCP, loopback by default, or a unix socket). Compile this file with `capnp compile -oc++`
# (or any Cap'n Proto language plug-in) to talk to a server without linking the engine; C++
# programs can link the `asbuilt_client` library instead (engine/api/README.md).
#
# Versioning: `apiVersion` names this schema. Within a version, fields and methods are only ever
# added (old clients keep working, new fields read as their defaults from old servers); a change
# of meaning gets a new apiVersion, which `Archive.server` reports. The archive's own format is
# versioned separately (`ServerInfo.formatVersion`, storage/archive_meta.hpp).
#
# Consistency: every call reads from one LMDB snapshot of the archive (a read transaction): an
# ingest or a visitor job writing meanwhile is either wholly visible to a call or not at all.
# `snapshot` fields carry the transaction id a call read from; equal ids mean equal archives.
#
# Errors: a failed call raises a Cap'n Proto exception whose description starts with a code in
# brackets, then the message: "[notFound] no scan 'x'; scans: 0 (a), 1 (b)". Codes:
#   invalidArgument  the request is meaningless (a bad rectangle, an unknown image kind, ...)
#   badInput         a request or a stored input is malformed
#   notFound         no such scan, layer or tile
#   corruption       a stored tile fails its checksum or structure checks
#   ioError          the server's operating system refused
#   unsupported      valid but not handled (a scan without an angular lattice for images)
#   cancelled        the call was stopped (the server is shutting down, or a job was cancelled)
#   internal         a bug in the server
#   permissionDenied writes on a read-only server, or a wrong token
#   tooLarge         the answer would exceed the server's per-call result limit (ask for less)
#   overloaded       too many calls on this connection or too many connections (try later)
#   unimplemented    this server build does not provide the call
# A message that breaks the server's limits (size, traversal, nesting) or is not Cap'n Proto at
# all ends the whole connection; other connections are unaffected.
@0xf8f926ea5a14706d;

using Cxx = import "/capnp/c++.capnp";
$Cxx.namespace("asbuilt::wire");

const apiVersion :UInt32 = 1;

# ---------------------------------------------------------------- server and archive

struct Limits {
  maxMessageBytes @0 :UInt64;       # largest message the server reads; larger ends the connection
  nestingLimit @1 :UInt32;          # deepest struct nesting the server reads in a request
  maxResultBytes @2 :UInt64;        # largest answer of one call (points, image, mesh, pick map)
  maxCallsPerConnection @3 :UInt32; # calls in progress at once on one connection
  maxConnections @4 :UInt32;        # connections at once; more are refused with `overloaded`
  streamChunkBytes @5 :UInt64;      # tiles per TileSink.put are grouped up to about this size
  streamStallSeconds @6 :UInt32;    # a stream whose receiver accepts nothing this long is ended
}

struct ServerInfo {
  apiVersion @0 :UInt32;
  serverVersion @1 :Text;     # the asbuilt release
  formatVersion @2 :UInt32;   # the archive's format version
  blobCodecVersion @3 :UInt16;  # of raw tiles (storage/blob_codec.hpp)
  writable @4 :Bool;          # openWriter may succeed
  tokenRequired @5 :Bool;     # openWriter needs the token
  archive @6 :Text;           # the archive directory's name (its last path component)
  limits @7 :Limits;
}

struct Vec3 {
  x @0 :Float64;
  y @1 :Float64;
  z @2 :Float64;
}

# Axis-aligned box, min and max corners inclusive.
struct Box {
  min @0 :Vec3;
  max @1 :Vec3;
}

struct ScanInfo {
  id @0 :UInt32;
  name @1 :Text;
  source @2 :Text;            # the file it was ingested from
  columns @3 :UInt32;         # grid cells along azimuth
  rows @4 :UInt32;            # grid cells along zenith
  tileSize @5 :UInt32;        # cells per tile side
  tileRows @6 :UInt16;        # tiles along rows and columns (border tiles are smaller)
  tileCols @7 :UInt16;
  azimuthWraps @8 :Bool;      # the grid spans a full turn: tile column 0 neighbours the last
  structured @9 :Bool;        # lattice from the input (PTX), or binned from an unstructured cloud
  hasColour @10 :Bool;
  pose @11 :List(Float64);    # 16 values, row-major 4 x 4, world <- scanner
  azimuthStart @12 :Float64;  # radians, azimuth of column 0's centre
  azimuthStep @13 :Float64;   # radians per column
  zenithStart @14 :Float64;   # radians, zenith of row 0's centre
  zenithStep @15 :Float64;
  points @16 :UInt64;         # points stored, every one (a cell may hold several)
  noReturn @17 :UInt64;       # cells without a point
  droppedCollisions @18 :UInt64;  # format-1 archives only: binned points an older ingest dropped
  hasBbox @19 :Bool;
  bboxScanner @20 :Box;       # of the points, scanner frame (valid when hasBbox)
  bboxWorld @21 :Box;
  intensityMin @22 :Float32;  # 0..1
  intensityMax @23 :Float32;
  stacked @24 :UInt64;        # of the points, those behind a nearer one in the same cell
  records @25 :UInt64;        # records the source held (0: not counted by an older ingest)
  invalid @26 :List(InvalidCount);  # records not stored, by reason
  attributes @27 :List(Attribute);  # the channels of its `attributes` layer (per-point fields
                                    # of the source: LAS classification, E57 timeStamp, ...)
}

struct Attribute {
  name @0 :Text;
  type @1 :ChannelType;
  components @2 :UInt8;
  source @3 :Text;            # where it came from in the file
}

struct InvalidCount {
  reason @0 :Text;
  count @1 :UInt64;
}

enum LayerKind {
  points @0;   # PointTile
  mesh @1;     # MeshTile (storage/schema/tiles.capnp)
  values @2;   # LayerTile: per-point channels
}

struct LayerInfo {
  id @0 :UInt16;
  name @1 :Text;
  kind @2 :LayerKind;
}

# Tiles and bytes of one layer of one scan (stored bytes, and raw bytes before Zstd).
struct LayerUsage {
  scan @0 :UInt32;
  layer @1 :UInt16;
  name @2 :Text;
  tiles @3 :UInt64;
  bytes @4 :UInt64;
  rawBytes @5 :UInt64;
}

# What `asbuilt info` prints.
struct ArchiveSummary {
  snapshot @0 :UInt64;
  formatVersion @1 :UInt32;
  quantum @2 :Float64;        # metres per coordinate step
  createdBy @3 :Text;
  scans @4 :List(ScanInfo);
  layers @5 :List(LayerInfo); # the catalogue
  usage @6 :List(LayerUsage); # sorted by (scan, layer)
  points @7 :UInt64;
  tileBytes @8 :UInt64;
  tileRawBytes @9 :UInt64;
  diskBytes @10 :UInt64;
  pointLayerBytes @11 :UInt64;
  modelVersion @12 :UInt64;                # the feature model's head version (0: no edit yet)
  modelFeatures @13 :List(FeatureCount);   # its features by type, type names ascending
}

struct FeatureCount {
  type @0 :Text;  # "pipe", "elbow", ... (storage/feature.hpp FeatureTypeName)
  count @1 :UInt64;
}

# ---------------------------------------------------------------- tiles

# Tile rows [rowBegin, rowEnd) x tile columns [colBegin, colEnd); ends past the grid are clipped,
# so the defaults ask for every tile.
struct TileRect {
  rowBegin @0 :UInt16 = 0;
  rowEnd @1 :UInt16 = 65535;
  colBegin @2 :UInt16 = 0;
  colEnd @3 :UInt16 = 65535;
}

enum TileForm {
  decoded @0;  # PointTile / LayerTile below, plain lists
  raw @1;      # the stored blob, for clients that decode themselves
}

struct TilesRequest {
  scan @0 :Text;              # id or name
  layer @1 :Text = "points";
  rect @2 :TileRect;
  form @3 :TileForm;
}

struct TileKey {
  scan @0 :UInt32;
  layer @1 :UInt16;
  row @2 :UInt16;
  col @3 :UInt16;
}

# The points of one tile, scanner frame: point i is at (origin + (x[i], y[i], z[i])) * quantum
# metres, in cell cells[i] of the tile (row-major over width; ascending). Only cells with a return
# are listed.
struct PointTile {
  width @0 :UInt16;           # cells covered by the tile
  height @1 :UInt16;
  quantum @2 :Float64;
  originX @3 :Int64;          # quanta
  originY @4 :Int64;
  originZ @5 :Int64;
  cells @6 :List(UInt32);
  x @7 :List(Int32);          # quanta relative to the origin
  y @8 :List(Int32);
  z @9 :List(Int32);
  intensity @10 :List(UInt16);  # 0..65535 maps to 0..1
  flags @11 :Data;            # per point: bit 0 outlier, bit 1 mixed pixel, bit 2 interpolated
  rgb @12 :Data;              # 3 bytes per point, or empty
  range @13 :List(Float32);   # metres per point, or empty (range = |xyz|)
}

enum ChannelType {
  float32 @0;
  float64 @1;
  int32 @2;
  uint32 @3;
  uint16 @4;
  uint8 @5;
  int16 @6;
  int8 @7;
  int64 @8;
  uint64 @9;
}

struct Channel {
  name @0 :Text;              # "displacement", "normal", "confidence", "flags", ...
  type @1 :ChannelType;
  components @2 :UInt8;       # values per point
  values @3 :Data;            # count x components little-endian elements, point-major
}

# Per-point values of one tile, in the point order of the tile's PointTile.
struct LayerTile {
  width @0 :UInt16;
  height @1 :UInt16;
  count @2 :UInt32;
  channels @3 :List(Channel);
}

struct Tile {
  key @0 :TileKey;
  union {
    # The stored bytes: magic "ASBT", codec version u16, flags u16, raw size u64, XXH3-64 of the
    # raw bytes u64 (little-endian), then one Zstd frame of a storage/schema/tiles.capnp message
    # (PointTile, LayerTile or MeshTile by the layer's kind) whose columns are coded as
    # storage/column_coding.hpp describes.
    raw @1 :Data;
    points @2 :PointTile;
    values @3 :LayerTile;
  }
}

# The receiver of a tile stream; `put` is flow-controlled, so a slow receiver slows the server
# instead of filling its memory.
interface TileSink {
  put @0 (tiles :List(Tile)) -> stream;
  done @1 ();  # after the last put; its return tells the server every put was taken
}

struct TilesSummary {
  snapshot @0 :UInt64;
  scan @1 :UInt32;
  layer @2 :UInt16;
  tiles @3 :UInt64;           # tiles sent (tiles without points do not exist)
  bytes @4 :UInt64;           # payload bytes sent (raw blobs, or decoded columns)
}

# ---------------------------------------------------------------- points, mesh

struct PointsRequest {
  box @0 :Box;                # world frame
  scans @1 :List(Text);       # ids or names; empty: every scan
  limit @2 :UInt64 = 1000000; # at most this many points (after decimation)
  step @3 :UInt32 = 1;        # keep every step-th point inside the box
}

# Points of one scan inside the box, world frame, in tile key order then cell order.
struct ScanPoints {
  scan @0 :UInt32;
  x @1 :List(Float64);
  y @2 :List(Float64);
  z @3 :List(Float64);
  intensity @4 :List(Float32);  # 0..1
  rgb @5 :Data;               # 3 bytes per point when the scan has colour, else empty
}

struct PointsResult {
  snapshot @0 :UInt64;
  scans @1 :List(ScanPoints); # only scans with points in the box, by id
  truncated @2 :Bool;         # the limit was reached: more points lie in the box
  tilesRead @3 :UInt64;
}

# Grid cells [column0, column1) x [row0, row1) (the scan image's pixels).
struct CellRect {
  column0 @0 :UInt32;
  row0 @1 :UInt32;
  column1 @2 :UInt32;
  row1 @3 :UInt32;
}

# A region of a scan's mesh layer (`asbuilt mesh` builds it): a triangle is in the region when
# its three corners are (`asbuilt export-mesh --rect / --bbox`).
struct MeshRequest {
  scan @0 :Text;
  layer @1 :Text = "mesh";
  region :union {
    whole @2 :Void;
    cells @3 :CellRect;
    box @4 :Box;              # in the answer's frame
  }
  world @5 :Bool;             # world frame; default the scanner frame, as export-mesh
}

# The region as one stitched, indexed triangle mesh with exactly shared vertices (what
# `asbuilt export-mesh` writes): vertices in tile order, triangles in owner-tile order.
struct Mesh {
  vertices @0 :List(Float64); # x y z per vertex, metres
  intensity @1 :List(Float32);  # per vertex, 0..1
  triangles @2 :List(UInt32); # 3 vertex indices per triangle, in the mesh layer's winding order
}

# ---------------------------------------------------------------- images, views, pick

enum ImageKind {
  reflectance @0;   # 1 + round(254 (ln I - lo) / (hi - lo)), no return 0 (grey)
  range @1;         # grey
  normals @2;       # RGB; needs the `normals` layer
  confidence @3;    # grey; needs the `normals` layer
  colour @4;        # RGB as stored; scans with colour only
  labels @5;        # RGB, one colour per primitive; needs the `labels` layer (detect)
  distance @6;      # RGB, blue (inside) - white - red (outside) over +-K_s; needs the `distance` layer
  regions @7;       # RGB, one colour per region id, as labels; needs the `regions` layer (segment)
}

enum Projection {
  equirect @0;
  mercator @1;
}

enum Sampling {
  nearest @0;
  bilinear @1;
}

struct Percentiles {
  low @0 :Float64 = 1;
  high @1 :Float64 = 99;
}

struct ImageRequest {
  scan @0 :Text;
  kind @1 :ImageKind;
  projection @2 :Projection;
  width @3 :UInt32;           # 0 x 0: the scan's grid
  height @4 :UInt32;
  sampling @5 :Sampling;
  stretch :union {
    minMax @6 :Void;          # the scan's value range
    percentiles @7 :Percentiles;
  }
  maxLatitudeDeg @8 :Float64 = 85;  # Mercator clamp
}

struct ImageResult {
  png @0 :Data;
  width @1 :UInt32;
  height @2 :UInt32;
}

# A perspective view from the scanner: by yaw/pitch/field of view, or fitted to a region of the
# equirect image (`asbuilt view`).
struct ViewRequest {
  scan @0 :Text;
  kind @1 :ImageKind;
  sampling @2 :Sampling;
  stretch :union {
    minMax @3 :Void;
    percentiles @4 :Percentiles;
  }
  camera :union {
    angles :group {
      yawDeg @5 :Float64;
      pitchDeg @6 :Float64;
      fovDeg @7 :Float64;     # horizontal
      width @8 :UInt32;
      height @9 :UInt32;
    }
    rect :group {
      u0 @10 :Float64;        # a region of the equirect image of size imageWidth x imageHeight
      v0 @11 :Float64;
      u1 @12 :Float64;
      v1 @13 :Float64;
      imageWidth @14 :UInt32; # 0: the scan's grid
      imageHeight @15 :UInt32;
      width @16 :UInt32;      # 0: from the region
      height @17 :UInt32;
    }
  }
  pickMap @18 :Bool;          # also return the pick map (format in engine/view_render.hpp)
}

struct ViewResult {
  png @0 :Data;
  pickMap @1 :Data;
  width @2 :UInt32;
  height @3 :UInt32;
  yawDeg @4 :Float64;
  pitchDeg @5 :Float64;
  fovDeg @6 :Float64;
  pixelsWithPoint @7 :UInt64;
}

enum PickImage {
  equirect @0;
  mercator @1;
  view @2;
}

struct PickRequest {
  scan @0 :Text;
  ray :union {
    direction :group {        # scanner frame, degrees
      azimuthDeg @1 :Float64;
      zenithDeg @2 :Float64;
    }
    pixel :group {            # the centre of pixel (u, v) of an image
      u @3 :Float64;
      v @4 :Float64;
      image @5 :PickImage;
      width @6 :UInt32;       # 0 x 0: the scan's grid (equirect, mercator); a view needs its size
      height @7 :UInt32;
      yawDeg @8 :Float64;     # view only
      pitchDeg @9 :Float64;
      fovDeg @10 :Float64;
    }
  }
  window @11 :UInt8 = 2;      # cells searched around the ray's cell (at most 64)
  surface :union {
    none @12 :Void;
    plane @13 :Plane;
    cylinder @14 :Cylinder;
  }
}

# n . p + d = 0, scanner frame.
struct Plane {
  normal @0 :Vec3;
  d @1 :Float64;
}

struct Cylinder {
  point @0 :Vec3;             # of the axis, scanner frame
  axis @1 :Vec3;
  radius @2 :Float64;
}

struct PickResult {
  ray @0 :Vec3;               # unit, scanner frame
  azimuthDeg @1 :Float64;
  zenithDeg @2 :Float64;
  found @3 :Bool;             # a return within the window
  scanner @4 :Vec3;           # the point, scanner frame
  world @5 :Vec3;
  range @6 :Float64;
  intensity @7 :Float32;
  cellColumn @8 :UInt32;
  cellRow @9 :UInt32;
  surfaceHit @10 :Bool;       # the ray meets the base surface
  surfaceDistance @11 :Float64;
  surfaceScanner @12 :Vec3;
  surfaceWorld @13 :Vec3;
}

# ---------------------------------------------------------------- visitor jobs (writable), parameters

enum ParameterType {
  integer @0;  # decimal, in [min, max]
  number @1;   # decimal or exponent notation, in [min, max]
  choice @2;   # one of `choices`
  flag @3;     # true or false (also 1 or 0)
}

# One parameter a visitor or a job accepts, as it declares it (engine/jobs/parameters.hpp): the
# value to give in a `Parameter` is text. `count` values of an integer or number parameter are
# separated by commas ("u0,v0,u1,v1").
struct ParameterDeclaration {
  name @0 :Text;              # the `Parameter.key`
  type @1 :ParameterType;
  defaultValue @2 :Text;      # as text; empty: none (the parameter is optional)
  help @3 :Text;
  min @4 :Float64;            # integer and number: the accepted range, inclusive
  max @5 :Float64;
  choices @6 :List(Text);     # choice: the accepted names
  count @7 :UInt32 = 1;       # integer and number: values per parameter
}

struct VisitorDescription {
  name @0 :Text;
  description @1 :Text;
  parameters @2 :List(ParameterDeclaration);
}

struct Parameter {
  key @0 :Text;
  value @1 :Text;
}

struct VisitorRequest {
  visitor @0 :Text;           # a name of Archive.visitors
  scan @1 :Text;              # id or name; empty: every scan
  parameters @2 :List(Parameter);  # as the CLI's options: "window" -> "7"
}

struct Progress {
  scan @0 :UInt32;
  scanIndex @1 :UInt32;       # 0-based among the job's scans
  scans @2 :UInt32;
  tilesDone @3 :UInt64;       # of this scan
  tilesTotal @4 :UInt64;      # 0 while unknown
  points @5 :UInt64;          # visited in this scan so far
}

# A plain call rather than `-> stream`: the server awaits each return, so a client that fails an
# update (or is gone) is noticed at once and its job cancelled, and a slow one gets fewer updates.
interface ProgressSink {
  update @0 (progress :Progress);
}

struct VisitorScanReport {
  scan @0 :UInt32;
  name @1 :Text;
  outputLayer @2 :Text;
  tiles @3 :UInt64;
  tilesDoneBefore @4 :UInt64; # finished by an earlier run of the same job (resumed)
  tilesVisited @5 :UInt64;
  pointsVisited @6 :UInt64;
  restarted @7 :Bool;
  seconds @8 :Float64;
}

interface Writer {
  # Runs a visitor as `asbuilt smooth|normals` does (one job per archive at a time; resumable).
  # Progress arrives about every 250 ms; dropping the call (or the connection) cancels the job
  # after the tiles in flight are committed.
  runVisitor @0 (request :VisitorRequest, progress :ProgressSink) -> (scans :List(VisitorScanReport));
  # Runs any job of Archive.jobs, those that write included (`detect` writes layer `labels`), as
  # Archive.runJob does; a writing job holds the archive's lock (one writing job at a time).
  runJob @1 (request :JobRequest, progress :ProgressSink) -> (result :JobResult);
  # Edits the feature model as `asbuilt model` does, one version each (under the archive's lock;
  # the store validates the whole model first: a refused edit, `invalidArgument` with the store's
  # message, changes nothing). `json` is {"description": "...", "added": [features],
  # "replaced": [features], "removed": [ids]} with features as `Archive.model` lists them (an
  # added feature with id 0, or none, gets the next free id). Answers {"version": {...},
  # "head": id}.
  editModel @2 (json :Text) -> (json :Text);
  # Moves the head back one version / forward to the version undone last: {"undone"|"redone":
  # {...}, "head": id}; `invalidArgument` when there is none.
  undoModel @3 () -> (json :Text);
  redoModel @4 () -> (json :Text);
}

# ---------------------------------------------------------------- the feature model

# Which version of the model a call reads.
struct ModelRequest {
  atHead @0 :Bool = true;
  version @1 :UInt64;         # when not atHead: a stored version, or 0 (the empty model)
}

struct ModelMeshRequest {
  model @0 :ModelRequest;
  features @1 :List(UInt64);  # ids; empty: every feature not consumed by a Boolean
  chordalTolerance @2 :Float64 = 0.001;  # metres, in (0, 1]
}

# One feature's solid tessellated, world frame.
struct FeatureMesh {
  id @0 :UInt64;
  vertices @1 :List(Float32); # x y z per vertex, metres
  triangles @2 :List(UInt32); # 3 vertex indices per triangle, counter-clockwise seen from outside
  solidVolume @3 :Float64;    # m³, of the exact solid the mesh approximates
}

# ---------------------------------------------------------------- jobs

# A whole piece of work the server runs as one call (`asbuilt detect`, `asbuilt fit`).
struct JobDescription {
  name @0 :Text;
  description @1 :Text;
  writes @2 :Bool;            # runs through Writer.runJob only
  parameters @3 :List(ParameterDeclaration);
}

struct JobRequest {
  job @0 :Text;               # a name of Archive.jobs
  scan @1 :Text;              # id or name; empty: every scan (a job may need one)
  parameters @2 :List(Parameter);  # checked against the job's declaration
}

struct JobResult {
  json @0 :Text;              # the job's result document (detect: the primitives table)
  summary @1 :Text;           # lines for a person, as the CLI prints them
}

# ---------------------------------------------------------------- the bootstrap interface

struct ServerStats {
  connections @0 :UInt32;
  callsInFlight @1 :UInt32;
  readers @2 :UInt32;         # LMDB reader slots the server process holds now (open snapshots)
  bufferedBytes @3 :UInt64;   # answers produced and not yet sent
  callsServed @4 :UInt64;
  callsFailed @5 :UInt64;
  connectionsRefused @6 :UInt64;  # over maxConnections
  connectionsAborted @7 :UInt64;  # ended for a bad message
  residentBytes @8 :UInt64;   # the server process's resident memory
  jobs @9 :UInt32;            # visitor jobs and jobs running (a cancelled one until it has stopped)
}

interface Archive {
  server @0 () -> (info :ServerInfo);
  info @1 () -> (summary :ArchiveSummary);
  scans @2 () -> (snapshot :UInt64, scans :List(ScanInfo), layers :List(LayerInfo));
  tiles @3 (request :TilesRequest, sink :TileSink) -> (summary :TilesSummary);
  points @4 (request :PointsRequest) -> (result :PointsResult);
  mesh @5 (request :MeshRequest) -> (mesh :Mesh);
  image @6 (request :ImageRequest) -> (image :ImageResult);
  view @7 (request :ViewRequest) -> (view :ViewResult);
  pick @8 (request :PickRequest) -> (pick :PickResult);
  visitors @9 () -> (visitors :List(VisitorDescription));
  # A Writer when the server is writable and `token` matches its token (when it has one).
  openWriter @10 (token :Text) -> (writer :Writer);
  stats @11 () -> (stats :ServerStats);
  jobs @12 () -> (jobs :List(JobDescription));
  # Runs a job that only reads (`fit`) on any server, with progress as Writer.runVisitor sends
  # it; dropping the call cancels the job. A job that writes fails `permissionDenied` here.
  runJob @13 (request :JobRequest, progress :ProgressSink) -> (result :JobResult);
  # The feature model (storage/model_store.hpp) as the JSON `asbuilt model A list --json` prints:
  # {"version", "frame", "units", "features": [...], "missing_scans": [...]}, from one snapshot.
  model @14 (request :ModelRequest) -> (json :Text);
  # Every version, as `asbuilt model A history --json` prints: {"head", "versions": [...]}.
  modelHistory @15 () -> (json :Text);
  # Features' solids as triangle meshes (a feature whose solid cannot be made fails the call
  # naming it; `tooLarge` past the answer limit).
  modelMesh @16 (request :ModelMeshRequest) -> (version :UInt64, meshes :List(FeatureMesh));
  # The scans' pose versions (storage/pose_history.hpp), as `asbuilt pose A history --json [--scan
  # ID]` prints them (engine/archive/pose_history_json.hpp): {"head", "scan"?, "versions": [{"id",
  # "parent", "description", "time", "time_unix_ms", "undone", "changes": [{"scan", "before",
  # "after", "rotation_deg", "translation_m"}]}]}. With `oneScan`, only the versions that moved
  # `scan`, each with that scan's change (`notFound` for a scan the archive lacks).
  poseHistory @17 (scan :UInt32, oneScan :Bool) -> (json :Text);
}
