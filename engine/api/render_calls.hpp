// The query API's image, view and pick calls as plain functions over the archive (its base and
// an unmerged --cluster job's shards: each call reads the store holding its scan), for every front
// of the archive service: the Cap'n Proto server (archive_service.cpp) and the browser studio
// (tools/studio/) call these, so each answers with exactly the bytes `asbuilt image|view` write
// and the point `asbuilt pick` prints.
//
// Owns: the queries of these calls (what a request asks for, already checked), the answer size
// bounds checked before any rendering, and rendering into an anonymous memory file (memfd) so the
// engine's renderers write the same PNG they write to a path.
// Thread-safety: free functions; each reads its own snapshot.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/archive/archive_federation.hpp"
#include "engine/imaging/image_render.hpp"
#include "engine/imaging/pick.hpp"
#include "engine/imaging/pick_ray.hpp"
#include "engine/imaging/view_render.hpp"
#include "index/perspective.hpp"
#include "storage/archive_meta.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt::api {

struct ImageQuery {
  std::string scan;
  ImageOptions options;  // without output, memory and threads
};

struct ViewQuery {
  std::string scan;
  ViewOptions options;  // without outputs, memory and threads
  bool by_angles = true;
  double yaw_deg = 0, pitch_deg = 0, fov_deg = 0;
  std::uint32_t width = 0, height = 0;
  PixelPos corner0, corner1;  // rect
  std::uint32_t image_width = 0, image_height = 0;
  bool pick_map = false;
};
// The camera of a view query on `scan`.
Result<PerspectiveCamera> ViewCamera(const ViewQuery& query, const ScanInfo& scan);

struct PickQuery {
  std::string scan;
  bool by_pixel = false;
  Angles direction;  // radians
  PixelRaySpec pixel;
  int window = 2;
  std::optional<BaseSurface> surface;
  TileCache* cells_cache = nullptr;  // Pick's: decoded tiles shared between calls, or null
};
// The ray of a pick query on `scan`.
Result<Vec3> PickRay(const PickQuery& query, const ScanInfo& scan);

// What one call may take: its answer's bytes, the memory and threads it renders with.
struct CallBudget {
  std::uint64_t max_result_bytes = 64ull << 20;
  std::uint64_t memory_bytes = 256ull << 20;
  unsigned threads = 0;
};

struct RenderedImage {
  std::vector<std::uint8_t> png;
  ImageSize size;
};
// The PNG RenderImage writes for `query`. An image whose PNG may exceed max_result_bytes is
// refused before rendering: kInvalidArgument with `*too_large` set.
Result<RenderedImage> ImageCall(const FederatedArchive& archive, const ImageQuery& query,
                                const CallBudget& budget, bool* too_large);

struct RenderedView {
  std::vector<std::uint8_t> png, pick_map;
  std::uint32_t width = 0, height = 0;
  double yaw_deg = 0, pitch_deg = 0, fov_deg = 0;
  std::uint64_t pixels_with_point = 0;
};
// The PNG (and pick map) RenderView writes for `query`; too large as ImageCall.
Result<RenderedView> ViewCall(const FederatedArchive& archive, const ViewQuery& query,
                              const CallBudget& budget, bool* too_large);

// What `asbuilt pick` finds for `query`.
Result<PickResult> PickCall(const FederatedArchive& archive, const PickQuery& query);

// Bytes a PNG of width × height pixels of `channels` bytes can take at most.
std::uint64_t PngBound(std::uint64_t width, std::uint64_t height, std::uint64_t channels);

}  // namespace asbuilt::api
