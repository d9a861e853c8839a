# asbuilt_registration: where scans stand (seed 001 §4.3, §5.1; algorithms/registration/README.md).
# Header-only until its first algorithm lands; each stage adds its sources here.
add_library(asbuilt_registration INTERFACE)
target_link_libraries(asbuilt_registration INTERFACE asbuilt_algorithms)
