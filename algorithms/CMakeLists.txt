# asbuilt_algorithms: the papers' algorithms as visitors and region functions (depends on engine).
add_library(asbuilt_algorithms STATIC
  robust_weights.cpp
  smoothing.cpp
  normals.cpp
  grid_mesh.cpp
  binned_mesh.cpp
  primitive.cpp
  primitive_fit.cpp
  visitor_table.cpp
)
target_link_libraries(asbuilt_algorithms PUBLIC asbuilt_engine PRIVATE Eigen3::Eigen CGAL::CGAL asbuilt_warnings)
