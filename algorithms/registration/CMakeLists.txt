# asbuilt_registration: where scans stand (seed 001 §4.3, §5.1; algorithms/registration/README.md).
# The solids target links OpenCASCADE privately; its headers here are OCCT-free.
add_library(asbuilt_registration STATIC
  absolute_orientation.cpp
  registration_information.cpp
  line_registration.cpp
  line_matching.cpp
  target_registration.cpp
  plane_accumulator.cpp
  gauss_map_planes.cpp
  model_planes.cpp
  plane_lines.cpp
  registration_json.cpp
)
target_link_libraries(asbuilt_registration PUBLIC asbuilt_algorithms asbuilt_model_solids
                      nlohmann_json::nlohmann_json
                      PRIVATE Eigen3::Eigen asbuilt_warnings)
