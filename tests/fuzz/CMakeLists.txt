# libFuzzer targets for every parser of untrusted input (ASBUILT_FUZZ=ON with clang; run by
# tools/fuzz for a bounded time, never by the default test run).
foreach(target fuzz_tile_decode fuzz_ptx fuzz_point_clouds fuzz_e57 fuzz_las fuzz_mesh_files)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE asbuilt_engine)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
