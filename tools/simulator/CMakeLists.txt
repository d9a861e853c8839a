# asbuilt_simulator: the terrestrial laser scanner simulator behind `asbuilt simulate` — scene
# geometry and ray casting (BVH), the beam/noise model, PTX and labels output, built-in scenes.
add_library(asbuilt_simulator STATIC
  geometry.cpp
  torus.cpp
  heightfield.cpp
  scene.cpp
  bvh.cpp
  beam_model.cpp
  ptx_format.cpp
  labels_file.cpp
  byte_sink.cpp
  simulator.cpp
  scene_json.cpp
  scene_json_write.cpp
  builtin_scenes.cpp
  prism.cpp
  csg.cpp
  slab_model.cpp
  scene_mesh.cpp
  survey_layout.cpp
)
target_link_libraries(asbuilt_simulator
  PUBLIC asbuilt_storage Eigen3::Eigen TBB::tbb nlohmann_json::nlohmann_json
  PRIVATE asbuilt_warnings)
