asbuilt_test(asbuilt_index_tests
  SOURCES tile_grid_test.cpp angular_grid_test.cpp angular_spacing_test.cpp
          projection_test.cpp
  LIBS asbuilt_index)
