# libFuzzer targets, one per reader (see docs/HARDENING.md). Built with -DPLANEMAP_BUILD_FUZZERS=ON
# and clang (the `fuzz` preset: clang++-14, the library instrumented with
# -fsanitize=fuzzer-no-link,address,undefined); each target links -fsanitize=fuzzer, which brings
# libFuzzer's main(). Seed corpora: fuzz/make_corpus.sh.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "PLANEMAP_BUILD_FUZZERS needs clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}: "
                      "use the fuzz preset (cmake --preset fuzz) or -DCMAKE_CXX_COMPILER=clang++-14")
endif()

function(planemap_add_fuzzer name layer)
  if(NOT TARGET ${layer})
    message(STATUS "planemap: fuzzer ${name} skipped: ${layer} is not built")
    return()
  endif()
  add_executable(${name} ${name}.cpp)
  # The cloud targets call the readers' from-bytes entry points in src/io/io_detail.hpp.
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${name} PRIVATE ${layer})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  planemap_set_warnings(${name})
  set_property(GLOBAL APPEND PROPERTY PLANEMAP_FUZZERS ${name})
  # The inputs that once crashed this target (fuzz/regressions/TARGET/), each run once.
  string(REGEX REPLACE "^fuzz_" "" short ${name})
  file(GLOB regressions CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${short}/*)
  if(regressions)
    add_test(NAME ${name}_regressions COMMAND ${name} ${regressions})
    set_tests_properties(${name}_regressions PROPERTIES LABELS fuzz TIMEOUT 120
                         ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1;TMPDIR=${CMAKE_CURRENT_BINARY_DIR}")
  endif()
endfunction()

planemap_add_fuzzer(fuzz_pcd_ascii planemap::io)
planemap_add_fuzzer(fuzz_pcd_binary planemap::io)
planemap_add_fuzzer(fuzz_pcd_compressed planemap::io)
planemap_add_fuzzer(fuzz_ply planemap::io)
planemap_add_fuzzer(fuzz_kitti planemap::io)
planemap_add_fuzzer(fuzz_las planemap::io)
planemap_add_fuzzer(fuzz_xyz planemap::io)
planemap_add_fuzzer(fuzz_kitti_poses planemap::io)
planemap_add_fuzzer(fuzz_regions_json planemap::regions)
planemap_add_fuzzer(fuzz_config planemap::config)

get_property(fuzzers GLOBAL PROPERTY PLANEMAP_FUZZERS)
add_custom_target(fuzzers DEPENDS ${fuzzers})

# The seed corpus writer (fuzz/make_corpus.sh): a plain program, not a fuzz target.
if(TARGET planemap::sim AND TARGET planemap::regions)
  add_executable(fuzz_make_seeds make_seeds.cpp)
  target_link_libraries(fuzz_make_seeds PRIVATE planemap::sim planemap::regions)
  planemap_set_warnings(fuzz_make_seeds)
  add_dependencies(fuzzers fuzz_make_seeds)  # `cmake --build --preset fuzz` then fuzz/make_corpus.sh
endif()
