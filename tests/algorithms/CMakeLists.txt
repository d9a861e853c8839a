asbuilt_test(asbuilt_algorithms_tests
  SOURCES robust_weights_test.cpp smoothing_test.cpp normals_test.cpp
    grid_mesh_test.cpp primitive_fit_test.cpp
    standards_test.cpp region_growing_test.cpp detect_test.cpp mixed_pixels_test.cpp mixed_readers_test.cpp
    feature_edit_test.cpp feature_json_test.cpp model_truth_test.cpp
    model_input_codec_test.cpp
  LIBS asbuilt_algorithms asbuilt_model asbuilt_testkit_scenes asbuilt_job_table)
asbuilt_test(asbuilt_model_tests
  SOURCES model_construct_test.cpp model_auto_test.cpp steel_search_test.cpp
    model_end_search_test.cpp model_flange_pairs_test.cpp model_hidden_joints_test.cpp
    pipe_points.cpp round_bar_test.cpp steel_repeat_test.cpp steel_member_test.cpp
    model_ductile_test.cpp model_elbow_legs_test.cpp
  LIBS asbuilt_model_construct Eigen3::Eigen)
# The model's solids (OpenCASCADE) in their own binary, so that the other algorithm tests do not
# link OCCT.
asbuilt_test(asbuilt_model_solids_tests
  SOURCES model/solid_test.cpp model/model_export_test.cpp
  LIBS asbuilt_model_solids asbuilt_formats asbuilt_testkit)
# Registration (algorithms/registration/): planes, lines and their JSON, line registration and
# matching, sphere targets, ICP, global alignment, real-data pairs, the pose graph and the site
# pipeline (the site test drives `asbuilt simulate` and `ingest` as child processes).
asbuilt_test(asbuilt_registration_tests
  SOURCES registration/plane_meshes.cpp registration/gauss_map_planes_test.cpp
    registration/plane_lines_test.cpp registration/model_planes_test.cpp
    registration/registration_json_test.cpp registration/model_view_test.cpp
    registration/line_registration_test.cpp registration/line_matching_test.cpp
    registration/target_registration_test.cpp registration/synthetic_lines.cpp
    registration/icp_test.cpp registration/real_pairs_test.cpp
    registration/ring_site.cpp registration/pose_graph_test.cpp
    registration/site_registration_test.cpp registration/periodic_hall_test.cpp
    registration/registered_pair_codec_test.cpp registration/target_free_directions_test.cpp
    registration/global_alignment_test.cpp
    registration/icp_information_test.cpp registration/scan_cloud_mixed_test.cpp
    registration/sphere_targets_test.cpp registration/target_fusion_test.cpp
    registration/unposed_hall_test.cpp
  LIBS asbuilt_registration asbuilt_model_solids asbuilt_testkit_scenes asbuilt_testkit
    asbuilt_simulator)
target_compile_definitions(asbuilt_registration_tests PRIVATE ASBUILT_CLI="$<TARGET_FILE:asbuilt>")
add_dependencies(asbuilt_registration_tests asbuilt)
# Updating solid models with local meshes (algorithms/update/): mesh validity, mesh to solid,
# closed meshes, the distance field K and its layer.
asbuilt_test(asbuilt_update_tests
  SOURCES update/mesh_validity_test.cpp update/mesh_solid_test.cpp update/mesh_input_test.cpp
    update/mesh_measures_test.cpp update/distance_field_test.cpp
    update/distance_layer_test.cpp update/distance_sign_test.cpp update/model_remesh_test.cpp
    update/region_closing_test.cpp update/region_extrusion_test.cpp update/solid_boolean_test.cpp update/layered_update_test.cpp
    update/discrete_contour_test.cpp update/segment_monument_test.cpp
  LIBS asbuilt_update asbuilt_model_solids asbuilt_testkit asbuilt_simulator CGAL::CGAL)
# The segmentation test drives `asbuilt simulate`, `ingest`, `mesh` and `distance`.
target_compile_definitions(asbuilt_update_tests PRIVATE ASBUILT_CLI="$<TARGET_FILE:asbuilt>")
add_dependencies(asbuilt_update_tests asbuilt)
