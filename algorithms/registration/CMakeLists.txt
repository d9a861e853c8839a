# asbuilt_registration: where scans stand (seed 001 §4.3, §5.1; algorithms/registration/README.md).
add_library(asbuilt_registration STATIC
  link_graph.cpp
  pose_graph.cpp
  site_registration.cpp
  site_report.cpp
)
target_link_libraries(asbuilt_registration PUBLIC asbuilt_algorithms nlohmann_json::nlohmann_json
                      PRIVATE Ceres::ceres Eigen3::Eigen asbuilt_warnings)
