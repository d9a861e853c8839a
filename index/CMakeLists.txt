# asbuilt_index: scan grids, tile grids and neighbourhoods (depends on storage only).
add_library(asbuilt_index STATIC
  tile_grid.cpp
  angular_grid.cpp
  angular_spacing.cpp
  projection.cpp
  perspective.cpp
)
target_link_libraries(asbuilt_index PUBLIC asbuilt_storage PRIVATE asbuilt_warnings)
