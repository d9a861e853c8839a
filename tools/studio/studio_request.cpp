#include "tools/studio/studio_request.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace asbuilt::studio {

using nlohmann::json;

ApiAnswer Json(const json& j, int status) {
  return {status, "application/json", j.dump()};
}

ApiAnswer Error(const Status& status, bool too_large) {
  int code = 500;
  switch (status.code()) {
    case StatusCode::kInvalidArgument:
    case StatusCode::kBadInput:
      code = 400;
      break;
    case StatusCode::kNotFound:
      code = 404;
      break;
    case StatusCode::kUnsupported:
      code = 422;
      break;
    default:
      break;
  }
  if (too_large) code = 413;
  return Json(
      {{"error", "[" + std::string(StatusCodeName(status.code())) + "] " + status.message()}},
      code);
}

Result<std::string> Param(const ApiRequest& r, const std::string& key) {
  const auto it = r.query.find(key);
  if (it == r.query.end() || it->second.empty())
    return Status::InvalidArgument("parameter " + key + " is missing");
  return it->second;
}

Result<double> Number(const ApiRequest& r, const std::string& key) {
  ASBUILT_ASSIGN_OR_RETURN(const std::string text, Param(r, key));
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (*end != '\0' || !std::isfinite(v))
    return Status::InvalidArgument("parameter " + key + ": '" + text + "' is not a number");
  return v;
}

Result<std::vector<double>> NumberList(const ApiRequest& r, const std::string& key, std::size_t n) {
  ASBUILT_ASSIGN_OR_RETURN(const std::string text, Param(r, key));
  std::vector<double> values;
  for (std::size_t at = 0; at <= text.size();) {
    const std::size_t comma = std::min(text.find(',', at), text.size());
    const std::string part = text.substr(at, comma - at);
    char* end = nullptr;
    const double v = std::strtod(part.c_str(), &end);
    if (part.empty() || *end != '\0' || !std::isfinite(v))
      return Status::InvalidArgument("parameter " + key + ": '" + part + "' is not a number");
    values.push_back(v);
    at = comma + 1;
  }
  if (values.size() != n)
    return Status::InvalidArgument("parameter " + key + ": " + std::to_string(values.size()) +
                                   " numbers, not " + std::to_string(n));
  return values;
}

Result<int> Zoom(const ApiRequest& r) {
  ASBUILT_ASSIGN_OR_RETURN(const double z, Number(r, "zoom"));
  if (z < 0 || z > web_map::kMaxZoom || z != std::floor(z))
    return Status::InvalidArgument("parameter zoom: " + std::to_string(z) + " is not 0..16");
  return static_cast<int>(z);
}

Result<json> Body(const ApiRequest& r) {
  json j = json::parse(r.body, nullptr, false);
  if (j.is_discarded())
    return Status::BadInput("the request body is not valid JSON (" + std::to_string(r.body.size()) +
                            " bytes)");
  if (!j.is_object()) return Status::BadInput("the request body is not a JSON object");
  return j;
}

Result<std::vector<std::uint64_t>> Ids(const json& body, const char* key) {
  if (!body.contains(key) || !body[key].is_array())
    return Status::BadInput(std::string(key) + ": not an array of feature ids");
  std::vector<std::uint64_t> ids;
  for (const json& id : body[key]) {
    if (!id.is_number_unsigned())
      return Status::BadInput(std::string(key) + ": not an array of feature ids");
    ids.push_back(id.get<std::uint64_t>());
  }
  return ids;
}

Result<CellPos> CellOfPixel(const ScanInfo& scan, int zoom, PixelPos pixel) {
  ASBUILT_ASSIGN_OR_RETURN(const ScanLattice lattice, ScanLattice::FromScan(scan));
  return lattice.CellAt(web_map::AnglesAt(zoom, pixel));
}

}  // namespace asbuilt::studio
