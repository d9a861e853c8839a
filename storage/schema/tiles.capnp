# asbuilt archive format: the Cap'n Proto messages stored (Zstd-compressed, checksummed by
# storage/blob_codec) in an archive's LMDB databases. Changing a field's meaning needs a new
# kFormatVersion in storage/archive_format.hpp; adding fields does not.
@0xc646bcfdc41b4593;

using Cxx = import "/capnp/c++.capnp";
$Cxx.namespace("asbuilt::schema");

# How a column's bytes are laid out before Zstd (storage/column_coding.hpp).
enum ColumnCoding {
  raw @0;                 # little-endian elements as they are
  shuffle @1;             # byte planes: all byte 0s, then all byte 1s, ...
  deltaZigzagShuffle @2;  # v[i] - v[i-1], zigzag to unsigned, then byte planes
}

struct Column {
  coding @0 :ColumnCoding;
  elementBytes @1 :UInt8;  # 1, 2, 4 or 8
  count @2 :UInt32;        # elements
  data @3 :Data;           # count * elementBytes bytes, coded
}

# Every tile names its own key, so a blob stored under the wrong key is caught by `verify`.
struct TileHeader {
  scan @0 :UInt32;
  layer @1 :UInt16;
  tileRow @2 :UInt16;
  tileCol @3 :UInt16;
  width @4 :UInt16;   # cells covered (border tiles are narrower or shorter than T)
  height @5 :UInt16;
}

# Points of one tile of a scan's grid, in the scanner frame, as a structure of arrays.
# Only cells with a return are stored: a cell absent from `cells` is a no-return cell.
struct PointTile {
  header @0 :TileHeader;
  count @1 :UInt32;
  quantum @2 :Float64;        # metres per coordinate step (archive setting)
  originX @3 :Int64;          # tile origin in quanta; x[i] is relative to it
  originY @4 :Int64;
  originZ @5 :Int64;
  cells @6 :Column;           # UInt32 cell index within the tile (row-major), strictly ascending
  x @7 :Column;               # Int32 quanta
  y @8 :Column;
  z @9 :Column;
  intensity @10 :Column;      # UInt16, 0..65535 maps to 0..1
  flags @11 :Column;          # UInt8: bit 0 outlier, bit 1 mixed pixel, bit 2 interpolated
  rgb @12 :Column;            # UInt8 × 3 per point; count 0 when the scan has no colour
  range @13 :Column;          # Float32 metres; count 0 means range = |xyz| (scanner frame)
}

# The grid mesh of seed 000 §4.2: vertices are the points of the same tile (vertex id = index in
# the PointTile); each triangle is stored once, in the tile that owns it (the ownership rules and
# the quad bits are in storage/mesh_tile.hpp).
enum MeshEncoding {
  lattice @0;   # triangles of the scan lattice: one code byte per cell in `quads`
  explicit @1;  # any triangles (Delaunay of binned clouds): three references each in `corners`
}

struct MeshTile {
  header @0 :TileHeader;
  vertexCount @1 :UInt32;    # points of the PointTile of the same tile
  triangleCount @2 :UInt32;  # triangles owned by this tile
  encoding @3 :MeshEncoding;
  # lattice: UInt8 per cell of the tile, row-major: bit 0 diagonal, bit 1 first triangle,
  # bit 2 second triangle of the quad whose top-left corner is the cell, bit 3 the lone
  # triangle of the quad to the left whose top-left corner has no return.
  quads @4 :Column;
  # explicit: UInt32 per corner, 3 per triangle: bits 0..27 vertex id, bits 28..31 the tile
  # holding the vertex: 8 = this tile, 0..7 = neighbour code (index/tile_grid.hpp).
  corners @5 :Column;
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
  name @0 :Text;          # "x", "nx", "confidence", "label", ...
  type @1 :ChannelType;
  components @2 :UInt8;   # values per point
  data @3 :Column;
}

# Derived per-point values (smoothed xyz, normals + confidence, labels, distances ...), in the
# point order of the tile's PointTile.
struct LayerTile {
  header @0 :TileHeader;
  count @1 :UInt32;
  channels @2 :List(Channel);
}

