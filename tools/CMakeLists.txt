# tools: the asbuilt CLI (build/<preset>/bin/asbuilt).
add_subdirectory(simulator)
add_executable(asbuilt
  cli/main.cpp
  cli/exit_codes.cpp
  cli/common_options.cpp
  cli/command.cpp
  cli/cmd_info.cpp
  cli/cmd_verify.cpp
  cli/cmd_ingest.cpp
  cli/cmd_export_points.cpp
  cli/cmd_simulate.cpp
  cli/cmd_smooth.cpp
  cli/cmd_normals.cpp
  cli/cmd_image.cpp
  cli/cmd_view.cpp
  cli/cmd_pick.cpp
  cli/cmd_tiles.cpp
  cli/cmd_mesh.cpp
  cli/cmd_export_mesh.cpp
  cli/cmd_fit.cpp
  cli/cmd_detect.cpp
  cli/primitive_json.cpp
  cli/visitor_command.cpp
  cli/summary_print.cpp
  cli/cmd_serve.cpp
  cli/cmd_query.cpp
  cli/cmd_bench.cpp
)
target_link_libraries(asbuilt PRIVATE asbuilt_server asbuilt_client)
target_link_libraries(asbuilt PRIVATE asbuilt_algorithms asbuilt_simulator CLI11::CLI11
                                      nlohmann_json::nlohmann_json asbuilt_warnings)
target_compile_definitions(asbuilt PRIVATE ASBUILT_VERSION="${PROJECT_VERSION}")
