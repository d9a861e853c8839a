# asbuilt_registration: where scans stand (seed 001 §4.3, §5.1; algorithms/registration/README.md).
add_library(asbuilt_registration STATIC
  point_kdtree.cpp
  scan_cloud.cpp
  icp.cpp
  global_alignment.cpp
)
target_link_libraries(asbuilt_registration PUBLIC asbuilt_algorithms
                      PRIVATE Eigen3::Eigen TBB::tbb asbuilt_warnings)
# PCL (FPFH features and SampleConsensusPrerejective) for the global alignment, in
# global_alignment.cpp only.
find_package(PCL 1.13 REQUIRED COMPONENTS common search kdtree features registration)
target_include_directories(asbuilt_registration SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(asbuilt_registration PRIVATE ${PCL_LIBRARIES})
# GCC 12 flags Eigen's Umeyama (inlined from PCL's SVD transformation estimation) as reading past
# a 3-vector with an SSE load; the code is Eigen's, not ours.
set_source_files_properties(global_alignment.cpp PROPERTIES COMPILE_OPTIONS -Wno-array-bounds)