struct ScanStats {
  points @0 :UInt64;          # points stored (format 2: every point; format 1: cells with a return)
  noReturn @1 :UInt64;        # cells of the grid without a point
  droppedCollisions @2 :UInt64;  # format 1 only: binned points that lost their cell (not stored)
  bboxScanner @3 :List(Float64);  # xmin ymin zmin xmax ymax zmax; empty when no points
  bboxWorld @4 :List(Float64);
  intensityMin @5 :Float32;
  intensityMax @6 :Float32;
  stacked @7 :UInt64;         # points stored behind a nearer one in the same cell
  records @8 :UInt64;         # records the source held for this scan (0: not counted, format 1)
  invalid @9 :List(InvalidCount);  # records not stored, by reason; records = points + their sum
}

struct InvalidCount {
  reason @0 :Text;
  count @1 :UInt64;
}

struct ScanInfo {
  id @0 :UInt32;
  name @1 :Text;
  source @2 :Text;             # the file it came from
  columns @3 :UInt32;
  rows @4 :UInt32;
  tileSize @5 :UInt32;
  azimuthWraps @6 :Bool;
  structured @7 :Bool;         # lattice taken from the input (PTX rows/columns) or binned
  pose @8 :List(Float64);      # 16 values, row-major 4×4, world ← scanner
  azimuthStart @9 :Float64;    # radians, azimuth of column 0's centre
  azimuthStep @10 :Float64;    # radians per column (sign gives the direction)
  zenithStart @11 :Float64;    # radians, zenith of row 0's centre
  zenithStep @12 :Float64;
  hasColour @13 :Bool;
  stats @14 :ScanStats;
  sourceName @15 :Text;        # the scan's own name inside its file (E57), if any
  images @16 :List(SourceImage);  # images the file holds for this scan (storage/image_blob.hpp)
  attributes @17 :List(ScanAttribute);  # the channels of its `attributes` layer, in order
  camera @18 :PinholeCamera;   # set (fx > 0) when the lattice is a camera's pixels, not angles
}

# The pinhole model of a camera's organized cloud (a depth or stereo camera): cell (c, r) sees the
# camera's ray (u, v, 1), v = (r - cy) / fy, u = (c - cx - skew v) / fx, which in the scanner frame
# (x along the optical axis, z up the picture) is (1, -u, -v). Estimated at ingest from the points.
struct PinholeCamera {
  fx @0 :Float64;              # pixels per unit of x / z
  fy @1 :Float64;
  cx @2 :Float64;              # the principal point, in cells
  cy @3 :Float64;
  rms @4 :Float64;             # the fit's RMS reprojection error, pixels
  skew @5 :Float64;            # u = fx (x / z) + skew (y / z) + cx
}

# A per-point attribute the source carried (LAS classification, an E57 timeStamp, a PLY scalar
# property ...), kept as one channel of the scan's `attributes` value layer.
struct ScanAttribute {
  name @0 :Text;               # the channel's name
  type @1 :ChannelType;
  components @2 :UInt8;
  source @3 :Text;             # where it came from in the file ("LAS gps_time", ...)
}

# An image a scan file carries alongside the points (E57 images2D), as `info` lists it.
struct SourceImage {
  name @0 :Text;
  representation @1 :Text;     # pinhole, spherical, cylindrical, visualReference
  encoding @2 :Text;           # jpeg, png
  width @3 :UInt64;
  height @4 :UInt64;
  bytes @5 :UInt64;
  guid @6 :Text;               # the image's own (E57 guid)
  associatedScanGuid @7 :Text; # the E57 data3D guid it names
  pose @8 :List(Float64);      # 7 values: rotation w x y z, translation x y z; empty: none given
  parameters @9 :List(ImageParameter);  # the representation's numbers (focalLength, pixelWidth ...)
  stored @10 :Bool;            # its bytes are kept in the archive (storage/image_blob.hpp)
}

# A number of an image's representation, by its E57 element name.
struct ImageParameter {
  name @0 :Text;
  value @1 :Float64;
}

enum LayerKind {
  points @0;
  mesh @1;
  values @2;   # LayerTile
}

struct LayerInfo {
  id @0 :UInt16;
  name @1 :Text;
  kind @2 :LayerKind;
}

struct ArchiveSettings {
  formatVersion @0 :UInt32;
  quantum @1 :Float64;         # metres per coordinate step
  createdBy @2 :Text;
}
