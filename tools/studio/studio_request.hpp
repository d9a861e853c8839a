// The studio API's request parsing and error answers: query parameters (text, numbers, lists, a
// web-map zoom), JSON bodies and their id arrays, the cell under a web-map pixel, and the JSON
// answer and error status every route gives (400 bad input, 404 not found, 413 too large, 422
// unsupported, 500 others). Shared by the route files; no state.
// Thread-safety: plain functions.
#pragma once

#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "index/projection.hpp"
#include "storage/archive_meta.hpp"
#include "storage/status.hpp"
#include "tools/studio/studio_api.hpp"

namespace asbuilt::studio {

// A JSON answer with `status`.
ApiAnswer Json(const nlohmann::json& j, int status = 200);

// `{"error": "[code] message"}` with the HTTP status of the code (413 when `too_large`).
ApiAnswer Error(const Status& status, bool too_large = false);

// The query parameter `key`; kInvalidArgument naming it when absent or empty.
Result<std::string> Param(const ApiRequest& r, const std::string& key);

// The query parameter `key` as a finite number.
Result<double> Number(const ApiRequest& r, const std::string& key);

// "a,b,c,..." → exactly `n` finite numbers; kInvalidArgument naming the parameter otherwise.
Result<std::vector<double>> NumberList(const ApiRequest& r, const std::string& key, std::size_t n);

// The parameter `zoom`: a whole web-map zoom 0..kMaxZoom.
Result<int> Zoom(const ApiRequest& r);

// The request body as a JSON object; kBadInput saying what is wrong otherwise.
Result<nlohmann::json> Body(const ApiRequest& r);

// The ids of body field `key`: an array of unsigned integers.
Result<std::vector<std::uint64_t>> Ids(const nlohmann::json& body, const char* key);

// The cell of a web-map pixel of zoom `zoom` on `scan`'s lattice.
Result<CellPos> CellOfPixel(const ScanInfo& scan, int zoom, PixelPos pixel);

}  // namespace asbuilt::studio
