# One GoogleTest binary per library; tests that take more than a few seconds carry the `slow`
# label, which the default test preset excludes: a test is slow when its suite's name starts with
# `Slow` (TEST(SlowDetectPipeRack, ...)), so the label lives with the test, not in a list here.
function(asbuilt_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main asbuilt_warnings)
  target_compile_definitions(${name} PRIVATE
    ASBUILT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ASBUILT_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  gtest_discover_tests(${name} TEST_FILTER "-Slow*" DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  gtest_discover_tests(${name} TEST_FILTER "Slow*" DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 3600 LABELS slow)
endfunction()

# The test kit (tests/support, built from the top-level CMakeLists for the benchmarks too).
add_subdirectory(storage)
add_subdirectory(index)
add_subdirectory(engine)
add_subdirectory(algorithms)
add_subdirectory(tools)
