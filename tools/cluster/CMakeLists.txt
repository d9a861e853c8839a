# asbuilt_cluster: jobs across machines on OpenMPI (README.md here). The only target that links
# MPI; the job logic it places is the engine's (engine/ingest/sharded_ingest.hpp).
find_package(MPI REQUIRED COMPONENTS C)
add_library(asbuilt_cluster STATIC cluster_spec.cpp mpi_session.cpp local_launch.cpp
                                   cluster_ingest.cpp)
target_link_libraries(asbuilt_cluster PUBLIC asbuilt_ingest PRIVATE MPI::MPI_C asbuilt_warnings)
