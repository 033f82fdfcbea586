# `cmake --install --component python` into a scratch prefix, then imports the installed package
# (not the build tree's) and runs the pipeline once.
set(prefix "${BINARY_DIR}/python-install-test")
file(REMOVE_RECURSE "${prefix}")
if(IS_ABSOLUTE "${INSTALL_DIR}")
  message(STATUS "PLANEMAP_PYTHON_INSTALL_DIR is absolute (${INSTALL_DIR}): not installing there from a test")
  return()
endif()
execute_process(COMMAND "${CMAKE_COMMAND}" --install "${BINARY_DIR}" --component python --prefix "${prefix}"
                RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "cmake --install --component python failed:\n${out}\n${err}")
endif()
set(site "${prefix}/${INSTALL_DIR}")
execute_process(
  COMMAND "${CMAKE_COMMAND}" -E env "PYTHONPATH=${site}" "${PYTHON}" -c
          "import sys, planemap; assert planemap.__file__.startswith(sys.argv[1]), planemap.__file__; r = planemap.RegionPipeline().update(planemap.simulate('stairs', width=270).scans[0].cloud); assert r.regions, 'no regions'; print(planemap.__file__, len(r.regions), 'regions')"
          "${site}"
  WORKING_DIRECTORY "${prefix}" RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "the installed package does not work (${result}):\n${out}\n${err}")
endif()
message(STATUS "installed package: ${out}")
