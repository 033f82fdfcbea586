# One GoogleTest executable per layer: tests/<layer>/*.cpp -> planemap_<layer>_tests.
add_library(planemap_test_support STATIC test_data.cpp)
target_include_directories(planemap_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(planemap_test_support PUBLIC GTest::gtest)
target_compile_definitions(planemap_test_support PUBLIC
  PLANEMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PLANEMAP_BINARY_DIR="${PROJECT_BINARY_DIR}"
  PLANEMAP_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")

include(GoogleTest)
function(planemap_add_test_suite layer)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.cpp)
  if(NOT sources OR NOT TARGET planemap::${layer})
    return()
  endif()
  add_executable(planemap_${layer}_tests ${sources})
  target_link_libraries(planemap_${layer}_tests PRIVATE planemap::${layer} planemap_test_support
                        GTest::gtest_main GTest::gmock ${ARGN})
  target_include_directories(planemap_${layer}_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)  # white-box tests of internal headers
  planemap_set_warnings(planemap_${layer}_tests)
  gtest_discover_tests(planemap_${layer}_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS ${layer})
endfunction()

planemap_add_test_suite(common)
planemap_add_test_suite(io)
planemap_add_test_suite(sim)
planemap_add_test_suite(map octomap octomath)
planemap_add_test_suite(geometry)
planemap_add_test_suite(regions)
planemap_add_test_suite(render)
planemap_add_test_suite(config)
planemap_add_test_suite(pipeline planemap::sim)
planemap_add_test_suite(evaluation planemap::pipeline)
planemap_add_test_suite(city planemap::io planemap::sim)
planemap_add_test_suite(navigable planemap::evaluation planemap::sim)
planemap_add_test_suite(odometry planemap::io planemap::sim)
planemap_add_test_suite(viewer)

# find_package(planemap) + planemap::core from an installed tree.
if(TARGET planemap::sim AND TARGET planemap::io)
  add_test(NAME package_consumer
           COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}
                   # a sanitizer build's libraries need the consumer linked with the same flags
                   "-DCONSUMER_CXX_FLAGS=${CMAKE_CXX_FLAGS}" "-DCONSUMER_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/package_consumer_test.cmake)
  set_tests_properties(package_consumer PROPERTIES TIMEOUT 600 LABELS package)
endif()

# The command-line tool end to end: exit codes, messages, every command.
if(TARGET planemap)
  add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:planemap>)
  set_tests_properties(cli PROPERTIES TIMEOUT 900 LABELS cli)  # about 35 s in Release, 4 min under ASan
endif()

# The viewer page in headless Chromium, driven by playwright-core from viewer/node_modules; it skips
# (exit 77) with a message when /usr/bin/chromium or viewer/node_modules is missing.
if(TARGET planemap)
  find_program(PLANEMAP_NODE NAMES node nodejs)
  if(PLANEMAP_NODE)
    add_test(NAME viewer COMMAND ${PLANEMAP_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/viewer/viewer_test.mjs
                                 $<TARGET_FILE:planemap> ${PROJECT_SOURCE_DIR}/viewer)
    set_tests_properties(viewer PROPERTIES TIMEOUT 600 LABELS viewer SKIP_RETURN_CODE 77)
  else()
    add_test(NAME viewer COMMAND ${CMAKE_COMMAND} -E echo "viewer test skipped: node not found (scripts/install-deps.sh)")
    set_tests_properties(viewer PROPERTIES LABELS viewer SKIP_REGULAR_EXPRESSION "skipped")
  endif()
endif()
