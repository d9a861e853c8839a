// JSON of fitted base surfaces, as the fit and detect jobs report them (`asbuilt fit --json`,
// `asbuilt detect`): `type`, the parameters in the frame of the points (planes `normal`/`offset`,
// cylinders `axis_point`, `axis_dir`, `radius`, cones also `half_angle_deg`, spheres
// `center`/`radius`, tori `center`, `axis_dir`, `major_radius`, `minor_radius`), `rms`,
// `inliers`, `scale`, `iterations` and the one-sigma `uncertainty`. Internal to the jobs'
// .cpp files (its header carries nlohmann::json).
// Thread-safety: pure functions.
#pragma once

#include <nlohmann/json.hpp>

#include "algorithms/primitive_fit.hpp"

namespace asbuilt {

nlohmann::json Vec3Json(const Vec3& v);
nlohmann::json FitJson(const FitResult& fit);

}  // namespace asbuilt
