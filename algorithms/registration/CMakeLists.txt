# asbuilt_registration: where scans stand (seed 001 §4.3, §5.1; algorithms/registration/README.md).
add_library(asbuilt_registration STATIC
  point_kdtree.cpp
  scan_cloud.cpp
  icp.cpp
)
target_link_libraries(asbuilt_registration PUBLIC asbuilt_algorithms
                      PRIVATE Eigen3::Eigen TBB::tbb asbuilt_warnings)
