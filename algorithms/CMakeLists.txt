# asbuilt_algorithms: the papers' algorithms as visitors and region functions (depends on engine).
add_library(asbuilt_algorithms STATIC
  robust_weights.cpp
)
target_link_libraries(asbuilt_algorithms PUBLIC asbuilt_engine PRIVATE asbuilt_warnings)
