# engine/: running work over archives, one static library per sub-folder (engine/README.md).
# Within engine/, dependencies point one way:
#   run <- jobs, tiles <- visit <- (imaging <- points <- mesh, archive) ; ingest ; api on top of
#   them all.
# Depends on index and storage.
add_subdirectory(run)
add_subdirectory(jobs)
add_subdirectory(tiles)
add_subdirectory(formats)
add_subdirectory(visit)
add_subdirectory(imaging)
add_subdirectory(points)
add_subdirectory(mesh)
add_subdirectory(archive)
add_subdirectory(ingest)

# Everything of the engine but the query API, for the layers above (algorithms, tools, tests).
add_library(asbuilt_engine INTERFACE)
target_link_libraries(asbuilt_engine INTERFACE asbuilt_run asbuilt_jobs asbuilt_tiles asbuilt_formats
                                               asbuilt_visit asbuilt_imaging
                                               asbuilt_points asbuilt_mesh asbuilt_archive
                                               asbuilt_ingest)

# The query API (engine/api/README.md): the schema, the client library, the server.
add_subdirectory(api)
