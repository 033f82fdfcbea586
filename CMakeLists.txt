cmake_minimum_required(VERSION 3.25)
project(planemap VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Planar regions, navigable space and city maps from 3D point clouds")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(PLANEMAP_BUILD_APPS "Build the planemap command-line tool" ON)
option(PLANEMAP_BUILD_TESTS "Build the GoogleTest suite" OFF)
option(PLANEMAP_BUILD_BENCHMARKS "Build the Google Benchmark targets" OFF)
option(PLANEMAP_BUILD_EXAMPLES "Build the examples" OFF)
option(PLANEMAP_BUILD_PYTHON "Build the Python extension module" OFF)
option(PLANEMAP_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang only; docs/HARDENING.md)" OFF)
option(PLANEMAP_WARNINGS_AS_ERRORS "Treat warnings as errors on planemap's own targets" ON)
option(PLANEMAP_X86_64_V2 "On x86-64, compile planemap for x86-64-v2 (SSE4.2 and POPCNT: every x86-64 CPU since 2009); OFF for the plain x86-64 baseline" ON)

# x86-64-v2 turns std::floor (cell keys, grids) and std::popcount (the map's block masks) into one
# instruction each, where the x86-64 baseline calls or emulates them: about 6 % off a head-LIDAR
# update (docs/BENCHMARKS.md). It adds no fused multiply-add (that is x86-64-v3), so every
# floating-point result is the baseline's. Only planemap's own targets get the flag; it is not
# exported to projects that link planemap.
if(PLANEMAP_X86_64_V2 AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=x86-64-v2 PLANEMAP_COMPILER_HAS_X86_64_V2)
  if(PLANEMAP_COMPILER_HAS_X86_64_V2)
    add_compile_options(-march=x86-64-v2)
  endif()
endif()

include(GNUInstallDirs)
include(cmake/PlanemapWarnings.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(liblzf REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(PNG REQUIRED)
find_package(octomap REQUIRED)
find_package(CGAL REQUIRED)
find_package(nanoflann REQUIRED)

add_subdirectory(src)

if(PLANEMAP_BUILD_APPS)
  find_package(CLI11 REQUIRED)
  add_subdirectory(apps)
endif()

if(PLANEMAP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(PLANEMAP_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(PLANEMAP_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(PLANEMAP_BUILD_FUZZERS)
  enable_testing()  # fuzz/regressions: every input that once crashed a target, run once
  add_subdirectory(fuzz)
endif()

if(PLANEMAP_BUILD_EXAMPLES AND TARGET planemap::sim AND TARGET planemap::io)
  add_subdirectory(examples)
endif()

# ---- install: headers, libraries and an exported, versioned CMake package ----
include(CMakePackageConfigHelpers)
install(DIRECTORY include/planemap DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT planemapTargets NAMESPACE planemap::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/planemap)
configure_package_config_file(cmake/planemapConfig.cmake.in
        ${CMAKE_CURRENT_BINARY_DIR}/planemapConfig.cmake
        INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/planemap)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/planemapConfigVersion.cmake
        COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/planemapConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/planemapConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/planemap)
