// asbuilt::client — the C++ client library of the query API (target `asbuilt_client`).
//
// Owns: one connection to an asbuilt server (`asbuilt serve`) and a blocking method per call of
// engine/api/asbuilt.capnp, answering in the plain types below. The library depends only on
// Cap'n Proto (capnp-rpc, kj-async) and the generated schema, not on the engine: another program
// links `asbuilt_client` alone (engine/api/README.md says how).
// Errors: every method throws client::Error with the server's code ("[notFound] ..." on the wire)
// or kDisconnected when the connection is gone; nothing else is thrown except std::bad_alloc and
// what your callbacks throw (rethrown after the call has been stopped).
// Thread-safety: a Client belongs to the thread that created it (Cap'n Proto's event loop is per
// thread); use one Client per thread. Several Clients may live in one thread.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace asbuilt::client {

enum class ErrorCode {
  kInvalidArgument,
  kBadInput,
  kNotFound,
  kCorruption,
  kIoError,
  kUnsupported,
  kCancelled,
  kInternal,
  kPermissionDenied,
  kTooLarge,
  kOverloaded,
  kUnimplemented,
  kDisconnected,  // no server at the address, or the connection ended
  kFailed,        // any other failure (the message says what)
};
std::string_view ErrorCodeName(ErrorCode code);

