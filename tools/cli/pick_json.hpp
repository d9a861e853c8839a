// The JSON `asbuilt pick --json` prints for a pick: the point (scanner and world frames, range,
// intensity, cell; null when no return), the ray and its angles, and the surface's intersection
// when a surface was given. One document for the CLI and the browser studio's /api/pick.
// Thread-safety: a pure function.
#pragma once

#include <optional>
#include <string>

#include "engine/imaging/pick.hpp"

namespace asbuilt::cli {

std::string PickJson(const PickResult& pick, const std::optional<BaseSurface>& surface);

}  // namespace asbuilt::cli
