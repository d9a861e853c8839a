asbuilt_test(asbuilt_algorithms_tests
  SOURCES robust_weights_test.cpp smoothing_test.cpp normals_test.cpp
    grid_mesh_test.cpp primitive_fit_test.cpp
    standards_test.cpp region_growing_test.cpp detect_test.cpp
    feature_edit_test.cpp feature_json_test.cpp
  LIBS asbuilt_algorithms asbuilt_model asbuilt_testkit_scenes)
