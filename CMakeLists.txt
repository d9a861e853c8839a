# asbuilt: out-of-core data engine with a tile database for terrestrial laser scans.
# Layers, each one static library; dependencies point one way:
#   storage <- index <- engine <- algorithms <- tools
cmake_minimum_required(VERSION 3.25)
project(asbuilt VERSION 0.1.0 LANGUAGES C CXX)

option(ASBUILT_BUILD_TESTS "Build the GoogleTest suites under tests/" ON)
option(ASBUILT_BUILD_BENCH "Build the benchmarks under bench/" ON)
option(ASBUILT_WERROR "Treat warnings in project code as errors" OFF)
option(ASBUILT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ASBUILT_FUZZ "Build the libFuzzer targets under tests/fuzz (needs clang)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# ccache keeps rebuilds on the 2-core reference machine short.
find_program(ASBUILT_CCACHE ccache)
if(ASBUILT_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER ${ASBUILT_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${ASBUILT_CCACHE})
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

# Third-party packages (Debian 12; tools/setup installs them).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LMDB REQUIRED IMPORTED_TARGET lmdb)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
find_package(zstd REQUIRED CONFIG)
find_package(CapnProto REQUIRED CONFIG)
find_package(TBB REQUIRED CONFIG)
find_package(Eigen3 REQUIRED CONFIG)
find_package(FastFloat REQUIRED CONFIG)
find_package(nlohmann_json REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)
find_package(PNG REQUIRED)
find_package(pugixml REQUIRED CONFIG)
find_package(CGAL REQUIRED CONFIG)  # header-only; kept inside algorithms/*.cpp
find_package(Threads REQUIRED)
# Ceres (the site's pose graph, algorithms/registration/pose_graph.cpp): its headers stay there.
find_package(Ceres REQUIRED CONFIG)
# OpenCASCADE 7.6 (B-rep solids, Booleans, STEP): its headers stay inside algorithms/model/*.cpp.
find_package(OpenCASCADE REQUIRED CONFIG)  # its config accepts only exact versions
if(OpenCASCADE_VERSION VERSION_LESS 7.6)
  message(FATAL_ERROR "OpenCASCADE ${OpenCASCADE_VERSION} found; asbuilt needs 7.6 or newer")
endif()

# Warnings apply to project targets only (third-party headers come in as SYSTEM).
add_library(asbuilt_warnings INTERFACE)
target_compile_options(asbuilt_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                                  -Wnon-virtual-dtor -Wold-style-cast)
# GCC 12 reports false -Wrestrict positives inside libstdc++'s std::string at -O3 (GCC bug 105651).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(asbuilt_warnings INTERFACE -Wno-restrict)
endif()
if(ASBUILT_WERROR)
  target_compile_options(asbuilt_warnings INTERFACE -Werror)
endif()
if(ASBUILT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ASBUILT_FUZZ needs clang (CC=clang CXX=clang++; tools/fuzz does this)")
  endif()
  # Every library is instrumented for coverage; only the fuzz targets link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(ASBUILT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(storage)
add_subdirectory(index)
add_subdirectory(engine)
add_subdirectory(algorithms)
add_subdirectory(tools)

if(ASBUILT_BUILD_TESTS OR ASBUILT_BUILD_BENCH)
  add_subdirectory(tests/support)
endif()
if(ASBUILT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED CONFIG)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(ASBUILT_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(ASBUILT_BUILD_BENCH)
  find_package(benchmark REQUIRED CONFIG)
  add_subdirectory(bench)
endif()
