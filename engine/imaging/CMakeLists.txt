# asbuilt_imaging: images, perspective views, tile pyramids and picking (seed 000 §3, §5.1).
add_library(asbuilt_imaging STATIC
  cell_window.cpp
  image_shading.cpp
  png_writer.cpp
  image_overlay.cpp
  image_render.cpp
  view_render.cpp
  pick.cpp
  pick_ray.cpp
  image_pyramid.cpp
  pyramid_tile.cpp
  shading_choice.cpp
  stored_overview.cpp
)
target_link_libraries(asbuilt_imaging PUBLIC asbuilt_run asbuilt_tiles asbuilt_index
                                      PRIVATE TBB::tbb PNG::PNG asbuilt_warnings)
