# asbuilt_jobs: what a job is — declared parameters (also the visitors'), the job table's shape,
# running a job with progress, cancel and the archive lock (README.md here).
add_library(asbuilt_jobs STATIC parameters.cpp job_progress.cpp job.cpp)
target_link_libraries(asbuilt_jobs PUBLIC asbuilt_run PRIVATE asbuilt_warnings)