class Error : public std::runtime_error {
 public:
  Error(ErrorCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  ErrorCode code() const { return code_; }

 private:
  ErrorCode code_;
};

using Vec3 = std::array<double, 3>;

struct Box {
  Vec3 min{}, max{};
};

struct Limits {
  std::uint64_t max_message_bytes = 0, max_result_bytes = 0, stream_chunk_bytes = 0;
  std::uint32_t nesting_limit = 0, max_calls_per_connection = 0, max_connections = 0;
  std::uint32_t stream_stall_seconds = 0;
};

struct ServerInfo {
  std::uint32_t api_version = 0, format_version = 0;
  std::uint16_t blob_codec_version = 0;
  std::string server_version, archive;
  bool writable = false, token_required = false;
  Limits limits;
};

// The numbering is the wire's (and storage's) ChannelType.
enum class ChannelType {
  kFloat32,
  kFloat64,
  kInt32,
  kUint32,
  kUint16,
  kUint8,
  kInt16,
  kInt8,
  kInt64,
  kUint64
};

// A per-point attribute of a scan: one channel of its `attributes` value layer.
struct Attribute {
  std::string name;
  ChannelType type = ChannelType::kUint8;
  std::uint8_t components = 1;
  std::string source;  // where it came from in the file
};

struct ScanInfo {
  std::uint32_t id = 0;
  std::string name, source;
  std::uint32_t columns = 0, rows = 0, tile_size = 0;
  std::uint16_t tile_rows = 0, tile_cols = 0;
  bool azimuth_wraps = false, structured = false, has_colour = false;
  std::array<double, 16> pose{};  // row-major, world ← scanner
  double azimuth_start = 0, azimuth_step = 0, zenith_start = 0, zenith_step = 0;  // radians
  std::uint64_t points = 0, no_return = 0, stacked = 0, records = 0, dropped_collisions = 0;
  std::vector<std::pair<std::string, std::uint64_t>> invalid;  // reason, records
  bool has_bbox = false;
  Box bbox_scanner, bbox_world;
  float intensity_min = 0, intensity_max = 0;
  std::vector<Attribute> attributes;  // empty: no `attributes` layer
};

enum class LayerKind { kPoints, kMesh, kValues };

struct LayerInfo {
  std::uint16_t id = 0;
  std::string name;
  LayerKind kind = LayerKind::kPoints;
};

struct LayerUsage {
  std::uint32_t scan = 0;
  std::uint16_t layer = 0;
  std::string name;
  std::uint64_t tiles = 0, bytes = 0, raw_bytes = 0;
};

struct ArchiveSummary {
  std::uint64_t snapshot = 0;
  std::uint32_t format_version = 0;
  double quantum = 0;
  std::string created_by;
  std::vector<ScanInfo> scans;
  std::vector<LayerInfo> layers;
  std::vector<LayerUsage> usage;
  std::uint64_t points = 0, tile_bytes = 0, tile_raw_bytes = 0, disk_bytes = 0;
  std::uint64_t point_layer_bytes = 0;
  std::uint64_t model_version = 0;
  std::vector<std::pair<std::string, std::uint64_t>> model_features;  // type → count
};

struct ScanList {
  std::uint64_t snapshot = 0;
  std::vector<ScanInfo> scans;
  std::vector<LayerInfo> layers;
};

// Tile rows [row_begin, row_end) × columns [col_begin, col_end), clipped to the grid.
struct TileRect {
  std::uint16_t row_begin = 0, row_end = 65535, col_begin = 0, col_end = 65535;
};

enum class TileForm { kDecoded, kRaw };

struct TileQuery {
  std::string scan;  // id or name
  std::string layer = "points";
  TileRect rect;
  TileForm form = TileForm::kDecoded;
};

struct TileKey {
  std::uint32_t scan = 0;
  std::uint16_t layer = 0, row = 0, col = 0;
};

// Point i lies at (origin + (x[i], y[i], z[i])) · quantum metres in the scanner frame.
struct PointTile {
  std::uint16_t width = 0, height = 0;
  double quantum = 0;
  std::array<std::int64_t, 3> origin{};
  std::vector<std::uint32_t> cells;
  std::vector<std::int32_t> x, y, z;
  std::vector<std::uint16_t> intensity;
  std::vector<std::uint8_t> flags, rgb;
  std::vector<float> range;
};

struct Channel {
  std::string name;
  ChannelType type = ChannelType::kFloat32;
  std::uint8_t components = 1;
  std::vector<std::uint8_t> values;  // little-endian elements, point-major
};

struct LayerTile {
  std::uint16_t width = 0, height = 0;
  std::uint32_t count = 0;
  std::vector<Channel> channels;
};

// One of raw (the stored blob, storage/blob_codec.hpp), points or values is set.
struct Tile {
  TileKey key;
  std::vector<std::uint8_t> raw;
  std::optional<PointTile> points;
  std::optional<LayerTile> values;
};

struct TileSummary {
  std::uint64_t snapshot = 0, tiles = 0, bytes = 0;
  std::uint32_t scan = 0;
  std::uint16_t layer = 0;
};

struct PointQuery {
  Box box;                         // world frame
  std::vector<std::string> scans;  // empty: every scan
  std::uint64_t limit = 1000000;
  std::uint32_t step = 1;
};

struct ScanPoints {
  std::uint32_t scan = 0;
  std::vector<double> x, y, z;
  std::vector<float> intensity;
  std::vector<std::uint8_t> rgb;
};

struct PointSet {
  std::uint64_t snapshot = 0, tiles_read = 0;
  std::vector<ScanPoints> scans;
  bool truncated = false;
};

// Grid cells [column0, column1) × [row0, row1).
struct CellRect {
  std::uint32_t column0 = 0, row0 = 0, column1 = 0, row1 = 0;
};

// A triangle belongs to the region when its three corners do (asbuilt export-mesh).
struct MeshQuery {
  std::string scan;
  std::string layer = "mesh";
  enum class Region { kWhole, kCells, kBox } region = Region::kWhole;
  CellRect cells;
  Box box;             // in the answer's frame
  bool world = false;  // world frame, else the scanner frame
};

struct Mesh {
  std::vector<double> vertices;          // x y z per vertex
  std::vector<float> intensity;          // per vertex
  std::vector<std::uint32_t> triangles;  // 3 indices per triangle
};

enum class ImageKind {
  kReflectance,
  kRange,
  kNormals,
  kConfidence,
  kColour,
  kLabels,
  kDistance,
  kRegions
};
enum class Projection { kEquirect, kMercator };
enum class Sampling { kNearest, kBilinear };

struct Percentiles {
  double low = 1, high = 99;
};

struct ImageQuery {
  std::string scan;
  ImageKind kind = ImageKind::kReflectance;
  Projection projection = Projection::kEquirect;
  std::uint32_t width = 0, height = 0;  // 0 × 0: the scan's grid
  Sampling sampling = Sampling::kNearest;
  std::optional<Percentiles> percentiles;
  double max_latitude_deg = 85;
};

struct Image {
  std::vector<std::uint8_t> png;
  std::uint32_t width = 0, height = 0;
};

struct ViewQuery {
  std::string scan;
  ImageKind kind = ImageKind::kReflectance;
  Sampling sampling = Sampling::kNearest;
  std::optional<Percentiles> percentiles;
  bool by_angles = true;  // yaw/pitch/fov/size; else the region u0,v0,u1,v1 of the equirect image
  double yaw_deg = 0, pitch_deg = 0, fov_deg = 60;
  double u0 = 0, v0 = 0, u1 = 0, v1 = 0;
  std::uint32_t image_width = 0, image_height = 0;  // the equirect image the region is in
  std::uint32_t width = 0, height = 0;
  bool pick_map = false;
};

struct View {
  std::vector<std::uint8_t> png, pick_map;
  std::uint32_t width = 0, height = 0;
  double yaw_deg = 0, pitch_deg = 0, fov_deg = 0;
  std::uint64_t pixels_with_point = 0;
};

enum class PickImage { kEquirect, kMercator, kView };

struct PickQuery {
  std::string scan;
  bool by_pixel = false;
  double azimuth_deg = 0, zenith_deg = 0;  // the direction, when not by pixel
  double u = 0, v = 0;                     // the pixel, and its image:
  PickImage image = PickImage::kEquirect;
  std::uint32_t width = 0, height = 0;
  double yaw_deg = 0, pitch_deg = 0, fov_deg = 0;
  std::uint8_t window = 2;
  enum class Surface { kNone, kPlane, kCylinder } surface = Surface::kNone;
  Vec3 plane_normal{0, 0, 1};
  double plane_d = 0;
  Vec3 cylinder_point{}, cylinder_axis{0, 0, 1};
  double cylinder_radius = 1;
};

struct PickResult {
  Vec3 ray{};
  double azimuth_deg = 0, zenith_deg = 0;
  bool found = false;
  Vec3 scanner{}, world{};
  double range = 0;
  float intensity = 0;
  std::uint32_t cell_column = 0, cell_row = 0;
  bool surface_hit = false;
  double surface_distance = 0;
  Vec3 surface_scanner{}, surface_world{};
};

enum class ParameterType { kInteger, kNumber, kChoice, kFlag };

// A parameter as a visitor or job declares it; its value is given as text.
struct ParameterInfo {
  std::string name, default_value, help;  // default_value empty: optional, no default
  ParameterType type = ParameterType::kNumber;
  double min = 0, max = 0;           // integer, number: the accepted range
  std::vector<std::string> choices;  // choice: the accepted names
  std::uint32_t count = 1;           // integer, number: comma-separated values
};

struct VisitorInfo {
  std::string name, description;
  std::vector<ParameterInfo> parameters;
};

struct JobInfo {
  std::string name, description;
  bool writes = false;  // run it with RunJobAsWriter
  std::vector<ParameterInfo> parameters;
};

struct JobQuery {
  std::string job;
  std::string scan;  // empty: every scan (a job may need one)
  std::vector<std::pair<std::string, std::string>> parameters;
};

struct JobReport {
  std::string json;     // the job's result document
  std::string summary;  // lines for a person
};

struct VisitorQuery {
  std::string visitor;
  std::string scan;  // empty: every scan
  std::vector<std::pair<std::string, std::string>> parameters;
};

struct JobProgress {
  std::uint32_t scan = 0, scan_index = 0, scans = 0;
  std::uint64_t tiles_done = 0, tiles_total = 0, points = 0;
};

struct VisitorScanReport {
  std::uint32_t scan = 0;
  std::string name, output_layer;
  std::uint64_t tiles = 0, tiles_done_before = 0, tiles_visited = 0, points_visited = 0;
  bool restarted = false;
  double seconds = 0;
};

struct ServerStats {
  std::uint32_t connections = 0, calls_in_flight = 0, readers = 0;
  std::uint64_t buffered_bytes = 0, calls_served = 0, calls_failed = 0;
  std::uint64_t connections_refused = 0, connections_aborted = 0, resident_bytes = 0;
  std::uint32_t jobs = 0;  // visitor jobs and jobs running
};

// Which feature meshes Client::ModelMesh asks for.
struct ModelMeshQuery {
  std::optional<std::uint64_t> version;  // none: the head
  std::vector<std::uint64_t> features;   // ids; empty: every feature not consumed by a Boolean
  double chordal_tolerance = 0.001;      // metres
};

struct FeatureMesh {
  std::uint64_t id = 0;
  std::vector<float> vertices;           // x y z per vertex, world frame, metres
  std::vector<std::uint32_t> triangles;  // 3 indices per triangle, counter-clockwise outside
  double solid_volume = 0;               // m³, of the exact solid
};

struct ModelMeshes {
  std::uint64_t version = 0;
  std::vector<FeatureMesh> meshes;
};

struct ClientOptions {
  // The largest message accepted from the server (answers are at most the server's per-call
  // limit, 64 MiB by default).
  std::uint64_t max_message_bytes = 512ull << 20;
};

using TileCallback = std::function<void(Tile&& tile)>;
using ProgressCallback = std::function<void(const JobProgress& progress)>;

class Client {
 public:
  // "HOST:PORT" ("127.0.0.1:7411", "[::1]:7411") or "unix:PATH". Connecting is lazy: a server
  // that is not there shows as kDisconnected on the first call.
  explicit Client(const std::string& address, const ClientOptions& options = {});
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  ServerInfo Server();
  ArchiveSummary Info();
  ScanList Scans();
  // Streams the tiles of the rectangle to `on_tile` in key order (row-major), all from one
  // snapshot; returns when the last has been handed over. Throws kFailed when fewer tiles
  // arrived than the server sent.
  TileSummary Tiles(const TileQuery& query, const TileCallback& on_tile);
  PointSet Points(const PointQuery& query);
  Mesh MeshRegion(const MeshQuery& query);
  Image RenderImage(const ImageQuery& query);
  View RenderView(const ViewQuery& query);
  PickResult Pick(const PickQuery& query);
  std::vector<VisitorInfo> Visitors();
  // Runs a visitor job on a writable server (`token`: what its token file holds, or empty);
  // `on_progress` is called about four times a second while it runs.
  std::vector<VisitorScanReport> RunVisitor(const VisitorQuery& query, const std::string& token,
                                            const ProgressCallback& on_progress);
  std::vector<JobInfo> Jobs();
  // Runs a job that only reads, on any server; one that writes is refused (kPermissionDenied).
  // Throwing from `on_progress` cancels the job (the call returns once it has stopped).
  JobReport RunJob(const JobQuery& query, const ProgressCallback& on_progress);
  // Runs any job through a writer of a writable server (`token` as for RunVisitor).
  JobReport RunJobAsWriter(const JobQuery& query, const std::string& token,
                           const ProgressCallback& on_progress);
  ServerStats Stats();

  // The feature model (the head, or `version`) as the JSON `asbuilt model A list --json`
  // prints, and its versions as `model A history --json` prints them.
  std::string Model(std::optional<std::uint64_t> version = std::nullopt);
  std::string ModelHistory();
  // The pose versions as `asbuilt pose A history --json [--scan ID]` prints them: every one, or
  // (with `scan`) those that moved that scan.
  std::string PoseHistory(std::optional<std::uint32_t> scan = std::nullopt);
  // Edits through a writer (`token` as for RunVisitor): `json` as Writer.editModel documents it;
  // the answers are JSON (the version written, undone or redone, and the head).
  std::string EditModel(const std::string& json, const std::string& token);
  std::string UndoModel(const std::string& token);
  std::string RedoModel(const std::string& token);
  ModelMeshes ModelMesh(const ModelMeshQuery& query);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace asbuilt::client
