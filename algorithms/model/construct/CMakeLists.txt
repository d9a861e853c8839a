# asbuilt_model_construct: model features from data — ports, construction (pipe, elbow, tee,
# reducer, flange, prism) and automatic modelling of piping from detected primitives. Plain C++
# over Eigen: no OCCT here (solids are algorithms/model/solids/).
add_library(asbuilt_model_construct STATIC
  ports.cpp
  construct.cpp
  auto_model.cpp
  world_primitives.cpp
  outline.cpp
  flange_search.cpp
  branch_search.cpp
  elbow_search.cpp
  reducer_search.cpp
  end_search.cpp
  pipe_family.cpp
  run_flanges.cpp
  section_fit.cpp
  steel_search.cpp
  steel_frame.cpp
  round_bar.cpp
  steel_repeat.cpp
  steel_member.cpp
)
target_link_libraries(asbuilt_model_construct PUBLIC asbuilt_algorithms asbuilt_model
                      PRIVATE Eigen3::Eigen asbuilt_warnings)
