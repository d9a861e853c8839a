# asbuilt_run: what every long job shares — progress, the first-error latch and cancel check, the
# archive lock.
add_library(asbuilt_run STATIC progress.cpp archive_lock.cpp first_error.cpp)
target_link_libraries(asbuilt_run PUBLIC asbuilt_storage PRIVATE nlohmann_json::nlohmann_json
                                                                 asbuilt_warnings)
