# asbuilt_registration: where scans stand (seed 001 §4.3, §5.1; algorithms/registration/README.md).
# A model's faces come from the solids target (which links OpenCASCADE privately), linked
# privately here: no header of this target includes the solids'.
add_library(asbuilt_registration STATIC
  plane_accumulator.cpp
  gauss_map_planes.cpp
  model_planes.cpp
  plane_lines.cpp
  registration_json.cpp
  absolute_orientation.cpp
  registration_information.cpp
  line_registration.cpp
  line_matching.cpp
  target_registration.cpp
)
target_link_libraries(asbuilt_registration PUBLIC asbuilt_algorithms nlohmann_json::nlohmann_json
                      PRIVATE asbuilt_model_solids Eigen3::Eigen asbuilt_warnings)
