// The simulator's built-in scenes, generated in code (deterministic: no randomness beyond the
// height fields' fixed noise seeds).
//
//   pipe-rack  a steel pipe rack in a hall: H-beam bents and longitudinal beams with bracing,
//              pipes of ASME B36.10M and JIS G 3452/3454 outer diameters on pipe shoes, flange
//              pairs (ASME B16.5 class 150 / JIS B 2220 10K outer diameters), long-radius elbows
//              (1.5·NPS bend radius, ASME B16.9), tees, concentric reducers, tanks, pumps, a
//              horizontal vessel, floor, walls and roof (≈ 500 objects).
//   hall       a historic hall: walls with pilasters and dark window panes, two arcades of
//              columns (plinth, base moulding torus, shaft, capital frustum, abacus) carrying
//              semicircular arches, transverse arches over nave and aisles, a stepped dais.
//   monument   a stepped earthen platform: eroded terrace tops, a façade with a breach cavity,
//              a flight of eroded steps and rubble at the foot of the breach (for the
//              solid-update pipeline of seed 001).
//   targets    accuracy targets: 145 mm and 200 mm spheres on thin poles, flat high-albedo
//              boards and wall targets, a floor and four walls open to the sky.
// Owns: their construction. Thread-safety: pure functions.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "storage/status.hpp"
#include "tools/simulator/scene.hpp"

namespace asbuilt::sim {

std::vector<std::string> BuiltinSceneNames();

// The prepared scene; kNotFound (listing the names) for an unknown name.
Result<Scene> BuiltinScene(std::string_view name);

}  // namespace asbuilt::sim
