# Installs planemap into a scratch prefix and builds examples/ against it with find_package(planemap),
# as a user's project would; then runs the example.
set(prefix "${BINARY_DIR}/package-test/install")
set(consumer "${BINARY_DIR}/package-test/consumer")
file(REMOVE_RECURSE "${BINARY_DIR}/package-test")
foreach(step
    "${CMAKE_COMMAND};--install;${BINARY_DIR};--prefix;${prefix}"
    "${CMAKE_COMMAND};-S;${SOURCE_DIR}/examples;-B;${consumer};-DCMAKE_PREFIX_PATH=${prefix};-DCMAKE_BUILD_TYPE=Release;-DCMAKE_CXX_FLAGS=${CONSUMER_CXX_FLAGS};-DCMAKE_EXE_LINKER_FLAGS=${CONSUMER_LINKER_FLAGS}"
    "${CMAKE_COMMAND};--build;${consumer};-j2")
  execute_process(COMMAND ${step} RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "package test step failed: ${step}\n${out}\n${err}")
  endif()
endforeach()
if(NOT EXISTS "${prefix}/lib/cmake/planemap/planemapConfigVersion.cmake" OR NOT EXISTS "${prefix}/include/planemap/point_cloud.hpp")
  message(FATAL_ERROR "install did not produce the versioned CMake package and headers")
endif()
execute_process(COMMAND "${consumer}/simulate_and_describe" WORKING_DIRECTORY "${consumer}" RESULT_VARIABLE result OUTPUT_VARIABLE out)
if(NOT result EQUAL 0 OR NOT out MATCHES "returns")
  message(FATAL_ERROR "the consumer example failed (${result}): ${out}")
endif()
message(STATUS "consumer example: ${out}")
