# asbuilt_cluster: jobs across machines on OpenMPI (README.md here). The only target that links
# MPI; the job logic it places is the engine's (engine/ingest/sharded_ingest.hpp,
# engine/archive/sharded_job.hpp).
find_package(MPI REQUIRED COMPONENTS C)
add_library(asbuilt_cluster STATIC cluster_spec.cpp mpi_session.cpp local_launch.cpp
                                   rank_outcome.cpp cluster_ingest.cpp cluster_job.cpp
                                   cluster_site.cpp)
target_link_libraries(asbuilt_cluster PUBLIC asbuilt_ingest asbuilt_archive asbuilt_jobs
                      asbuilt_registration
                      PRIVATE MPI::MPI_C nlohmann_json::nlohmann_json asbuilt_warnings)
