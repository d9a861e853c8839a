# asbuilt_registration: where scans stand (seed 001 §4.3, §5.1; algorithms/registration/README.md).
add_library(asbuilt_registration STATIC
  absolute_orientation.cpp
  registration_information.cpp
  line_registration.cpp
  line_matching.cpp
  target_registration.cpp
)
target_link_libraries(asbuilt_registration PUBLIC asbuilt_algorithms
                      PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json asbuilt_warnings)
