# tools: the asbuilt CLI (build/<preset>/bin/asbuilt).
add_subdirectory(simulator)
add_subdirectory(io_bench)
add_subdirectory(cluster)
# The parts of the CLI that tests drive in-process too: commands and their common options,
# options generated from declared parameters, the visitor commands, SIGINT as cancel, and
# `--cluster` for the commands that run jobs over an archive's scans.
add_library(asbuilt_cli_lib STATIC
  cli/command.cpp
  cli/common_options.cpp
  cli/parameter_options.cpp
  cli/interrupt.cpp
  cli/visitor_command.cpp
  cli/cluster_command.cpp
)
target_link_libraries(asbuilt_cli_lib PUBLIC asbuilt_algorithms asbuilt_job_table asbuilt_cluster CLI11::CLI11 PRIVATE asbuilt_warnings)

# The plain functions behind CLI commands that the browser studio (tools/studio/) calls too: the
# model's edits made from data (from-fit, connect), the model functions of the query server, the
# pick document, the model's outlines.
add_library(asbuilt_cli_calls STATIC cli/model_make.cpp cli/model_api.cpp cli/pick_json.cpp
                                     cli/model_outlines.cpp)
target_link_libraries(asbuilt_cli_calls
  PUBLIC asbuilt_algorithms asbuilt_model asbuilt_model_construct asbuilt_model_solids
         asbuilt_server
  PRIVATE asbuilt_job_table nlohmann_json::nlohmann_json asbuilt_warnings)

# The browser modeller (tools/studio/README.md).
add_subdirectory(studio)

add_executable(asbuilt
  cli/main.cpp
  cli/exit_codes.cpp
  cli/cmd_info.cpp
  cli/federated_scan.cpp
  cli/cmd_verify.cpp
  cli/cmd_ingest.cpp
  cli/cmd_export_points.cpp
  cli/cmd_export_image.cpp
  cli/cmd_simulate.cpp
  cli/cmd_image.cpp
  cli/cmd_view.cpp
  cli/cmd_pick.cpp
  cli/surface_file.cpp
  cli/cmd_tiles.cpp
  cli/overview_write.cpp
  cli/cmd_export_mesh.cpp
  cli/cmd_fit.cpp
  cli/cmd_detect.cpp
  cli/plane_source.cpp
  cli/cmd_planes.cpp
  cli/cmd_lines.cpp
  cli/cmd_distance.cpp
  cli/cmd_segment.cpp
  cli/segment_options.cpp
  cli/cmd_update_solid.cpp
  cli/cmd_model.cpp
  cli/cmd_model_make.cpp
  cli/model_auto_cluster.cpp
  cli/cmd_pose.cpp
  cli/cmd_register.cpp
  cli/time_text.cpp
  cli/cmd_export_model.cpp
  cli/cmd_check_solid.cpp
  cli/cmd_mesh_to_solid.cpp
  cli/cmd_remesh.cpp
  cli/cmd_close.cpp
  cli/cmd_boolean.cpp
  cli/summary_print.cpp
  cli/cmd_serve.cpp
  cli/cmd_studio.cpp
  cli/cmd_query.cpp
  cli/query_jobs.cpp
  cli/query_model.cpp
  cli/cmd_bench.cpp
  cli/cmd_merge.cpp
)
target_link_libraries(asbuilt PRIVATE asbuilt_cluster asbuilt_server asbuilt_client asbuilt_io_bench asbuilt_cli_calls asbuilt_studio)
target_link_libraries(asbuilt PRIVATE asbuilt_cli_lib asbuilt_algorithms asbuilt_model
                                      asbuilt_model_construct asbuilt_model_solids asbuilt_update asbuilt_registration asbuilt_simulator CLI11::CLI11
                                      nlohmann_json::nlohmann_json asbuilt_warnings)
target_compile_definitions(asbuilt PRIVATE ASBUILT_VERSION="${PROJECT_VERSION}"
                                          ASBUILT_STUDIO_WEB_DIR="${ASBUILT_STUDIO_WEB_DIR}")
