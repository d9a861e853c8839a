// Between the engine's types and the query API's messages (engine/api/asbuilt.capnp), on the
// server side. Internal to the server library: it includes the generated Cap'n Proto header.
//
// Owns: filling answers from engine results, and reading requests into engine options with their
// checks (a request is untrusted: every enum, size and number is validated here, errors are
// kInvalidArgument naming the field).
// Thread-safety: pure functions; builders belong to the calling (event loop) thread.
#pragma once

#include <optional>
#include <span>

#include "engine/api/asbuilt.capnp.h"
#include "engine/api/render_calls.hpp"
#include "engine/archive/archive_summary.hpp"
#include "engine/imaging/image_render.hpp"
#include "engine/imaging/pick.hpp"
#include "engine/imaging/pick_ray.hpp"
#include "engine/imaging/view_render.hpp"
#include "engine/jobs/job.hpp"
#include "engine/mesh/mesh_export.hpp"
#include "engine/points/point_query.hpp"
#include "engine/visit/visitor_job.hpp"
#include "engine/visit/visitor_registry.hpp"
#include "index/perspective.hpp"
#include "storage/layer_tile.hpp"
#include "storage/point_tile.hpp"

namespace asbuilt::api {

// ------------------------------------------------------------------ answers

void FillScan(const ScanInfo& scan, wire::ScanInfo::Builder out);
void FillLayer(const LayerInfo& layer, wire::LayerInfo::Builder out);
void FillSummary(const ArchiveSummary& summary, wire::ArchiveSummary::Builder out);
void FillPointTile(const PointTile& tile, wire::PointTile::Builder out);
void FillLayerTile(const LayerTile& tile, wire::LayerTile::Builder out);
void FillPoints(const PointQueryResult& result, wire::PointsResult::Builder out);
void FillPick(const PickResult& pick, wire::PickResult::Builder out);
void FillMesh(const StitchedMesh& mesh, wire::Mesh::Builder out);
void FillVisitorReport(const VisitorJobReport& report, const std::string& output_layer,
                       capnp::List<wire::VisitorScanReport>::Builder out);
// Declared parameters as the `visitors` and `jobs` listings give them.
void FillParameters(std::span<const ParameterSpec> specs,
                    capnp::List<wire::ParameterDeclaration>::Builder out);
void FillVisitorDescription(const VisitorEntry& entry, wire::VisitorDescription::Builder out);
void FillJobDescription(const JobEntry& entry, wire::JobDescription::Builder out);

// Bytes of a decoded tile's columns, and about what it occupies in a message (for chunking and
// limits).
std::uint64_t ColumnBytes(const PointTile& tile);
std::uint64_t ColumnBytes(const LayerTile& tile);
std::uint64_t WireBytes(const PointTile& tile);
std::uint64_t WireBytes(const LayerTile& tile);

// ------------------------------------------------------------------ requests

struct TilesQuery {
  std::string scan, layer;
  std::uint16_t row_begin = 0, row_end = 0, col_begin = 0, col_end = 0;
  bool raw = false;
};
Result<TilesQuery> ReadTilesRequest(wire::TilesRequest::Reader request);

Result<PointQuery> ReadPointsRequest(wire::PointsRequest::Reader request);

Result<ImageQuery> ReadImageRequest(wire::ImageRequest::Reader request);

Result<ViewQuery> ReadViewRequest(wire::ViewRequest::Reader request);

Result<PickQuery> ReadPickRequest(wire::PickRequest::Reader request);

struct MeshQuery {
  std::string scan, layer;
  MeshRegion region;
  CoordinateFrame frame = CoordinateFrame::kScanner;
};
Result<MeshQuery> ReadMeshRequest(wire::MeshRequest::Reader request);

struct VisitorQuery {
  std::string visitor, scan;
  ParameterTexts parameters;
};
Result<VisitorQuery> ReadVisitorRequest(wire::VisitorRequest::Reader request);

struct JobQuery {
  std::string job, scan;
  ParameterTexts parameters;
};
Result<JobQuery> ReadJobRequest(wire::JobRequest::Reader request);

}  // namespace asbuilt::api
