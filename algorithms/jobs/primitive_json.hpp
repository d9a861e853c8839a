// JSON of fitted base surfaces, as the fit and detect jobs report them (`asbuilt fit --json`,
// `asbuilt detect`): `type`, the parameters in the frame of the points (planes `normal`/`offset`,
// cylinders `axis_point`, `axis_dir`, `radius`, cones also `half_angle_deg`, spheres
// `center`/`radius`, tori `center`, `axis_dir`, `major_radius`, `minor_radius`), `rms`,
// `inliers`, `scale`, `iterations` and the one-sigma `uncertainty`; and reading the surface back
// from such JSON (a file `pick --surface` takes). Its header carries nlohmann::json: for the
// jobs' and the CLI's .cpp files.
// Thread-safety: pure functions.
#pragma once

#include <nlohmann/json.hpp>

#include "algorithms/primitive_fit.hpp"

namespace asbuilt {

nlohmann::json Vec3Json(const Vec3& v);
nlohmann::json FitJson(const FitResult& fit);
// The surface of a FitJson object (its `type` and parameters; the statistics are not needed).
// kBadInput naming the missing or malformed field.
Result<Primitive> PrimitiveFromJson(const nlohmann::json& j);

}  // namespace asbuilt
